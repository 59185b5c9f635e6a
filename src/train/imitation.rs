//! Imitation of a classical driver: DAgger (Ross, Gordon & Bagnell 2011, "A reduction of imitation
//! learning and structured prediction to no-regret online learning"), the labelled pre-training
//! variant beside from-scratch PPO.
//!
//! Round 0 is behaviour cloning: the expert drives and its controls label every observation. In
//! round i the expert's controls are applied at each step with probability β_i = `beta_decay`^i and
//! the policy's mean action otherwise, so the data comes more and more from where the policy itself
//! goes; the expert labels every observation, all rounds' data is kept, and after each round the
//! policy's mean is fitted to the labels by squared error, each action's divided by its labels'
//! variance (the Gaussian's negative log-likelihood at a fixed standard deviation per action; the
//! log-std and the value head are not trained).
//! The policy sees only what the run file's `[env]` gives it (pixels); the expert sees the
//! simulator. After each round the deterministic test episode of training runs from `ppo.seed`'s
//! start.
//!
//! Each round's policy is kept in `round_NN/`; `--resume` collects the finished rounds' data again
//! with their kept policies (collection and fitting are deterministic, so the data is the same) and
//! goes on from the last one; it may be given more `rounds` than the run began with (each round's
//! seeds are its own, so the run is the one that had them from the start).

use super::{RunFile, obs_to_f32, test_episode};
use crate::config::{Check, ConfigError};
use crate::driver::{Driver, DriverKind};
use crate::env::{Env, Observation, Shared};
use crate::files::{write_atomic, write_csv_atomic};
use crate::ppo::{Learner, Phase};
use crate::progress::Progress;
use crate::telemetry::CsvF64;
use anyhow::{Context, Result};
use chacha20::ChaCha8Rng;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The `[imitation]` table of a run file: every hyper-parameter of DAgger.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImitationConfig {
    /// The driver imitated: `"racing"` (its racing line at the QSS speed profile, uniform
    /// margins: `drive --driver racing`) or `"baseline"`.
    pub expert: DriverKind,
    /// Rounds of collect → aggregate → fit; round 0 is behaviour cloning.
    pub rounds: usize,
    /// Control steps collected per round.
    pub steps_per_round: u64,
    /// The expert's share of the controls in round i is `beta_decay`^i (drawn per step).
    pub beta_decay: f64,
    /// Passes over all data collected so far after each round.
    pub epochs: usize,
    /// Samples per gradient step.
    pub minibatch_size: usize,
    /// Adam's learning rate (Adam's ε and the gradient-norm clip are `[ppo]`'s).
    pub lr: f64,
}

impl ImitationConfig {
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        ck.range("imitation.rounds", self.rounds as f64, 1.0, 100.0)?;
        ck.range("imitation.steps_per_round", self.steps_per_round as f64, 1.0, 1e7)?;
        ck.range("imitation.beta_decay", self.beta_decay, 0.0, 1.0)?;
        ck.range("imitation.epochs", self.epochs as f64, 1.0, 1000.0)?;
        ck.range("imitation.minibatch_size", self.minibatch_size as f64, 1.0, 65536.0)?;
        ck.positive("imitation.lr", self.lr)
    }

    /// The expert's share of the controls in `round`.
    pub fn beta(&self, round: usize) -> f64 {
        self.beta_decay.powi(round as i32)
    }
}

/// One round, a row of `imitation.csv`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RoundRow {
    pub round: usize,
    /// The expert's share of the controls asked for (β) and applied.
    pub beta: f64,
    pub expert_share: f64,
    /// Samples in the aggregated data after the round.
    pub samples: usize,
    /// Episodes that ended during the round's collection, and their mean distance, m.
    pub episodes: u64,
    pub mean_distance_m: f64,
    /// The policy's mean against the labels, each action's squared error as a share of its labels'
    /// variance, averaged over the two (0: the expert exactly; 1: no better than the labels' mean):
    /// on the round's new data before the fit (how far the policy is from the expert where it
    /// drove), and in the fit's last epoch.
    pub loss_new: f64,
    pub loss: f64,
    /// The test episode after the round: distance, m; lap time, s (empty without a lap).
    pub test_distance_m: f64,
    pub test_lap_time_s: Option<f64>,
    pub test_end: String,
    /// Wall time of the run when the round ended, s.
    pub wall_s: f64,
}

/// The aggregated data: observations and the expert's controls `[throttle_brake, steer]`.
#[derive(Default)]
struct Dataset {
    obs: Vec<Observation>,
    labels: Vec<[f32; 2]>,
}

impl Dataset {
    /// Each action component's weight in the loss: one over its labels' variance (at least 1e-4),
    /// so the loss is each component's squared error as a share of its labels' variance, averaged
    /// (0: the expert exactly; 1: no better than the labels' mean). Unweighted, the pedal's large
    /// swings would hide the steering's small but decisive errors.
    fn weights(&self) -> [f32; 2] {
        let n = self.labels.len().max(1) as f64;
        let mut w = [0.0f32; 2];
        for (k, wk) in w.iter_mut().enumerate() {
            let mean = self.labels.iter().map(|l| l[k] as f64).sum::<f64>() / n;
            let var = self.labels.iter().map(|l| (l[k] as f64 - mean).powi(2)).sum::<f64>() / n;
            *wk = (1.0 / var.max(1e-4)) as f32;
        }
        w
    }
}

/// What one round's collection did.
struct Collection {
    expert_share: f64,
    episodes: u64,
    mean_distance_m: f64,
}

/// The folder of round `k`'s policy.
pub fn round_dir(out: &Path, k: usize) -> PathBuf {
    out.join(format!("round_{k:02}"))
}

/// Runs DAgger as the run file's `[imitation]` says, into `out` (`config.toml`, `imitation.csv`,
/// `round_NN/`, `checkpoint/` (the last round's policy, for `griplimit eval`), `tests/`).
pub fn imitate(
    run: &RunFile,
    run_text: &str,
    learner: &mut dyn Learner,
    out: &Path,
    resume: bool,
    stop: &AtomicBool,
) -> Result<Vec<RoundRow>> {
    let cfg = run.imitation.as_ref().context("the run file has no [imitation] table")?;
    let shared = run.shared()?;
    let mut expert = cfg.expert.make(&shared.track, &shared.car, None, shared.sim.gravity_mps2);
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let csv_path = out.join("imitation.csv");
    let mut rows: Vec<RoundRow> = Vec::new();
    let mut done = 0;
    if resume {
        let saved = std::fs::read_to_string(out.join("config.toml")).unwrap_or_default();
        anyhow::ensure!(
            without_rounds(&saved) == without_rounds(run_text),
            "--resume: the run file differs from the one this run started with ({}) in more than imitation.rounds",
            out.join("config.toml").display()
        );
        done = (0..).take_while(|&k| round_dir(out, k).join("model.bpk").exists()).count();
        anyhow::ensure!(
            done <= cfg.rounds,
            "--resume: imitation.rounds = {} but {done} rounds are kept in {}: expected at least {done}",
            cfg.rounds,
            out.display()
        );
        if saved != run_text {
            // more rounds: the earlier ones are the same, as each round's seeds are its own
            write_atomic(&out.join("config.toml"), run_text.as_bytes())?;
        }
        let mut reader = csv::Reader::from_path(&csv_path)
            .with_context(|| format!("--resume: cannot read {}", csv_path.display()))?;
        for r in reader.deserialize::<RoundRow>().take(done) {
            rows.push(r.with_context(|| format!("--resume: {}", csv_path.display()))?);
        }
        anyhow::ensure!(
            rows.len() == done,
            "--resume: {} has {} rows for {done} kept rounds",
            csv_path.display(),
            rows.len()
        );
    } else {
        anyhow::ensure!(
            !round_dir(out, 0).exists(),
            "{} already holds an imitation run; use --resume to continue it or another --out",
            out.display()
        );
        write_atomic(&out.join("config.toml"), run_text.as_bytes())?;
    }
    let start = Instant::now();
    let wall_before = rows.last().map_or(0.0, |r| r.wall_s);
    let mut data = Dataset::default();
    let mut bar = Progress::new("imitation", cfg.rounds as u64, "rounds");
    // the kept rounds: their data again, collected with the policy each of them was collected with
    for k in 0..done {
        if k > 0 {
            // only the network drives the collection; the last kept round's optimiser is loaded below
            learner.load_model(&round_dir(out, k - 1))?;
        }
        collect(cfg, &shared, learner, expert.as_mut(), run.ppo.seed, k, &mut data)?;
        bar.set_position(k as u64 + 1);
    }
    if done > 0 {
        learner.load(&round_dir(out, done - 1))?;
        bar.println(&format!("resumed after round {}: {} samples", done - 1, data.labels.len()));
    }
    for k in done..cfg.rounds {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let first = data.labels.len();
        let c = collect(cfg, &shared, learner, expert.as_mut(), run.ppo.seed, k, &mut data)?;
        let loss_new = policy_error(cfg, learner, &data, first);
        let loss = fit(cfg, learner, &data, run.ppo.seed, k);
        let test = test_episode(
            learner,
            shared.clone(),
            run.ppo.test_max_steps,
            run.ppo.test_action,
            &out.join("tests"),
            k as u64,
            run.ppo.seed,
        )?;
        let row = RoundRow {
            round: k,
            beta: cfg.beta(k),
            expert_share: c.expert_share,
            samples: data.labels.len(),
            episodes: c.episodes,
            mean_distance_m: c.mean_distance_m,
            loss_new,
            loss,
            test_distance_m: test.summary.distance_m,
            test_lap_time_s: test.summary.lap_time_s,
            test_end: test.summary.end_name().to_string(),
            wall_s: wall_before + start.elapsed().as_secs_f64(),
        };
        bar.println(&format!(
            "round {k}: beta {:.3}, {} samples, loss {:.4} on the new data, {:.4} after the fit; test {:.0} m, {}",
            row.beta,
            row.samples,
            row.loss_new,
            row.loss,
            row.test_distance_m,
            row.test_lap_time_s.map_or(format!("no lap ({})", row.test_end), |t| format!("lap {t:.2} s"))
        ));
        save_round(learner, out, k)?;
        rows.push(row);
        write_csv_atomic(&csv_path, &rows.iter().map(CsvRow::from).collect::<Vec<_>>())?;
        bar.set_position(k as u64 + 1);
    }
    bar.finish();
    Ok(rows)
}

/// A run file's TOML without `imitation.rounds` (a resumed run may be given more rounds); `None` if
/// it does not parse.
fn without_rounds(text: &str) -> Option<toml::Table> {
    let mut t: toml::Table = toml::from_str(text).ok()?;
    if let Some(toml::Value::Table(i)) = t.get_mut("imitation") {
        i.remove("rounds");
    }
    Some(t)
}

/// A round's policy into `round_NN/` and `checkpoint/`, each written beside and renamed.
fn save_round(learner: &dyn Learner, out: &Path, k: usize) -> Result<()> {
    for dir in [round_dir(out, k), out.join("checkpoint")] {
        let tmp = dir.with_extension("tmp");
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp)?;
        }
        std::fs::create_dir_all(&tmp)?;
        learner.save(&tmp)?;
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        std::fs::rename(&tmp, &dir)
            .with_context(|| format!("cannot rename {} to {}", tmp.display(), dir.display()))?;
    }
    Ok(())
}

/// `imitation.csv`'s row as written (floats in full, an empty cell for no lap).
#[derive(Serialize)]
struct CsvRow {
    round: usize,
    beta: CsvF64,
    expert_share: CsvF64,
    samples: usize,
    episodes: u64,
    mean_distance_m: CsvF64,
    loss_new: CsvF64,
    loss: CsvF64,
    test_distance_m: CsvF64,
    test_lap_time_s: Option<CsvF64>,
    test_end: String,
    wall_s: CsvF64,
}

impl From<&RoundRow> for CsvRow {
    fn from(r: &RoundRow) -> Self {
        Self {
            round: r.round,
            beta: CsvF64(r.beta),
            expert_share: CsvF64(r.expert_share),
            samples: r.samples,
            episodes: r.episodes,
            mean_distance_m: CsvF64(r.mean_distance_m),
            loss_new: CsvF64(r.loss_new),
            loss: CsvF64(r.loss),
            test_distance_m: CsvF64(r.test_distance_m),
            test_lap_time_s: r.test_lap_time_s.map(CsvF64),
            test_end: r.test_end.clone(),
            wall_s: CsvF64(r.wall_s),
        }
    }
}

/// Seeds of round `k`: its environment, and its draws of who drives.
fn round_seed(seed: u64, k: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(k as u64 + 1)
}

/// Collects round `k`'s steps into `data`: the expert labels every observation; it drives with
/// probability β, the policy's mean action otherwise.
fn collect(
    cfg: &ImitationConfig,
    shared: &Arc<Shared>,
    learner: &mut dyn Learner,
    expert: &mut dyn Driver,
    seed: u64,
    k: usize,
    data: &mut Dataset,
) -> Result<Collection> {
    learner.set_phase(Phase::Rollout);
    let s = round_seed(seed, k);
    let mut env = Env::new(shared.clone(), s)?;
    let mut rng = ChaCha8Rng::seed_from_u64(s);
    let beta = cfg.beta(k);
    let (mut obs, _) = env.reset(Some(s))?;
    let (mut by_expert, mut episodes, mut distance) = (0u64, 0u64, 0.0);
    let mut buf = Vec::new();
    for _ in 0..cfg.steps_per_round {
        let c = expert.act(&env.core.sim).clipped();
        let label = [c.throttle_brake() as f32, c.steer as f32];
        let action = if rng.random::<f64>() < beta {
            by_expert += 1;
            label
        } else {
            buf.clear();
            obs_to_f32(&obs, &mut buf);
            learner.act(&buf, 1, &mut rng, true).actions[0]
        };
        let r = env.step([action[0] as f64, action[1] as f64])?;
        data.obs.push(std::mem::replace(&mut obs, r.observation));
        data.labels.push(label);
        if let Some(ep) = r.info.episode {
            episodes += 1;
            distance += ep.distance_m;
            obs = env.reset(None)?.0;
        }
    }
    Ok(Collection {
        expert_share: by_expert as f64 / cfg.steps_per_round as f64,
        episodes,
        mean_distance_m: if episodes > 0 { distance / episodes as f64 } else { f64::NAN },
    })
}

/// `epochs` passes of shuffled minibatches over all data; the mean loss of the last pass.
fn fit(
    cfg: &ImitationConfig,
    learner: &mut dyn Learner,
    data: &Dataset,
    seed: u64,
    k: usize,
) -> f64 {
    learner.set_phase(Phase::Learn);
    let weights = data.weights();
    let mut rng = ChaCha8Rng::seed_from_u64(round_seed(seed, k) ^ 0x05ee_df17);
    let mut order: Vec<usize> = (0..data.labels.len()).collect();
    let (mut flat, mut targets) = (Vec::new(), Vec::new());
    let mut last = 0.0;
    for _ in 0..cfg.epochs {
        order.shuffle(&mut rng);
        let (mut sum, mut n) = (0.0, 0usize);
        for chunk in order.chunks(cfg.minibatch_size) {
            flat.clear();
            targets.clear();
            for &i in chunk {
                obs_to_f32(&data.obs[i], &mut flat);
                targets.push(data.labels[i]);
            }
            let l = learner.imitate(&flat, chunk.len(), &targets, weights, cfg.lr);
            sum += l * chunk.len() as f64;
            n += chunk.len();
        }
        last = sum / n.max(1) as f64;
    }
    last
}

/// The policy's mean actions against the labels of `data` from `first` on, weighted as the fit's loss.
fn policy_error(
    cfg: &ImitationConfig,
    learner: &mut dyn Learner,
    data: &Dataset,
    first: usize,
) -> f64 {
    learner.set_phase(Phase::Learn);
    let w = data.weights();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (mut flat, mut sum) = (Vec::new(), 0.0);
    let idx: Vec<usize> = (first..data.labels.len()).collect();
    for chunk in idx.chunks(cfg.minibatch_size) {
        flat.clear();
        for &i in chunk {
            obs_to_f32(&data.obs[i], &mut flat);
        }
        let out = learner.act(&flat, chunk.len(), &mut rng, true);
        for (a, &i) in out.actions.iter().zip(chunk) {
            let l = data.labels[i];
            sum += 0.5 * (w[0] * (a[0] - l[0]).powi(2) + w[1] * (a[1] - l[1]).powi(2)) as f64;
        }
    }
    sum / idx.len().max(1) as f64
}
