//! The PPO training loop, top to bottom as in CleanRL's `ppo_continuous_action.py`:
//! rollout → GAE → epochs of shuffled minibatches → log → test episode → checkpoint.

use super::checkpoint::{TestRecord, TrainState, checkpoint, cut_log, link_checkpoint, load_envs};
use super::logs::{
    EPISODES_FILE, EpisodeEnds, EpisodeRow, ProgressRow, RunLogs, SessionRow, log_session,
};
use super::run_file::TrainingTrack;
use super::{RunFile, obs_to_f32};
use crate::env::reward::action_penalty;
use crate::env::workers::available_cores;
use crate::env::{Env, EpisodeSummary, Observation, RewardConfig, Shared, VecEnv};
use crate::files::{write_atomic, write_csv_atomic};
use crate::ppo::buffer::RolloutBuffer;
use crate::ppo::gae::gae;
use crate::ppo::model::{gaussian_logp, normal};
use crate::ppo::update::{explained_variance, optimise};
use crate::ppo::{ActOut, Learner, Phase, PpoConfig, TestAction, UpdateStats};
use crate::progress::Progress;
use crate::sim::Sample;
use crate::study::manoeuvres::qss_laps;
use crate::telemetry::{CsvF64, DrivingMetrics, corner_losses, driving_metrics};
use anyhow::{Context, Result};
use chacha20::ChaCha8Rng;
use rand::SeedableRng;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A test episode: its summary and the driving measures of its control steps (the whole lap when
/// it finished one).
pub struct TestEpisode {
    pub summary: EpisodeSummary,
    pub metrics: DrivingMetrics,
    /// Every control step of the episode.
    pub samples: Vec<Sample>,
}

/// Runs a test episode with `action` (the paper: the mean action) in the learner's rollout phase
/// (one sample per forward pass); records it to `dir/test_<step>.{csv,json}`.
pub fn test_episode(
    learner: &mut dyn Learner,
    shared: Arc<Shared>,
    max_steps: u64,
    action: TestAction,
    dir: &Path,
    step: u64,
    seed: u64,
) -> Result<TestEpisode> {
    learner.set_phase(Phase::Rollout);
    let mut env = Env::new(shared.clone(), seed)?;
    env.core.record_to(Some(dir.to_path_buf()));
    let (mut obs, _) = env.reset(Some(seed))?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut buf = Vec::new();
    let mut samples = Vec::new();
    for _ in 0..max_steps {
        buf.clear();
        obs_to_f32(&obs, &mut buf);
        let out = learner.act(&buf, 1, &mut rng, true);
        let r = match action.pedals(out.actions[0], out.log_std) {
            Some(controls) => env.step_pedals(controls)?,
            None => {
                let a = action.pick(out.actions[0], out.log_std, &mut rng);
                env.step([a[0] as f64, a[1] as f64])?
            }
        };
        samples.push(r.info.sample);
        if let Some(ep) = r.info.episode {
            let from = dir.join("episode_00000");
            for ext in ["csv", "json"] {
                std::fs::rename(
                    from.with_extension(ext),
                    dir.join(format!("test_{step:010}.{ext}")),
                )?;
            }
            let road = shared.track.spec.surfaces.road.friction;
            let metrics = driving_metrics(&samples, &shared.car, road, shared.sim.gravity_mps2);
            return Ok(TestEpisode { summary: ep, metrics, samples });
        }
        obs = r.observation;
    }
    anyhow::bail!(
        "test episode did not end in {max_steps} steps (max_steps of the env is larger than test_max_steps)"
    )
}

/// Trains as the run file says, into `out`; with `resume` continues from `out/checkpoint`.
pub fn train(
    run: &RunFile,
    run_text: &str,
    learner: &mut dyn Learner,
    out: &Path,
    resume: bool,
    stop: &AtomicBool,
) -> Result<TrainState> {
    train_with_budget(run, run_text, learner, out, resume, stop, None)
}

/// Opens the run folder: a new run writes its run file; `--resume` checks it, loads the learner
/// and cuts the logs back to the checkpoint.
fn open_run(
    out: &Path,
    run_text: &str,
    cfg: &PpoConfig,
    instances: usize,
    learner: &mut dyn Learner,
    resume: bool,
) -> Result<TrainState> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let ck_dir = out.join("checkpoint");
    if resume {
        let s = TrainState::load(&ck_dir)?;
        let saved = std::fs::read_to_string(out.join("config.toml")).unwrap_or_default();
        anyhow::ensure!(
            saved == run_text,
            "--resume: the run file differs from the one this run started with ({})",
            out.join("config.toml").display()
        );
        learner.load(&ck_dir)?;
        let progress = out.join("progress.csv");
        anyhow::ensure!(progress.exists(), "--resume: {} is missing", progress.display());
        cut_log(&progress, s.progress_bytes)?;
        if let Some(ev) = super::tensorboard::event_file(out) {
            cut_log(&ev, s.events_bytes)?;
        }
        let episodes = out.join(EPISODES_FILE);
        if episodes.exists() {
            cut_log(&episodes, s.episodes_bytes)?;
        }
        return Ok(s);
    }
    anyhow::ensure!(
        !ck_dir.exists(),
        "{} already holds a run; use --resume to continue it or another --out",
        out.display()
    );
    // logs of an attempt that crashed before its first checkpoint belong to no run: start them anew
    for stale in [out.join("progress.csv"), out.join("sessions.csv"), out.join(EPISODES_FILE)]
        .into_iter()
        .chain(super::tensorboard::event_file(out))
    {
        if stale.exists() {
            std::fs::remove_file(&stale)
                .with_context(|| format!("cannot remove the stale log {}", stale.display()))?;
        }
    }
    write_atomic(&out.join("config.toml"), run_text.as_bytes())?;
    Ok(TrainState::fresh(cfg, instances))
}

/// What one rollout's training episodes did, and where its time went.
#[derive(Default)]
struct RolloutStats {
    episodes: u64,
    return_sum: f64,
    length_sum: f64,
    distance_sum: f64,
    ends: EpisodeEnds,
    /// The episodes that ended, for `episodes.csv`.
    ended: Vec<EpisodeRow>,
    env_s: f64,
    policy_s: f64,
}

impl RolloutStats {
    /// Mean of a per-episode sum (NaN without episodes).
    fn mean(&self, sum: f64) -> f64 {
        if self.episodes > 0 { sum / self.episodes as f64 } else { f64::NAN }
    }
}

/// Steps the environments `n_steps` times with sampled actions into `buf`; `obs` holds the
/// environments' current observations before and after. The learner's rewards are the
/// environment's, or scaled by `scaler`; truncated episodes bootstrap: their reward gets
/// γ·V(final observation).
fn collect_rollout(
    learner: &mut dyn Learner,
    venv: &mut VecEnv,
    obs: &mut Vec<Observation>,
    buf: &mut RolloutBuffer,
    rng: &mut ChaCha8Rng,
    cfg: &PpoConfig,
    state: &mut TrainState,
) -> Result<RolloutStats> {
    // the run's state the rollout carries on: the reward scaler's returns, the correlated noise
    let step0 = state.global_step;
    let TrainState { reward_scaler: scaler, action_noise: noise, .. } = state;
    let rho = cfg.action_noise_correlation.map(|r| r as f32);
    let correlated = rho.iter().any(|&r| r > 0.0);
    let n_envs = obs.len();
    let mut st = RolloutStats::default();
    let mut flat = Vec::with_capacity(n_envs * buf.obs_dim);
    for t in 0..cfg.n_steps {
        flat.clear();
        for (e, o) in obs.iter().enumerate() {
            obs_to_f32(o, &mut flat);
            match o {
                Observation::Pixels(p) => buf.store_pixels(t * n_envs + e, p),
                Observation::State(v) => buf.store_state(t * n_envs + e, v),
                Observation::PixelsAndState(p, v) => {
                    buf.store_pixels_and_state(t * n_envs + e, p, v)
                }
            }
        }
        let t0 = Instant::now();
        let a = if correlated {
            correlated_actions(learner, &flat, n_envs, rng, rho, noise)
        } else {
            learner.act(&flat, n_envs, rng, false)
        };
        let actions: Vec<[f64; 2]> = a.actions.iter().map(|x| [x[0] as f64, x[1] as f64]).collect();
        let t1 = Instant::now();
        let results = venv.step(&actions)?;
        st.policy_s += (t1 - t0).as_secs_f64();
        st.env_s += t1.elapsed().as_secs_f64();
        let mut truncated = Vec::new();
        let rewards: Vec<f64> = results.iter().map(|r| r.reward).collect();
        let rewards = match scaler.as_mut() {
            Some(s) => {
                let done: Vec<bool> = results.iter().map(|r| r.terminated || r.truncated).collect();
                s.scale(&rewards, &done)
            }
            None => rewards,
        };
        for (e, r) in results.iter().enumerate() {
            let i = t * n_envs + e;
            buf.actions[i] = a.actions[e];
            buf.logp[i] = a.logp[e];
            buf.values[i] = a.values[e];
            buf.rewards[i] = rewards[e] as f32;
            buf.dones[i] = if r.terminated || r.truncated { 1.0 } else { 0.0 };
            if correlated && (r.terminated || r.truncated) {
                // the next episode's noise begins afresh
                noise[e] = [normal(rng), normal(rng)];
            }
            if r.truncated {
                truncated.push(e);
            }
            if let Some(ep) = &r.info.episode {
                st.return_sum += ep.episode_return;
                st.length_sum += ep.steps as f64;
                st.distance_sum += ep.distance_m;
                st.episodes += 1;
                st.ends.count(ep);
                let step = step0 + ((t + 1) * n_envs) as u64;
                st.ended.push(EpisodeRow::new(step, e, r.info.sample.s_m, ep));
            }
        }
        if !truncated.is_empty() {
            let mut fin = Vec::new();
            for &e in &truncated {
                obs_to_f32(
                    results[e]
                        .info
                        .final_observation
                        .as_ref()
                        .expect("auto-reset keeps the final observation"),
                    &mut fin,
                );
            }
            let v = learner.act(&fin, truncated.len(), rng, true).values;
            for (k, &e) in truncated.iter().enumerate() {
                buf.rewards[t * n_envs + e] += cfg.gamma as f32 * v[k];
            }
        }
        *obs = results.into_iter().map(|r| r.observation).collect();
    }
    Ok(st)
}

/// How far a rollout's raw actions run past the reward's action bound (the paper's r_act term).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionBoundStats {
    /// Share of the action components with |a| > `action_bound`.
    pub out_of_bound_share: f64,
    /// Mean action-bound penalty r_act per step ([`action_penalty`]).
    pub penalty_per_step: f64,
}

impl ActionBoundStats {
    /// Of the raw actions `actions` (one per step and instance); NaN for none.
    pub fn of(actions: &[[f32; 2]], reward: &RewardConfig) -> Self {
        let n = actions.len() as f64;
        let (mut out, mut penalty) = (0usize, 0.0f64);
        for a in actions {
            let a = a.map(f64::from);
            out += a.iter().filter(|x| x.abs() > reward.action_bound).count();
            penalty += action_penalty(a, reward);
        }
        Self { out_of_bound_share: out as f64 / (2.0 * n), penalty_per_step: penalty / n }
    }
}

/// The rollout's actions with noise correlated in time (`ppo.action_noise_correlation`, ρ_k per
/// action component): the policy's means, then each instance's noise advanced one step of the
/// AR(1) process ε_k ← ρ_k·ε_k + √(1 − ρ_k²)·ξ (started from standard normal draws where `noise`
/// has none), the action μ + σ·ε and its log-probability under N(μ, σ²).
pub fn correlated_actions(
    learner: &mut dyn Learner,
    obs: &[f32],
    n: usize,
    rng: &mut ChaCha8Rng,
    rho: [f32; 2],
    noise: &mut Vec<[f32; 2]>,
) -> ActOut {
    let mut out = learner.act(obs, n, rng, true);
    if noise.len() != n {
        *noise = (0..n).map(|_| [normal(rng), normal(rng)]).collect();
    }
    let (c, sigma) = (rho.map(|r| (1.0 - r * r).sqrt()), out.log_std.map(f32::exp));
    for (i, eps) in noise.iter_mut().enumerate() {
        let m = out.actions[i];
        for k in 0..2 {
            eps[k] = rho[k] * eps[k] + c[k] * normal(rng);
        }
        let a = [m[0] + sigma[0] * eps[0], m[1] + sigma[1] * eps[1]];
        out.logp[i] = gaussian_logp(a, m, out.log_std);
        out.actions[i] = a;
    }
    out
}

/// The training instances for schedule index `k`, reset with `seed`: on `[tracks]`'s track `k`
/// (with the test episodes' car, stepping, env and reward), or on the tests' own `shared` without
/// `[tracks]`. A generated track is written to `out/tracks/train_<k>.toml`, so the run folder shows
/// what the agent trained on.
fn training_envs(
    run: &RunFile,
    shared: &Arc<Shared>,
    k: u64,
    out: &Path,
    seed: u64,
) -> Result<(VecEnv, Vec<Observation>)> {
    let train_shared = match run.training_track(k)? {
        None => shared.clone(),
        Some(TrainingTrack { track, file_text }) => {
            if let Some(text) = file_text {
                let dir = out.join("tracks");
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                write_atomic(&dir.join(format!("train_{k:05}.toml")), text.as_bytes())?;
            }
            let s = &**shared;
            Shared::new(track, s.car.clone(), s.sim.clone(), s.env.clone(), s.reward.clone())
        }
    };
    let mut venv = VecEnv::new(train_shared, run.env.instances, run.env.worker_threads())?;
    let obs = venv.reset(seed)?.into_iter().map(|o| o.0).collect();
    Ok((venv, obs))
}

/// [`train`] that also stops (with a checkpoint) once this invocation has taken `budget` steps.
pub fn train_with_budget(
    run: &RunFile,
    run_text: &str,
    learner: &mut dyn Learner,
    out: &Path,
    resume: bool,
    stop: &AtomicBool,
    budget: Option<u64>,
) -> Result<TrainState> {
    let cfg: &PpoConfig = &run.ppo;
    let mut state = open_run(out, run_text, cfg, run.env.instances, learner, resume)?;
    let ck_dir = out.join("checkpoint");
    let shared = run.shared()?;
    // the reference of a finished test lap's time lost per corner: the QSS lap on the
    // minimum-curvature line of the test track (solved at the first finished test lap)
    let mut qss_reference: Option<Vec<(f64, f64)>> = None;
    let n_envs = run.env.instances;
    let threads = run.env.worker_threads();
    let backend = learner.backend();
    log_session(
        out,
        &SessionRow {
            unix_time_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0),
            global_step: state.global_step,
            wall_s: CsvF64((state.wall_s * 10.0).round() / 10.0),
            backend: backend.name().into(),
            backend_threads: backend.threads(),
            cores: available_cores(),
            env_threads: threads,
        },
    )?;
    // the training episodes' track (`[tracks]`: it changes every few updates; the tests stay on
    // `[env] track`); each (re)start begins fresh episodes from its own seed: no step is lost or
    // repeated
    let mut track_index = run.training_track_index(state.update);
    let env_seed = state.env_seed;
    let envs_seed = move |update: u64| env_seed + update * n_envs as u64;
    let (mut venv, mut obs) =
        training_envs(run, &shared, track_index, out, envs_seed(state.update))?;
    // an exact resume: the episodes in flight at the checkpoint go on where they were (unless the
    // schedule moves to another track at this update: then fresh episodes, as without a break)
    let same_track = state.update == 0 || run.training_track_index(state.update - 1) == track_index;
    let mut restored = false;
    if resume && same_track {
        match load_envs(&ck_dir)? {
            Some(snap) => {
                obs = venv.restore(&snap).with_context(|| {
                    format!("--resume: {}", ck_dir.join(super::checkpoint::ENVS_FILE).display())
                })?;
                restored = true;
            }
            None => eprintln!(
                "warning: --resume: {} holds no environment state (an older checkpoint): the training episodes start afresh",
                ck_dir.display()
            ),
        }
    }
    if resume && !restored {
        // fresh episodes: the discounted returns and the noise of those in flight go with them
        if let Some(s) = state.reward_scaler.as_mut() {
            s.drop_episodes();
        }
        state.action_noise.clear();
    }
    let mut rng = state.rng();
    let batch = cfg.n_steps * n_envs;
    let num_updates = cfg.total_steps.div_ceil(batch as u64);
    let mut logs = RunLogs::open(out)?;
    let tests_dir = out.join("tests");
    std::fs::create_dir_all(&tests_dir)?;
    let mut progress = Progress::new("train", num_updates * batch as u64, "steps");
    progress.set_position(state.global_step);
    let t_start = Instant::now();
    let wall0 = state.wall_s;
    let (pixels, reals) = obs[0].dims();
    let mut buf = RolloutBuffer::new(pixels, reals, batch, n_envs);

    let start_step = state.global_step;
    while state.update < num_updates
        && !stop.load(Ordering::SeqCst)
        && budget.is_none_or(|b| state.global_step - start_step < b)
    {
        let t_update = Instant::now();
        let lr = cfg.learning_rate(state.global_step, state.first_lap_step);
        let ent_coef = cfg.entropy_coef(state.global_step);
        let policy_frozen = cfg.policy_frozen(state.global_step);
        if run.training_track_index(state.update) != track_index {
            // the next track: fresh episodes on it, seeded as a restart at this update would be
            track_index = run.training_track_index(state.update);
            (venv, obs) = training_envs(run, &shared, track_index, out, envs_seed(state.update))?;
            // the abandoned episodes' discounted returns go with them
            if let Some(s) = state.reward_scaler.as_mut() {
                s.drop_episodes();
            }
            state.action_noise.clear();
        }

        // with a log-std schedule the action noise is set, not learnt
        if let Some(log_std) = cfg.scheduled_log_std(state.global_step) {
            learner.set_log_std(log_std);
        }

        // rollout, then the advantages
        learner.set_phase(Phase::Rollout);
        let roll =
            collect_rollout(learner, &mut venv, &mut obs, &mut buf, &mut rng, cfg, &mut state)?;
        state.global_step += batch as u64;
        state.episodes += roll.episodes;
        let mut flat = Vec::with_capacity(n_envs * buf.obs_dim);
        for o in &obs {
            obs_to_f32(o, &mut flat);
        }
        let last = learner.act(&flat, n_envs, &mut rng, true);
        let (last_values, rollout_log_std) = (last.values, last.log_std);
        let (adv, ret) = gae(
            &buf.rewards,
            &buf.values,
            &buf.dones,
            &last_values,
            n_envs,
            cfg.gamma as f32,
            cfg.gae_lambda as f32,
        );

        let bounds = ActionBoundStats::of(&buf.actions, &run.reward);

        // optimise: epochs of shuffled minibatches
        learner.set_phase(Phase::Learn);
        learner.set_ent_coef(ent_coef);
        learner.set_policy_frozen(policy_frozen);
        let t_learn = Instant::now();
        let stats = optimise(learner, &buf, &adv, &ret, cfg, lr, &mut rng);
        let learn_s = t_learn.elapsed().as_secs_f64();
        state.update += 1;

        // the paper's test episode (with the mean action unless `test_action` says otherwise),
        // every `test_every_steps`
        let t_test = Instant::now();
        if state.global_step >= state.next_test_step {
            let test = test_episode(
                learner,
                shared.clone(),
                cfg.test_max_steps,
                cfg.test_action,
                &tests_dir,
                state.global_step,
                cfg.seed,
            )?;
            let ep = &test.summary;
            state.best_test_distance_m = state.best_test_distance_m.max(ep.distance_m);
            if ep.lap_time_s.is_some() && state.first_lap_step.is_none() {
                state.first_lap_step = Some(state.global_step);
                state.first_lap_wall_s = Some(wall0 + t_start.elapsed().as_secs_f64());
            }
            // the plot of the latest test lap in the paper's layout, from the samples in hand
            let latest_png = out.join("test_lap.png");
            crate::plot::laps::episode(
                &test.samples,
                &shared.track,
                shared.car.tire.radius_m,
                &latest_png,
            )?;
            // a finished lap's time lost per corner against the QSS lap on the line
            if ep.lap_time_s.is_some() {
                let reference = qss_reference.get_or_insert_with(|| {
                    qss_laps(&shared.track, &shared.car, shared.sim.gravity_mps2)
                        .line_trace(&shared.track)
                });
                let losses = corner_losses(&test.samples, 0.0, &shared.track, reference);
                let path = tests_dir.join(format!("test_{:010}_corners.csv", state.global_step));
                write_csv_atomic(&path, &losses)
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            // a new fastest lap: its plot (a copy of the latest's) and its policy, for
            // `eval --checkpoint runs/NAME/best_lap`; a new fastest clean lap (|track_pos| <= 1,
            // no damage: the laps the goals count) kept apart in `best_clean_lap/`, because the
            // fastest lap may have cut a corner. Both fields are set before either is written, so
            // the two folders agree; when one lap is both, the second folder links the first's files.
            let new_best = ep.lap_time_s.filter(|&t| state.best_lap_s.is_none_or(|b| t < b));
            let new_clean = ep
                .lap_time_s
                .filter(|&t| ep.clean_lap() && state.best_clean_lap_s.is_none_or(|b| t < b));
            if let Some(t) = new_best {
                let png = std::fs::read(&latest_png)
                    .with_context(|| format!("cannot read {}", latest_png.display()))?;
                let best_png = out.join("best_test_lap.png");
                write_atomic(&best_png, &png)
                    .with_context(|| format!("cannot write {}", best_png.display()))?;
                state.best_lap_s = Some(t);
                state.best_lap_step = Some(state.global_step);
            }
            if let Some(t) = new_clean {
                state.best_clean_lap_s = Some(t);
                state.best_clean_lap_step = Some(state.global_step);
            }
            if new_best.is_some() {
                checkpoint(learner, &venv.snapshot(), &state, &rng, &out.join("best_lap"))?;
            }
            if new_clean.is_some() {
                let dir = out.join("best_clean_lap");
                if new_best.is_some() {
                    link_checkpoint(&out.join("best_lap"), &dir)?;
                } else {
                    checkpoint(learner, &venv.snapshot(), &state, &rng, &dir)?;
                }
            }
            state.last_test = Some(TestRecord { summary: test.summary, metrics: test.metrics });
            while state.next_test_step <= state.global_step {
                state.next_test_step += cfg.test_every_steps;
            }
        }
        let test_s = t_test.elapsed().as_secs_f64();

        // log
        state.wall_s = wall0 + t_start.elapsed().as_secs_f64();
        let sps = batch as f64 / t_update.elapsed().as_secs_f64();
        let m = |f: fn(&UpdateStats) -> f64| {
            CsvF64(stats.iter().map(f).sum::<f64>() / stats.len().max(1) as f64)
        };
        let test_value =
            |f: fn(&TestRecord) -> f64| CsvF64(state.last_test.as_ref().map(f).unwrap_or(f64::NAN));
        let row = ProgressRow {
            update: state.update,
            global_step: state.global_step,
            wall_s: CsvF64(state.wall_s),
            steps_per_s: CsvF64(sps),
            learning_rate: CsvF64(lr),
            episodes: roll.episodes,
            mean_return: CsvF64(roll.mean(roll.return_sum)),
            mean_length: CsvF64(roll.mean(roll.length_sum)),
            mean_distance_m: CsvF64(roll.mean(roll.distance_sum)),
            policy_loss: m(|s| s.policy_loss),
            value_loss: m(|s| s.value_loss),
            entropy: m(|s| s.entropy),
            approx_kl: m(|s| s.approx_kl),
            clip_frac: m(|s| s.clip_frac),
            explained_variance: CsvF64(explained_variance(&ret, &buf.values)),
            test_distance_m: test_value(|t| t.summary.distance_m),
            test_lap_time_s: test_value(|t| t.summary.lap_time_s.unwrap_or(f64::NAN)),
            test_full_throttle_share: test_value(|t| t.metrics.full_throttle_share),
            test_braking_share: test_value(|t| t.metrics.braking_share),
            test_peak_braking_of_bound: test_value(|t| t.metrics.peak_braking_of_bound),
            test_at_limit_share: test_value(|t| t.metrics.at_limit_share),
            test_peak_lateral_mps2: test_value(|t| t.metrics.peak_lateral_mps2),
            env_s: CsvF64(roll.env_s),
            policy_s: CsvF64(roll.policy_s),
            learn_s: CsvF64(learn_s),
            test_s: CsvF64(test_s),
            grad_steps: stats.len() as u64,
            ends_finished: 0,
            ends_off_track: 0,
            ends_turned_back: 0,
            ends_damaged: 0,
            ends_backwards: 0,
            ends_low_progress: 0,
            ends_truncated: 0,
            action_std_throttle_brake: CsvF64(f64::from(rollout_log_std[0]).exp()),
            action_std_steer: CsvF64(f64::from(rollout_log_std[1]).exp()),
            action_out_of_bound_share: CsvF64(bounds.out_of_bound_share),
            action_penalty_per_step: CsvF64(bounds.penalty_per_step),
        }
        .with_ends(&roll.ends);
        logs.append(&row, state.global_step)?;
        logs.append_episodes(&roll.ended)?;
        progress.set_message(format!("{:.0} steps/s  test {:.0} m", sps, row.test_distance_m.0));
        progress.set_position(state.global_step);

        // checkpoint
        if state.update % cfg.checkpoint_every_updates == 0 {
            (state.progress_bytes, state.events_bytes, state.episodes_bytes) =
                logs.synced_lens()?;
            checkpoint(learner, &venv.snapshot(), &state, &rng, &ck_dir)?;
            crate::plot::laps::learning(out, &out.join("learning.png")).context("learning plot")?;
        }
    }
    (state.progress_bytes, state.events_bytes, state.episodes_bytes) = logs.synced_lens()?;
    checkpoint(learner, &venv.snapshot(), &state, &rng, &ck_dir)?;
    progress.finish();
    Ok(state)
}
