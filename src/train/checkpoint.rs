//! A run's checkpoint folder (`checkpoint/`: the learner's files, the training environments'
//! state `envs.mpk` and `state.json`), written atomically, and what `--resume` does with the logs
//! written after it.

use crate::env::{EpisodeSummary, VecEnvSnapshot};
use crate::files::write_atomic;
use crate::ppo::reward_scale::RewardScaler;
use crate::ppo::{Learner, PpoConfig, RewardScaling};
use crate::telemetry::DrivingMetrics;
use anyhow::{Context, Result};
use chacha20::ChaCha8Rng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Counters and random states saved with a checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
    /// The fastest test lap so far, s, and the step it was driven at (its policy is kept in
    /// `best_lap/`, a checkpoint folder `eval --checkpoint` reads).
    #[serde(default)]
    pub best_lap_s: Option<f64>,
    #[serde(default)]
    pub best_lap_step: Option<u64>,
    /// The fastest clean test lap so far (|track_pos| <= 1, no damage), s, and its step (its
    /// policy in `best_clean_lap/`; none in a checkpoint from a build before it).
    #[serde(default)]
    pub best_clean_lap_s: Option<f64>,
    #[serde(default)]
    pub best_clean_lap_step: Option<u64>,
    pub first_lap_wall_s: Option<f64>,
    pub wall_s: f64,
    /// Lengths of `progress.csv` and of the TensorBoard event file when the checkpoint was taken,
    /// bytes: `--resume` cuts the logs back to them, so updates redone after a crash are not
    /// logged twice.
    pub progress_bytes: u64,
    pub events_bytes: u64,
    /// Length of `episodes.csv` when the checkpoint was taken, bytes (0 in a checkpoint from a
    /// build before that log: `--resume` then begins it anew).
    #[serde(default)]
    pub episodes_bytes: u64,
    /// The latest test episode, which every row until the next test repeats.
    #[serde(default)]
    pub last_test: Option<TestRecord>,
    /// With `ppo.reward_scaling = "return_std"`: each instance's discounted return and their
    /// running statistics.
    #[serde(default)]
    pub reward_scaler: Option<RewardScaler>,
    /// With `ppo.action_noise_correlation` above 0: each training instance's current standard
    /// normal noise ε per action component (empty before the first rollout and after fresh
    /// episodes: then drawn anew).
    #[serde(default)]
    pub action_noise: Vec<[f32; 2]>,
}

/// What the logs keep of a test episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestRecord {
    pub summary: EpisodeSummary,
    pub metrics: DrivingMetrics,
}

/// The file of the training environments' state in a checkpoint folder.
pub const ENVS_FILE: &str = "envs.mpk";

impl TrainState {
    /// The state of a new run of `cfg` with `instances` training instances.
    pub fn fresh(cfg: &PpoConfig, instances: usize) -> Self {
        let (seed, test_every_steps) = (cfg.seed, cfg.test_every_steps);
        let (rng_seed, rng_word_pos) = rng_state(&ChaCha8Rng::seed_from_u64(seed));
        TrainState {
            global_step: 0,
            update: 0,
            next_test_step: test_every_steps,
            rng_seed,
            rng_word_pos,
            env_seed: seed.wrapping_mul(1000),
            episodes: 0,
            best_test_distance_m: 0.0,
            first_lap_step: None,
            best_lap_s: None,
            best_lap_step: None,
            best_clean_lap_s: None,
            best_clean_lap_step: None,
            first_lap_wall_s: None,
            wall_s: 0.0,
            progress_bytes: 0,
            events_bytes: 0,
            episodes_bytes: 0,
            last_test: None,
            reward_scaler: (cfg.reward_scaling == RewardScaling::ReturnStd)
                .then(|| RewardScaler::new(instances, cfg.gamma, cfg.reward_clip)),
            action_noise: Vec::new(),
        }
    }

    /// Reads `dir/state.json`; first finishes a checkpoint write that was cut off between its two
    /// renames (`checkpoint.tmp` complete, or only `checkpoint.old` left).
    pub fn load(dir: &Path) -> Result<Self> {
        recover(dir)?;
        let p = dir.join("state.json");
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("--resume: no checkpoint in {}", dir.display()))?;
        serde_json::from_str(&text)
            .with_context(|| format!("{}: malformed checkpoint state", p.display()))
    }

    /// The action sampler's and shuffler's generator.
    pub fn rng(&self) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::from_seed(self.rng_seed);
        r.set_word_pos(self.rng_word_pos);
        r
    }
}

fn rng_state(r: &ChaCha8Rng) -> ([u8; 32], u128) {
    (r.get_seed(), r.get_word_pos())
}

/// Reads the training environments' state of the checkpoint in `dir`; `None` for a checkpoint
/// without one.
pub fn load_envs(dir: &Path) -> Result<Option<VecEnvSnapshot>> {
    let p = dir.join(ENVS_FILE);
    if !p.exists() {
        return Ok(None);
    }
    let bytes = std::fs::read(&p).with_context(|| format!("cannot read {}", p.display()))?;
    rmp_serde::from_slice(&bytes)
        .map(Some)
        .with_context(|| format!("{}: malformed environment state", p.display()))
}

/// A checkpoint folder the last write left half renamed: `dir` missing, and either the new one
/// complete in `dir.tmp` (its `state.json` is written last) or the previous one in `dir.old`.
fn recover(dir: &Path) -> Result<()> {
    if dir.exists() {
        return Ok(());
    }
    let (tmp, old) = (dir.with_extension("tmp"), dir.with_extension("old"));
    let from = if tmp.join("state.json").exists() { tmp } else { old };
    if from.exists() {
        eprintln!(
            "note: finishing the interrupted checkpoint write ({} → {})",
            from.display(),
            dir.display()
        );
        std::fs::rename(&from, dir)
            .with_context(|| format!("cannot rename {} to {}", from.display(), dir.display()))?;
    }
    Ok(())
}

/// Writes the checkpoint folder atomically: into `checkpoint.tmp`, then renamed over `checkpoint`.
pub fn checkpoint(
    learner: &dyn Learner,
    envs: &VecEnvSnapshot,
    state: &TrainState,
    rng: &ChaCha8Rng,
    dir: &Path,
) -> Result<()> {
    let mut s = state.clone();
    (s.rng_seed, s.rng_word_pos) = rng_state(rng);
    let tmp: PathBuf = dir.with_extension("tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    std::fs::create_dir_all(&tmp)?;
    learner.save(&tmp)?;
    write_atomic(&tmp.join(ENVS_FILE), &rmp_serde::to_vec_named(envs)?)?;
    write_atomic(&tmp.join("state.json"), serde_json::to_string_pretty(&s)?.as_bytes())?;
    replace_dir(&tmp, dir)
}

/// Makes `dir` a checkpoint of the same files as the complete checkpoint folder `from`, atomically
/// like [`checkpoint`]: hard links, since no checkpoint file is ever rewritten in place (a write
/// makes new files and renames the folder), or copies where the file system cannot link.
pub fn link_checkpoint(from: &Path, dir: &Path) -> Result<()> {
    let tmp: PathBuf = dir.with_extension("tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp)?;
    }
    // `state.json` last: its presence marks the folder complete
    let last = Path::new("state.json");
    link_tree(from, &tmp, Some(last))
        .and_then(|()| link_file(&from.join(last), &tmp.join(last)))
        .with_context(|| {
            format!("cannot link checkpoint {} into {}", from.display(), tmp.display())
        })?;
    replace_dir(&tmp, dir)
}

/// Links (or copies) every file under `from` into `to`, but `skip`.
fn link_tree(from: &Path, to: &Path, skip: Option<&Path>) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        if skip.is_some_and(|s| s.as_os_str() == entry.file_name()) {
            continue;
        }
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            link_tree(&entry.path(), &target, None)?;
        } else {
            link_file(&entry.path(), &target)?;
        }
    }
    Ok(())
}

/// Hard-links `from` at `to`, or copies it where the file system cannot link.
pub(crate) fn link_file(from: &Path, to: &Path) -> std::io::Result<()> {
    if std::fs::hard_link(from, to).is_err() {
        std::fs::copy(from, to)?;
    }
    Ok(())
}

/// Renames the complete folder `tmp` over `dir`, keeping the previous `dir` as `dir.old` until the
/// new one is in place ([`recover`] finishes a rename cut off between the two).
fn replace_dir(tmp: &Path, dir: &Path) -> Result<()> {
    let old = dir.with_extension("old");
    if dir.exists() {
        if old.exists() {
            std::fs::remove_dir_all(&old)?;
        }
        std::fs::rename(dir, &old)?;
    }
    std::fs::rename(tmp, dir)?;
    if old.exists() {
        std::fs::remove_dir_all(&old)?;
    }
    Ok(())
}

/// Cuts a log written after the last checkpoint back to its length at that checkpoint. A log that
/// is shorter (rows lost in a system crash) is kept as it is, with a warning.
pub fn cut_log(p: &Path, len: u64) -> Result<()> {
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(p)
        .with_context(|| format!("--resume: cannot open {}", p.display()))?;
    let now = f.metadata()?.len();
    if now < len {
        eprintln!(
            "warning: --resume: {} is shorter ({now} bytes) than at the checkpoint ({len} bytes); some logged updates are missing",
            p.display()
        );
        return Ok(());
    }
    f.set_len(len)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(p: &Path) -> String {
        std::fs::read_to_string(p).unwrap()
    }

    /// A linked checkpoint holds the source's files, and keeps them when the source is rewritten.
    #[test]
    fn a_linked_checkpoint_outlives_a_rewrite_of_its_source() {
        let root = std::env::temp_dir().join(format!("griplimit-link-{}", std::process::id()));
        let (src, dst) = (root.join("best_lap"), root.join("best_clean_lap"));
        std::fs::create_dir_all(src.join("sub")).unwrap();
        std::fs::write(src.join("model.bpk"), "weights 1").unwrap();
        std::fs::write(src.join("sub/opt.bin"), "moments 1").unwrap();
        std::fs::write(src.join("state.json"), "{}").unwrap();
        // an older link and a half-written temporary folder are both replaced
        std::fs::create_dir_all(&dst).unwrap();
        std::fs::write(dst.join("model.bpk"), "stale").unwrap();
        std::fs::create_dir_all(dst.with_extension("tmp")).unwrap();
        link_checkpoint(&src, &dst).unwrap();
        assert_eq!(read(&dst.join("model.bpk")), "weights 1");
        assert_eq!(read(&dst.join("sub/opt.bin")), "moments 1");
        assert_eq!(read(&dst.join("state.json")), "{}");
        assert!(!dst.with_extension("tmp").exists() && !dst.with_extension("old").exists());
        // the source rewritten the way `checkpoint` does it: new files, the folder renamed over
        let tmp = src.with_extension("tmp");
        std::fs::create_dir_all(&tmp).unwrap();
        std::fs::write(tmp.join("model.bpk"), "weights 2").unwrap();
        std::fs::write(tmp.join("state.json"), "{}").unwrap();
        replace_dir(&tmp, &src).unwrap();
        assert_eq!(read(&src.join("model.bpk")), "weights 2");
        assert_eq!(read(&dst.join("model.bpk")), "weights 1");
        // a source that is not there is an error that names it
        let err = link_checkpoint(&root.join("missing"), &dst).unwrap_err();
        assert!(format!("{err:#}").contains("missing"), "{err:#}");
        std::fs::remove_dir_all(&root).ok();
    }
}
