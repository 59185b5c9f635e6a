//! The PPO training loop, top to bottom as in CleanRL's `ppo_continuous_action.py`:
//! rollout → GAE → epochs of shuffled minibatches → log → test episode → checkpoint.

use super::PpoConfig;
use super::gae::gae;
use super::tensorboard::EventWriter;
use crate::env::{Env, Observation, RunFile, Shared, VecEnv};
use crate::telemetry::{EpisodeSummary, write_atomic};
use anyhow::{Context, Result};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What the policy returns for a batch of observations.
pub struct ActOut {
    /// Raw (unclipped) actions, sampled or the mean.
    pub actions: Vec<[f32; 2]>,
    pub logp: Vec<f32>,
    pub values: Vec<f32>,
}

/// One minibatch for an update.
pub struct Minibatch<'a> {
    pub obs: &'a [f32],
    pub n: usize,
    pub actions: &'a [[f32; 2]],
    pub old_logp: &'a [f32],
    pub advantages: &'a [f32],
    pub returns: &'a [f32],
    pub old_values: &'a [f32],
}

/// Diagnostics of one gradient step.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct UpdateStats {
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_frac: f64,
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
    /// Actions for `n` observations (flattened, f32); sampled with `rng` unless `deterministic`.
    fn act(&mut self, obs: &[f32], n: usize, rng: &mut ChaCha8Rng, deterministic: bool) -> ActOut;
    /// One gradient step on the PPO loss.
    fn update(&mut self, mb: &Minibatch, lr: f64) -> UpdateStats;
    /// Writes model and optimiser state into `dir`.
    fn save(&self, dir: &Path) -> Result<()>;
    /// Reads what `save` wrote.
    fn load(&mut self, dir: &Path) -> Result<()>;
    /// The burn backend the network runs on.
    fn backend(&self) -> super::backend::BackendKind;
    /// Tells the learner what comes next (nothing to do unless its backend tunes itself to it).
    fn set_phase(&mut self, phase: Phase) {
        let _ = phase;
    }
}

/// A pixel as network input, in [0, 1].
#[inline]
fn pixel_to_f32(v: u8) -> f32 {
    v as f32 / 255.0
}

/// Observation as network input: pixels scaled to [0, 1].
pub fn obs_to_f32(o: &Observation, out: &mut Vec<f32>) {
    match o {
        Observation::Pixels(p) => out.extend(p.iter().map(|&v| pixel_to_f32(v))),
        Observation::State(s) => out.extend_from_slice(s),
    }
}

/// The rollout's observations as the environments gave them: pixels as bytes (for the paper's 3,072
/// stacked frames of 4x84x84, 87 MB instead of 347 MB as f32), state vectors as f32.
enum RolloutObs {
    Pixels(Vec<u8>),
    State(Vec<f32>),
}

impl RolloutObs {
    fn new(first: &Observation, len: usize) -> Self {
        match first {
            Observation::Pixels(_) => RolloutObs::Pixels(vec![0; len]),
            Observation::State(_) => RolloutObs::State(vec![0.0; len]),
        }
    }

    /// Stores observation `o` as row `i` of `dim` values.
    fn store(&mut self, i: usize, dim: usize, o: &Observation) {
        match (self, o) {
            (RolloutObs::Pixels(b), Observation::Pixels(p)) => b[i * dim..(i + 1) * dim].copy_from_slice(p),
            (RolloutObs::State(b), Observation::State(v)) => b[i * dim..(i + 1) * dim].copy_from_slice(v),
            _ => unreachable!("an environment's observations are all of one kind"),
        }
    }

    /// Rows `rows` as network input (as [`obs_to_f32`]) into `out`, one row per thread task.
    fn gather(&self, rows: &[usize], dim: usize, out: &mut Vec<f32>) {
        use rayon::prelude::*;
        out.resize(rows.len() * dim, 0.0);
        let dst = out.par_chunks_mut(dim).zip(rows.par_iter());
        match self {
            RolloutObs::Pixels(b) => dst.for_each(|(o, &i)| o.iter_mut().zip(&b[i * dim..(i + 1) * dim]).for_each(|(o, &v)| *o = pixel_to_f32(v))),
            RolloutObs::State(b) => dst.for_each(|(o, &i)| o.copy_from_slice(&b[i * dim..(i + 1) * dim])),
        }
    }
}

/// Counters and random states saved with a checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainState {
    pub global_step: u64,
    pub update: u64,
    pub next_test_step: u64,
    /// ChaCha8 state of the action sampler and the minibatch shuffler: seed and word position.
    pub rng_seed: [u8; 32],
    pub rng_word_pos: u128,
    pub env_seed: u64,
    pub episodes: u64,
    pub best_test_distance_m: f64,
    pub first_lap_step: Option<u64>,
    pub first_lap_wall_s: Option<f64>,
    pub wall_s: f64,
    /// Lengths of `progress.csv` and of the TensorBoard event file when the checkpoint was taken:
    /// `--resume` cuts the logs back to them, so updates redone after a crash are not logged twice
    /// (absent in checkpoints written before these fields existed: nothing is cut).
    #[serde(default)]
    pub progress_bytes: Option<u64>,
    #[serde(default)]
    pub events_bytes: Option<u64>,
}

/// One row of `progress.csv`.
/// `env_s`, `policy_s`, `learn_s` and `test_s` split the update's wall time: stepping the
/// environments (physics and camera), the rollout's forward passes, the gradient steps, the test
/// episode; `grad_steps` is the number of minibatch steps taken (fewer than epochs × minibatches
/// when `target_kl` stopped the update early); `ends_*` count the training episodes that ended
/// this update by each reason.
pub const PROGRESS_COLUMNS: [&str; 29] = [
    "update", "global_step", "wall_s", "steps_per_s", "learning_rate", "episodes", "mean_return", "mean_length", "mean_distance_m",
    "policy_loss", "value_loss", "entropy", "approx_kl", "clip_frac", "explained_variance", "test_distance_m", "test_lap_time_s",
    "env_s", "policy_s", "learn_s", "test_s", "grad_steps",
    "ends_finished", "ends_off_track", "ends_turned_back", "ends_damaged", "ends_backwards", "ends_low_progress", "ends_truncated",
];

/// How training episodes ended, in the order of the `ends_*` columns (TensorBoard: `episodes/ends_*`).
const END_REASONS: [&str; 7] = ["finished", "off_track", "turned_back", "damaged", "backwards", "low_progress", "truncated"];

fn rng_state(r: &ChaCha8Rng) -> ([u8; 32], u128) {
    (r.get_seed(), r.get_word_pos())
}

fn rng_from(seed: [u8; 32], pos: u128) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::from_seed(seed);
    r.set_word_pos(pos);
    r
}

/// Runs a test episode with the mean action; records it to `dir/test_<step>`.
pub fn test_episode(learner: &mut dyn Learner, shared: Arc<Shared>, max_steps: u64, dir: &Path, step: u64, seed: u64) -> Result<EpisodeSummary> {
    let mut env = Env::new(shared, seed)?;
    env.core.record_to(Some(dir.to_path_buf()));
    let (mut obs, _) = env.reset(Some(seed))?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut buf = Vec::new();
    for _ in 0..max_steps {
        buf.clear();
        obs_to_f32(&obs, &mut buf);
        let a = learner.act(&buf, 1, &mut rng, true).actions[0];
        let r = env.step([a[0] as f64, a[1] as f64])?;
        if let Some(ep) = r.info.episode {
            let from = dir.join("episode_00000");
            for ext in ["csv", "json"] {
                std::fs::rename(from.with_extension(ext), dir.join(format!("test_{step:010}.{ext}")))?;
            }
            return Ok(ep);
        }
        obs = r.observation;
    }
    anyhow::bail!("test episode did not end in {max_steps} steps (max_steps of the env is larger than test_max_steps)")
}

/// Appends one line per (re)start to `out/sessions.csv`: when, from which step, on which backend and
/// how many cores, so a run's record says where each part of it was computed.
fn log_session(out: &Path, state: &TrainState, backend: super::backend::BackendKind, cores: usize, env_threads: usize) -> Result<()> {
    let path = out.join("sessions.csv");
    let mut text = std::fs::read_to_string(&path).unwrap_or_else(|_| "unix_time_s,global_step,wall_s,backend,backend_threads,cores,env_threads\n".into());
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    text.push_str(&format!("{now},{},{:.1},{},{},{cores},{env_threads}\n", state.global_step, state.wall_s, backend.name(), backend.threads()));
    Ok(write_atomic(&path, text.as_bytes())?)
}

/// Trains as the run file says, into `out`; with `resume` continues from `out/checkpoint`.
pub fn train(run: &RunFile, run_text: &str, learner: &mut dyn Learner, out: &Path, resume: bool, stop: &AtomicBool) -> Result<TrainState> {
    train_with_budget(run, run_text, learner, out, resume, stop, None)
}

/// [`train`] that also stops (with a checkpoint) once this invocation has taken `budget` steps.
pub fn train_with_budget(run: &RunFile, run_text: &str, learner: &mut dyn Learner, out: &Path, resume: bool, stop: &AtomicBool, budget: Option<u64>) -> Result<TrainState> {
    let cfg: &PpoConfig = &run.ppo;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let ck_dir = out.join("checkpoint");
    let mut state = if resume {
        let text = std::fs::read_to_string(ck_dir.join("state.json")).with_context(|| format!("--resume: no checkpoint in {}", ck_dir.display()))?;
        let s: TrainState = serde_json::from_str(&text).with_context(|| format!("{}: malformed checkpoint state", ck_dir.join("state.json").display()))?;
        let saved = std::fs::read_to_string(out.join("config.toml")).unwrap_or_default();
        anyhow::ensure!(saved == run_text, "--resume: the run file differs from the one this run started with ({})", out.join("config.toml").display());
        learner.load(&ck_dir)?;
        let progress = out.join("progress.csv");
        anyhow::ensure!(progress.exists(), "--resume: {} is missing", progress.display());
        if let Some(len) = s.progress_bytes {
            cut_log(&progress, len)?;
        }
        upgrade_progress(&progress)?;
        if let (Some(ev), Some(len)) = (super::tensorboard::event_file(out), s.events_bytes) {
            cut_log(&ev, len)?;
        }
        s
    } else {
        anyhow::ensure!(!ck_dir.exists(), "{} already holds a run; use --resume to continue it or another --out", out.display());
        // logs of an attempt that crashed before its first checkpoint belong to no run: start them anew
        for stale in [out.join("progress.csv"), out.join("sessions.csv")].into_iter().chain(super::tensorboard::event_file(out)) {
            if stale.exists() {
                std::fs::remove_file(&stale).with_context(|| format!("cannot remove the stale log {}", stale.display()))?;
            }
        }
        write_atomic(&out.join("config.toml"), run_text.as_bytes())?;
        let r = ChaCha8Rng::seed_from_u64(cfg.seed);
        let (seed, pos) = rng_state(&r);
        TrainState { global_step: 0, update: 0, next_test_step: cfg.test_every_steps, rng_seed: seed, rng_word_pos: pos, env_seed: cfg.seed.wrapping_mul(1000), episodes: 0, best_test_distance_m: 0.0, first_lap_step: None, first_lap_wall_s: None, wall_s: 0.0, progress_bytes: None, events_bytes: None }
    };
    let shared = run.shared()?;
    let n_envs = run.env.instances;
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let threads = if cfg.env_threads == 0 { cores } else { cfg.env_threads };
    log_session(out, &state, learner.backend(), cores, threads)?;
    let mut venv = VecEnv::new(shared.clone(), n_envs, threads)?;
    // each (re)start begins fresh episodes from its own seed: no step is lost or repeated
    let mut obs: Vec<Observation> = venv.reset(state.env_seed + state.update * n_envs as u64)?.into_iter().map(|o| o.0).collect();
    let mut rng = rng_from(state.rng_seed, state.rng_word_pos);
    let obs_dim = match &obs[0] {
        Observation::Pixels(p) => p.len(),
        Observation::State(s) => s.len(),
    };
    let batch = cfg.n_steps * n_envs;
    let num_updates = cfg.total_steps.div_ceil(batch as u64);
    let mut tb = EventWriter::open(out)?;
    let progress_path = out.join("progress.csv");
    if !progress_path.exists() {
        write_atomic(&progress_path, format!("{}\n", PROGRESS_COLUMNS.join(",")).as_bytes())?;
    }
    let tests_dir = out.join("tests");
    std::fs::create_dir_all(&tests_dir)?;
    let bar = indicatif::ProgressBar::new(num_updates * batch as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps {msg}").expect("valid template"));
    bar.set_position(state.global_step);
    let t_start = std::time::Instant::now();
    let wall0 = state.wall_s;

    let mut b_obs = RolloutObs::new(&obs[0], batch * obs_dim);
    let mut b_act = vec![[0f32; 2]; batch];
    let mut b_logp = vec![0f32; batch];
    let mut b_val = vec![0f32; batch];
    let mut b_rew = vec![0f32; batch];
    let mut b_done = vec![0f32; batch];
    let mut flat = Vec::with_capacity(n_envs * obs_dim);
    let mut last_test: Option<EpisodeSummary> = None;
    let end_tags: Vec<String> = END_REASONS.iter().map(|r| format!("episodes/ends_{r}")).collect();

    let start_step = state.global_step;
    while state.update < num_updates && !stop.load(Ordering::SeqCst) && budget.is_none_or(|b| state.global_step - start_step < b) {
        let t_update = std::time::Instant::now();
        let lr = cfg.learning_rate(state.global_step);
        let (mut ep_ret, mut ep_len, mut ep_dist, mut ep_n) = (0.0, 0.0, 0.0, 0u64);
        let (mut env_s, mut policy_s) = (0.0, 0.0);
        let mut ends = [0u64; END_REASONS.len()];
        learner.set_phase(Phase::Rollout);
        for t in 0..cfg.n_steps {
            flat.clear();
            for (e, o) in obs.iter().enumerate() {
                obs_to_f32(o, &mut flat);
                b_obs.store(t * n_envs + e, obs_dim, o);
            }
            let t0 = std::time::Instant::now();
            let a = learner.act(&flat, n_envs, &mut rng, false);
            let actions: Vec<[f64; 2]> = a.actions.iter().map(|x| [x[0] as f64, x[1] as f64]).collect();
            let t1 = std::time::Instant::now();
            let results = venv.step(&actions)?;
            policy_s += (t1 - t0).as_secs_f64();
            env_s += t1.elapsed().as_secs_f64();
            // truncated episodes bootstrap from the value of their final observation
            let mut trunc_idx = Vec::new();
            for (e, r) in results.iter().enumerate() {
                let i = t * n_envs + e;
                b_act[i] = a.actions[e];
                b_logp[i] = a.logp[e];
                b_val[i] = a.values[e];
                b_rew[i] = r.reward as f32;
                b_done[i] = if r.terminated || r.truncated { 1.0 } else { 0.0 };
                if r.truncated {
                    trunc_idx.push(e);
                }
                if let Some(ep) = &r.info.episode {
                    ep_ret += ep.episode_return;
                    ep_len += ep.steps as f64;
                    ep_dist += ep.distance_m;
                    ep_n += 1;
                    if let Some(k) = END_REASONS.iter().position(|&r| r == ep.termination) {
                        ends[k] += 1;
                    }
                }
            }
            if !trunc_idx.is_empty() {
                let mut fin = Vec::new();
                for &e in &trunc_idx {
                    obs_to_f32(results[e].info.final_observation.as_ref().expect("auto-reset keeps it"), &mut fin);
                }
                let v = learner.act(&fin, trunc_idx.len(), &mut rng.clone(), true).values;
                for (k, &e) in trunc_idx.iter().enumerate() {
                    b_rew[t * n_envs + e] += cfg.gamma as f32 * v[k];
                }
            }
            obs = results.into_iter().map(|r| r.observation).collect();
            state.global_step += n_envs as u64;
        }
        state.episodes += ep_n;
        flat.clear();
        for o in &obs {
            obs_to_f32(o, &mut flat);
        }
        let last_values = learner.act(&flat, n_envs, &mut rng.clone(), true).values;
        let (adv, ret) = gae(&b_rew, &b_val, &b_done, &last_values, n_envs, cfg.gamma as f32, cfg.gae_lambda as f32);

        // optimise: epochs of shuffled minibatches
        learner.set_phase(Phase::Learn);
        let t_learn = std::time::Instant::now();
        let mut idx: Vec<usize> = (0..batch).collect();
        let mut stats = Vec::new();
        let mut mb_obs = Vec::with_capacity(cfg.minibatch_size * obs_dim);
        'epochs: for _ in 0..cfg.epochs {
            idx.shuffle(&mut rng);
            for chunk in idx.chunks(cfg.minibatch_size) {
                b_obs.gather(chunk, obs_dim, &mut mb_obs);
                let pick = |v: &[f32]| chunk.iter().map(|&i| v[i]).collect::<Vec<f32>>();
                let (acts, logp, advs, rets, vals) = (chunk.iter().map(|&i| b_act[i]).collect::<Vec<_>>(), pick(&b_logp), pick(&adv), pick(&ret), pick(&b_val));
                let mb = Minibatch { obs: &mb_obs, n: chunk.len(), actions: &acts, old_logp: &logp, advantages: &advs, returns: &rets, old_values: &vals };
                let st = learner.update(&mb, lr);
                let stop_kl = cfg.target_kl > 0.0 && st.approx_kl > cfg.target_kl;
                stats.push(st);
                if stop_kl {
                    break 'epochs;
                }
            }
        }
        let learn_s = t_learn.elapsed().as_secs_f64();
        state.update += 1;
        let m = |f: fn(&UpdateStats) -> f64| stats.iter().map(f).sum::<f64>() / stats.len().max(1) as f64;
        let var = |v: &[f32]| {
            let mean = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
            v.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / v.len() as f64
        };
        let resid: Vec<f32> = ret.iter().zip(&b_val).map(|(r, v)| r - v).collect();
        let explained = 1.0 - var(&resid) / var(&ret).max(1e-12);

        // the paper's test episode with the mean action, every `test_every_steps`
        let t_test = std::time::Instant::now();
        if state.global_step >= state.next_test_step {
            learner.set_phase(Phase::Rollout);
            let ep = test_episode(learner, shared.clone(), cfg.test_max_steps, &tests_dir, state.global_step, cfg.seed)?;
            state.best_test_distance_m = state.best_test_distance_m.max(ep.distance_m);
            if ep.lap_time_s.is_some() && state.first_lap_step.is_none() {
                state.first_lap_step = Some(state.global_step);
                state.first_lap_wall_s = Some(wall0 + t_start.elapsed().as_secs_f64());
            }
            // the plot of the latest test lap, in the paper's layout
            if let Ok(samples) = crate::telemetry::read_csv(&tests_dir.join(format!("test_{:010}.csv", state.global_step))) {
                crate::plot::laps::episode(&samples, &shared.track, shared.car.tire.radius_m, &out.join("test_lap.png"))?;
            }
            last_test = Some(ep);
            while state.next_test_step <= state.global_step {
                state.next_test_step += cfg.test_every_steps;
            }
        }
        let test_s = t_test.elapsed().as_secs_f64();
        state.wall_s = wall0 + t_start.elapsed().as_secs_f64();
        let sps = batch as f64 / t_update.elapsed().as_secs_f64();
        let nan = f64::NAN;
        let row = [
            state.update as f64, state.global_step as f64, state.wall_s, sps, lr, ep_n as f64,
            if ep_n > 0 { ep_ret / ep_n as f64 } else { nan }, if ep_n > 0 { ep_len / ep_n as f64 } else { nan }, if ep_n > 0 { ep_dist / ep_n as f64 } else { nan },
            m(|s| s.policy_loss), m(|s| s.value_loss), m(|s| s.entropy), m(|s| s.approx_kl), m(|s| s.clip_frac), explained,
            last_test.as_ref().map(|t| t.distance_m).unwrap_or(nan), last_test.as_ref().and_then(|t| t.lap_time_s).unwrap_or(nan),
            env_s, policy_s, learn_s, test_s, stats.len() as f64,
        ];
        let row: Vec<f64> = row.into_iter().chain(ends.iter().map(|&n| n as f64)).collect();
        {
            let mut f = std::fs::OpenOptions::new().append(true).open(&progress_path)?;
            let line: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            writeln!(f, "{}", line.join(","))?;
        }
        let tags: Vec<(&str, f64)> = [
            ("charts/learning_rate", row[4]), ("charts/steps_per_s", row[3]), ("charts/episodic_return", row[6]), ("charts/episodic_length", row[7]),
            ("charts/episode_distance_m", row[8]), ("losses/policy_loss", row[9]), ("losses/value_loss", row[10]), ("losses/entropy", row[11]),
            ("losses/approx_kl", row[12]), ("losses/clip_frac", row[13]), ("losses/explained_variance", row[14]), ("test/distance_m", row[15]), ("test/lap_time_s", row[16]),
        ]
        .into_iter()
        .chain(end_tags.iter().zip(&row[22..]).map(|(t, &v)| (t.as_str(), v)))
        .collect();
        tb.scalars(state.global_step, &tags)?;
        tb.flush()?;
        bar.set_position(state.global_step);
        bar.set_message(format!("{:.0} steps/s  test {:.0} m", sps, row[15]));
        if state.update % cfg.checkpoint_every_updates == 0 {
            (state.progress_bytes, state.events_bytes) = (Some(synced_len(&progress_path)?), Some(tb.synced_len()?));
            checkpoint(learner, &state, &rng, &ck_dir)?;
            crate::plot::laps::learning(out, &out.join("learning.png")).map_err(|e| anyhow::anyhow!("learning plot: {e}"))?;
        }
    }
    (state.progress_bytes, state.events_bytes) = (Some(synced_len(&progress_path)?), Some(tb.synced_len()?));
    checkpoint(learner, &state, &rng, &ck_dir)?;
    bar.finish_and_clear();
    Ok(state)
}

/// A `progress.csv` written by an earlier version, whose columns are a prefix of today's, gets the
/// new columns (NaN in its old rows) so that the run can go on; any other layout is an error.
fn upgrade_progress(p: &Path) -> Result<()> {
    let text = std::fs::read_to_string(p).with_context(|| format!("--resume: cannot read {}", p.display()))?;
    let header = text.lines().next().unwrap_or("");
    let now = PROGRESS_COLUMNS.join(",");
    if header == now {
        return Ok(());
    }
    let old: Vec<&str> = header.split(',').collect();
    anyhow::ensure!(
        !header.is_empty() && old.len() < PROGRESS_COLUMNS.len() && old[..] == PROGRESS_COLUMNS[..old.len()],
        "--resume: {} has other columns than this version writes ({now}); start a new run",
        p.display()
    );
    let pad = ",NaN".repeat(PROGRESS_COLUMNS.len() - old.len());
    let mut out = format!("{now}\n");
    for line in text.lines().skip(1).filter(|l| !l.is_empty()) {
        out.push_str(line);
        out.push_str(&pad);
        out.push('\n');
    }
    Ok(write_atomic(p, out.as_bytes())?)
}

/// A log's length once what was written is on disk (the checkpoint that records it is synced too).
fn synced_len(p: &Path) -> Result<u64> {
    let f = std::fs::File::open(p).with_context(|| format!("cannot open {}", p.display()))?;
    f.sync_data().with_context(|| format!("cannot sync {}", p.display()))?;
    Ok(f.metadata()?.len())
}

/// Cuts a log written after the last checkpoint back to its length at that checkpoint. A log that
/// is shorter (rows lost in a system crash) is kept as it is, with a warning.
fn cut_log(p: &Path, len: u64) -> Result<()> {
    let f = std::fs::OpenOptions::new().write(true).open(p).with_context(|| format!("--resume: cannot open {}", p.display()))?;
    let now = f.metadata()?.len();
    if now < len {
        eprintln!("warning: --resume: {} is shorter ({now} bytes) than at the checkpoint ({len} bytes); some logged updates are missing", p.display());
        return Ok(());
    }
    f.set_len(len)?;
    Ok(())
}

/// Writes the checkpoint folder atomically: into `checkpoint.tmp`, then renamed over `checkpoint`.
pub fn checkpoint(learner: &dyn Learner, state: &TrainState, rng: &ChaCha8Rng, dir: &Path) -> Result<()> {
    let mut s = state.clone();
    (s.rng_seed, s.rng_word_pos) = rng_state(rng);
    let tmp: PathBuf = dir.with_extension("tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp)?;
    learner.save(&tmp)?;
    write_atomic(&tmp.join("state.json"), serde_json::to_string_pretty(&s)?.as_bytes())?;
    let old = dir.with_extension("old");
    if dir.exists() {
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        std::fs::rename(dir, &old)?;
    }
    std::fs::rename(&tmp, dir)?;
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn end_columns_follow_the_end_reasons() {
        let cols: Vec<String> = super::END_REASONS.iter().map(|r| format!("ends_{r}")).collect();
        assert_eq!(super::PROGRESS_COLUMNS[super::PROGRESS_COLUMNS.len() - cols.len()..], cols[..]);
    }
}
