//! Every hyper-parameter of the learner, in one documented struct: the `[ppo]` table of
//! `configs/train/*.toml`. Defaults in `configs/train/paper.toml` follow the paper's Table 2
//! (Stable Baselines PPO) where it gives a value, CleanRL's continuous-action PPO elsewhere.

use crate::config::{Check, ConfigError};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PpoConfig {
    /// Environment steps to train for (all instances together).
    pub total_steps: u64,
    /// Steps per instance per rollout; a rollout has `n_steps × instances` samples.
    pub n_steps: usize,
    /// Samples per gradient step (Table 2: 512).
    pub minibatch_size: usize,
    /// Passes over each rollout.
    pub epochs: usize,
    /// Discount factor γ (Table 2: 0.995).
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Policy clip range ε (Table 2: 0.2).
    pub clip_range: f64,
    /// Value-function clip range (Table 2: 0.2); 0 turns value clipping off.
    pub vf_clip_range: f64,
    /// Value-loss coefficient (Table 2: 0.5).
    pub vf_coef: f64,
    /// Entropy coefficient (Table 2: 0.01), at the start of training.
    pub ent_coef: f64,
    /// Entropy coefficient at the end of training, reached linearly as the learning rate's decay
    /// (so the action noise can fall as the policy learns); left out: `ent_coef` throughout.
    #[serde(default)]
    pub ent_coef_end: Option<f64>,
    /// Learning rate, decaying linearly from `lr_start` to `lr_end` over training (Table 2: 2.5e-4 → 0.5e-4).
    pub lr_start: f64,
    pub lr_end: f64,
    /// Steps over which the learning rate decays to `lr_end`, then held there (so a long run can
    /// learn at the rate a short one ends with); left out: `total_steps`, the paper's schedule.
    #[serde(default)]
    pub lr_decay_steps: Option<u64>,
    /// With `lr_final`: from this step on the learning rate falls linearly from the rate the
    /// schedule above has reached there to `lr_final` at `total_steps` (the linear anneal of
    /// Stable-Baselines3's and CleanRL's PPO, begun late, so a long run's converged policy takes
    /// ever smaller steps; the rates before it are unchanged); left out: no second decay.
    #[serde(default)]
    pub lr_anneal_from_steps: Option<u64>,
    /// The learning rate at `total_steps` under `lr_anneal_from_steps`.
    #[serde(default)]
    pub lr_final: Option<f64>,
    /// Beyond the paper: from the first finished test lap on, the learning rate follows this
    /// schedule instead (the run's phase of learning to get round ends there, its phase of keeping
    /// the lap and making it faster begins: measured, a rate held at 1e-4–3e-4 loses the laps again,
    /// approx_kl 0.1–0.3 per update); left out: the schedule above throughout. Not with
    /// `lr_anneal_from_steps`.
    #[serde(default)]
    pub lr_after_first_lap: Option<LrAfterFirstLap>,
    /// Beyond the paper: for this many steps from the start of the run, gradient steps train the
    /// critic alone and leave the policy as it is (a critic warm-up before fine-tuning a policy
    /// that already drives, such as `train --init-from` an imitation network, whose value
    /// function has never been trained: Uchendu et al. 2023, "Jump-Start Reinforcement
    /// Learning"; without it the first updates follow the advantages of an untrained critic).
    /// With `critic = "shared"` only the value head on the CNN's features learns; left out: 0.
    #[serde(default)]
    pub critic_warmup_steps: u64,
    /// Adam ε.
    pub adam_eps: f64,
    /// Gradient-norm clipping.
    pub max_grad_norm: f64,
    /// Early stop of an update's gradient steps once a minibatch's approx_kl exceeds this (CleanRL's
    /// `target_kl`, checked per minibatch as in Stable-Baselines3); 0 turns it off (the paper's PPO2
    /// had none).
    pub target_kl: f64,
    /// Normalise advantages per minibatch.
    pub normalize_advantages: bool,
    /// Scale the rewards the learner sees: `"none"` (the paper; the default when the key is
    /// absent) or `"return_std"` (by the running std of the discounted return, SB3's
    /// `VecNormalize`; [`super::reward_scale`]).
    #[serde(default)]
    pub reward_scaling: RewardScaling,
    /// With `"return_std"`: the scaled rewards are clipped to ±this (SB3: 10; the default).
    #[serde(default = "default_reward_clip")]
    pub reward_clip: f64,
    /// The critic of a pixel policy: `"shared"` (a value head on the policy's CNN, Stable
    /// Baselines' CnnPolicy as in the paper; the default when the key is absent) or `"state"` (an
    /// asymmetric critic: an MLP of `mlp_hidden` on the privileged state vector, trained apart from
    /// the policy's CNN, which still sees only pixels; Pinto et al. 2017).
    #[serde(default)]
    pub critic: CriticKind,
    /// Weight of the temporal smoothness term on the policy's mean (CAPS, Mysore et al. 2021:
    /// the mean squared change of the mean action from an observation to the next one in the same
    /// episode, added to the loss; it costs a second forward pass over the minibatch); 0, the
    /// default when the key is absent, leaves it out (the paper).
    #[serde(default)]
    pub smoothness_coef: f64,
    /// Weight of a penalty on the policy's mean beyond ±`mean_bound` in the loss, beyond the paper:
    /// c_b·mean_i Σ_k max(|μ_ik| − b, 0)² (the bounds loss of rl_games' PPO, as used for Isaac Gym
    /// tasks). The paper's action-bound penalty r_act in the reward reaches the mean only through
    /// the noisy policy gradient; this term pulls a mean that runs past the bound straight back,
    /// and is 0 inside it. 0, the default when the key is absent, leaves it out (the paper).
    #[serde(default)]
    pub mean_bound_coef: f64,
    /// The bound b of `mean_bound_coef` (default 1.1 when the key is absent, rl_games' soft bound;
    /// the environment clips actions to ±1).
    #[serde(default = "default_mean_bound")]
    pub mean_bound: f64,
    /// Exploration noise correlated in time, beyond the paper, per action component
    /// `[throttle_brake, steer]` (default `[0, 0]`: independent draws, the paper): each training
    /// instance's standard normal draws for component k follow the AR(1) process
    /// ε_t = ρ_k·ε_{t−1} + √(1 − ρ_k²)·ξ_t (a discretised Ornstein–Uhlenbeck process, as DDPG's
    /// exploration: Lillicrap et al. 2016; correlated noise in PPO: Hollenstein et al. 2024,
    /// "Colored noise in proximal policy optimization"), begun afresh at each episode. Each ε_t
    /// is still N(0, 1), so the actions μ + σ·ε_t have the Gaussian marginals the
    /// log-probabilities assume; but a draw lasts about 1/(1 − ρ) control steps (ρ = 0.95: 20
    /// steps, 1 s), long enough to change the car's speed, where independent draws average out
    /// over a braking zone. The speed integrates the pedals slowly, the heading follows the
    /// steering fast: so correlate the pedals, not the steering. Test episodes are unaffected
    /// (`sampled` draws independently).
    #[serde(default)]
    pub action_noise_correlation: [f64; 2],
    /// Initial log standard deviation of the Gaussian policy.
    pub init_log_std: f64,
    /// A log-std schedule: the policy's log standard deviation is set before every rollout,
    /// falling linearly from `init_log_std` to this over training (as the learning rate does),
    /// instead of being learnt; left out: learnt from `init_log_std`.
    #[serde(default)]
    pub log_std_end: Option<f64>,
    /// Beyond the paper: a floor under the learnt log-std (left out: none). After every gradient
    /// step a component below it is set back to it (projected gradient descent), so the policy's
    /// noise never shrinks below e^floor: a σ of 0.01 makes a mean shift of one hundredth an
    /// update of KL ~0.5 and leaves the rollouts no exploration. Not with `log_std_end`.
    #[serde(default)]
    pub log_std_min: Option<f64>,
    /// A test episode every this many steps (the paper: 10 000).
    pub test_every_steps: u64,
    /// The test episode's action: `"mean"` (the paper; the default when the key is absent),
    /// `"expected"` (the average applied action under the policy's noise) or `"sampled"`
    /// ([`super::test_action`]).
    #[serde(default)]
    pub test_action: super::TestAction,
    /// Truncation of test episodes, steps.
    pub test_max_steps: u64,
    /// Checkpoint every this many updates (and at exit).
    pub checkpoint_every_updates: u64,
    /// Hidden layer widths of the state-vector MLP.
    pub mlp_hidden: Vec<usize>,
    /// Seed of the network initialisation, the action sampling and the environments.
    pub seed: u64,
}

/// The learning rate from the first finished test lap on: linear from `lr_start` to `lr_end` over
/// `decay_steps` steps from the update after that test, then held at `lr_end`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LrAfterFirstLap {
    pub lr_start: f64,
    pub lr_end: f64,
    pub decay_steps: u64,
}

/// What the value function of a pixel policy reads.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CriticKind {
    /// A value head on the policy's CNN.
    #[default]
    Shared,
    /// An MLP on the privileged state vector.
    State,
}

/// What the learner's rewards are scaled by.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RewardScaling {
    /// The environment's rewards as they are.
    #[default]
    None,
    /// Divided by the running std of the discounted return.
    ReturnStd,
}

fn default_reward_clip() -> f64 {
    10.0
}

fn default_mean_bound() -> f64 {
    1.1
}

impl PpoConfig {
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        if self.total_steps == 0 {
            return Err(ck.fail("ppo.total_steps", "expected at least 1"));
        }
        if self.n_steps == 0 {
            return Err(ck.fail("ppo.n_steps", "expected at least 1"));
        }
        if self.minibatch_size == 0 {
            return Err(ck.fail("ppo.minibatch_size", "expected at least 1"));
        }
        if self.epochs == 0 {
            return Err(ck.fail("ppo.epochs", "expected at least 1"));
        }
        ck.range("ppo.gamma", self.gamma, 0.0, 1.0)?;
        ck.range("ppo.gae_lambda", self.gae_lambda, 0.0, 1.0)?;
        ck.range("ppo.clip_range", self.clip_range, 1e-6, 1.0)?;
        ck.range("ppo.vf_clip_range", self.vf_clip_range, 0.0, 100.0)?;
        ck.non_negative("ppo.vf_coef", self.vf_coef)?;
        ck.non_negative("ppo.ent_coef", self.ent_coef)?;
        ck.non_negative("ppo.smoothness_coef", self.smoothness_coef)?;
        ck.non_negative("ppo.mean_bound_coef", self.mean_bound_coef)?;
        ck.range("ppo.mean_bound", self.mean_bound, 0.1, 10.0)?;
        for (k, &rho) in self.action_noise_correlation.iter().enumerate() {
            ck.range(&format!("ppo.action_noise_correlation[{k}]"), rho, 0.0, 0.999)?;
        }
        if let Some(e) = self.ent_coef_end {
            ck.non_negative("ppo.ent_coef_end", e)?;
        }
        ck.range("ppo.lr_start", self.lr_start, 1e-9, 1.0)?;
        ck.range("ppo.lr_end", self.lr_end, 0.0, 1.0)?;
        if self.lr_decay_steps == Some(0) {
            return Err(ck.fail("ppo.lr_decay_steps", "expected at least 1 (or the key left out)"));
        }
        match (self.lr_anneal_from_steps, self.lr_final) {
            (None, None) => {}
            (Some(from), Some(last)) => {
                if from >= self.total_steps {
                    return Err(ck.fail(
                        "ppo.lr_anneal_from_steps",
                        format!(
                            "expected a step before ppo.total_steps ({}), got {from}",
                            self.total_steps
                        ),
                    ));
                }
                ck.range("ppo.lr_final", last, 0.0, 1.0)?;
            }
            _ => {
                return Err(
                    ck.fail("ppo.lr_anneal_from_steps / lr_final", "expected both keys or neither")
                );
            }
        }
        if let Some(a) = self.lr_after_first_lap {
            if self.lr_anneal_from_steps.is_some() {
                return Err(ck.fail(
                    "ppo.lr_after_first_lap",
                    "expected no lr_anneal_from_steps beside it (two schedules for the same steps)",
                ));
            }
            ck.range("ppo.lr_after_first_lap.lr_start", a.lr_start, 1e-9, 1.0)?;
            ck.range("ppo.lr_after_first_lap.lr_end", a.lr_end, 0.0, 1.0)?;
            if a.decay_steps == 0 {
                return Err(ck.fail("ppo.lr_after_first_lap.decay_steps", "expected at least 1"));
            }
        }
        if self.critic_warmup_steps >= self.total_steps {
            return Err(ck.fail(
                "ppo.critic_warmup_steps",
                format!(
                    "expected fewer steps than ppo.total_steps ({}), got {}",
                    self.total_steps, self.critic_warmup_steps
                ),
            ));
        }
        ck.range("ppo.adam_eps", self.adam_eps, 1e-12, 1.0)?;
        ck.positive("ppo.max_grad_norm", self.max_grad_norm)?;
        ck.non_negative("ppo.target_kl", self.target_kl)?;
        ck.range("ppo.init_log_std", self.init_log_std, -5.0, 2.0)?;
        if let Some(l) = self.log_std_end {
            ck.range("ppo.log_std_end", l, -5.0, 2.0)?;
        }
        if let Some(l) = self.log_std_min {
            ck.range("ppo.log_std_min", l, -5.0, 2.0)?;
            if self.log_std_end.is_some() {
                return Err(ck.fail(
                    "ppo.log_std_min",
                    "a floor under the learnt log-std: expected no log_std_end (a schedule sets the log-std, nothing is learnt)",
                ));
            }
            if l > self.init_log_std {
                return Err(ck.fail(
                    "ppo.log_std_min",
                    format!("expected at most ppo.init_log_std ({}), got {l}", self.init_log_std),
                ));
            }
        }
        ck.range("ppo.reward_clip", self.reward_clip, 1e-3, 1e6)?;
        if self.test_every_steps == 0
            || self.test_max_steps == 0
            || self.checkpoint_every_updates == 0
        {
            return Err(ck.fail(
                "ppo.test_every_steps / test_max_steps / checkpoint_every_updates",
                "expected at least 1",
            ));
        }
        if self.mlp_hidden.is_empty() || self.mlp_hidden.iter().any(|&h| h == 0 || h > 4096) {
            return Err(ck.fail("ppo.mlp_hidden", "expected one or more layer widths in 1..=4096"));
        }
        Ok(())
    }

    /// Learning rate after `done` steps: linear from `lr_start` to `lr_end` over `lr_decay_steps`
    /// (or `total_steps`), then `lr_end`; under `lr_anneal_from_steps`, from there linear to
    /// `lr_final` at `total_steps`; under `lr_after_first_lap`, its schedule from
    /// `first_lap_step` (the step count at the first finished test lap, if there has been one).
    pub fn learning_rate(&self, done: u64, first_lap_step: Option<u64>) -> f64 {
        if let (Some(a), Some(lap)) = (self.lr_after_first_lap, first_lap_step)
            && done >= lap
        {
            return a.lr_start + share_of(done - lap, a.decay_steps) * (a.lr_end - a.lr_start);
        }
        if let (Some(from), Some(last)) = (self.lr_anneal_from_steps, self.lr_final)
            && done > from
        {
            let reached = self.decayed_rate(from);
            let annealed = share_of(done - from, self.total_steps.saturating_sub(from));
            return reached + annealed * (last - reached);
        }
        self.decayed_rate(done)
    }

    /// The first decay alone: `lr_start` to `lr_end` over `lr_decay_steps` (or `total_steps`).
    fn decayed_rate(&self, done: u64) -> f64 {
        let decayed = share_of(done, self.lr_decay_steps.unwrap_or(self.total_steps));
        self.lr_start + decayed * (self.lr_end - self.lr_start)
    }

    /// Whether the gradient steps after `done` steps train the critic alone
    /// (`critic_warmup_steps`).
    pub fn policy_frozen(&self, done: u64) -> bool {
        done < self.critic_warmup_steps
    }

    /// Entropy coefficient after `done` of `total` steps: `ent_coef`, or linear to `ent_coef_end`.
    pub fn entropy_coef(&self, done: u64) -> f64 {
        match self.ent_coef_end {
            None => self.ent_coef,
            Some(end) => self.ent_coef + self.progress(done) * (end - self.ent_coef),
        }
    }

    /// The log-std after `done` of `total` steps under the schedule of `log_std_end`; `None`
    /// when the log-std is learnt.
    pub fn scheduled_log_std(&self, done: u64) -> Option<f64> {
        self.log_std_end
            .map(|end| self.init_log_std + self.progress(done) * (end - self.init_log_std))
    }

    /// Share of training done after `done` steps, in [0, 1].
    fn progress(&self, done: u64) -> f64 {
        share_of(done, self.total_steps)
    }
}

/// `done` of `over` steps as a share in [0, 1].
fn share_of(done: u64, over: u64) -> f64 {
    (done as f64 / over as f64).clamp(0.0, 1.0)
}
