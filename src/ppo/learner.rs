//! What the training loop needs of a network and its optimiser: the [`Learner`] trait and the data
//! it takes and gives.

use super::backend::BackendKind;
use anyhow::Result;
use chacha20::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What the policy returns for a batch of observations.
pub struct ActOut {
    /// Raw (unclipped) actions, sampled or the mean.
    pub actions: Vec<[f32; 2]>,
    pub logp: Vec<f32>,
    pub values: Vec<f32>,
    /// The policy's log standard deviation per action component (the same for every
    /// observation).
    pub log_std: [f32; 2],
}

/// One minibatch for an update: `n` samples, then (for the smoothness term,
/// [`super::PpoConfig::smoothness_coef`]) one more observation row per entry of `next_of`: the
/// observation that followed sample `next_of[j]` in its environment.
pub struct Minibatch<'a> {
    /// `(n + next_of.len()) × obs_dim` values.
    pub obs: &'a [f32],
    pub n: usize,
    pub actions: &'a [[f32; 2]],
    pub old_logp: &'a [f32],
    pub advantages: &'a [f32],
    pub returns: &'a [f32],
    pub old_values: &'a [f32],
    /// For each observation row after the first `n`: the sample (in `0..n`) it followed.
    pub next_of: &'a [u32],
}

impl Minibatch<'_> {
    /// Observation rows: the samples and the observations that followed them.
    pub fn rows(&self) -> usize {
        self.n + self.next_of.len()
    }
}

/// Diagnostics of one gradient step.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct UpdateStats {
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_frac: f64,
    /// The smoothness term L_s (mean squared change of the policy's mean from one observation to
    /// the next; 0 when `smoothness_coef` is 0 and the term is not computed).
    #[serde(default)]
    pub smoothness_loss: f64,
}

/// What the trainer is doing, for learners whose backend tunes itself to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Stepping the environments: one small forward pass per step, between the environments' work.
    Rollout,
    /// Gradient steps on the rollout, with the environments idle.
    Learn,
}

/// The network and its optimiser, as the trainer needs them.
pub trait Learner {
    /// Actions for `n` observations (flattened, f32); sampled with `rng` unless `deterministic`
    /// (the mean actions: nothing is drawn from `rng`).
    fn act(&mut self, obs: &[f32], n: usize, rng: &mut ChaCha8Rng, deterministic: bool) -> ActOut;
    /// One gradient step on the PPO loss.
    fn update(&mut self, mb: &Minibatch, lr: f64) -> UpdateStats;
    /// The entropy coefficient of the next gradient steps (the trainer sets it each update from
    /// [`super::PpoConfig::entropy_coef`]).
    fn set_ent_coef(&mut self, ent_coef: f64);
    /// Sets the policy's log standard deviation (both action components) to `log_std` (the
    /// trainer does before every rollout under [`super::PpoConfig::scheduled_log_std`]).
    fn set_log_std(&mut self, log_std: f64);
    /// While `frozen`, gradient steps leave the policy (its mean and log-std) as it is and train
    /// the critic alone (the trainer sets it each update from
    /// [`super::PpoConfig::critic_warmup_steps`]).
    fn set_policy_frozen(&mut self, frozen: bool);
    /// One gradient step of imitation on `n` observations: the policy's mean towards `targets` by
    /// squared error, action component k weighted by `weights[k]`, averaged over the batch and the
    /// two components (the log-std and the value head untouched); returns the loss.
    fn imitate(
        &mut self,
        obs: &[f32],
        n: usize,
        targets: &[[f32; 2]],
        weights: [f32; 2],
        lr: f64,
    ) -> f64;
    /// Writes model and optimiser state into `dir`.
    fn save(&self, dir: &Path) -> Result<()>;
    /// Reads what `save` wrote.
    fn load(&mut self, dir: &Path) -> Result<()>;
    /// Reads only the network of what `save` wrote (the optimiser starts afresh); a pixel network
    /// with the asymmetric critic also takes the policy of one with the critic on its CNN, its own
    /// critic left as initialised.
    fn load_model(&mut self, dir: &Path) -> Result<()>;
    /// The burn backend the network runs on.
    fn backend(&self) -> BackendKind;
    /// Tells the learner what comes next (nothing to do unless its backend tunes itself to it).
    fn set_phase(&mut self, phase: Phase) {
        let _ = phase;
    }
}
