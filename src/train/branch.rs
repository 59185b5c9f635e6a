//! A branch: a new run folder that continues another run from one of its checkpoints under a
//! run file that may change `[ppo]` and `[reward]` (the A/B of a setting from one trained state).
//!
//! The branch starts as that run stood at the checkpoint: its network, optimiser, reward scaler,
//! training environments, counters and random states, its logs up to the checkpoint (`progress.csv`,
//! `episodes.csv`, `sessions.csv`, TensorBoard events, `tests/`) and its fastest laps' folders if
//! they were driven by then; the training then resumes from it. With an unchanged run file a branch
//! trains exactly as the source run would have from there. `branched_from.json` records the source.

use super::checkpoint::{TrainState, link_checkpoint, link_file};
use super::logs::{EPISODES_FILE, SessionRow};
use super::run_file::RunFile;
use crate::files::write_atomic;
use crate::ppo::RewardScaling;
use crate::ppo::reward_scale::RewardScaler;
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `branched_from.json` records.
#[derive(Debug, Serialize)]
struct BranchRecord {
    /// The checkpoint folder the branch started from, as given.
    source_checkpoint: PathBuf,
    /// The source run's step count there.
    global_step: u64,
    update: u64,
}

/// Makes `out` a branch of the run whose checkpoint folder is `source` (`runs/NAME/checkpoint`,
/// or a copy of one beside its run's logs), under the run file `run` with text `run_text`; the
/// caller then resumes `out`. Refused when `out` already holds a run, when the source run folder
/// lacks its logs, or when `run` changes `[env]` or `[tracks]` (the environments' state would not
/// fit them).
pub fn branch_run(source: &Path, out: &Path, run: &RunFile, run_text: &str) -> Result<()> {
    let ctx = |what: String| format!("--branch-from {}: {what}", source.display());
    let src_run = source
        .parent()
        .filter(|p| p.join("config.toml").is_file())
        .with_context(|| ctx("no config.toml beside it: a branch continues a run folder (for a network alone, --init-from)".into()))?;
    let src_config = src_run.join("config.toml");
    let (src_file, _) = RunFile::load_with_text(&src_config)
        .with_context(|| ctx(format!("its run file {}", src_config.display())))?;
    anyhow::ensure!(
        src_file.env == run.env,
        "{}",
        ctx(format!(
            "the run file changes [env] from {}'s (a branch may change [ppo] and [reward] only)",
            src_config.display()
        ))
    );
    anyhow::ensure!(
        src_file.tracks == run.tracks,
        "{}",
        ctx(format!("the run file changes [tracks] from {}'s", src_config.display()))
    );
    let mut state = TrainState::load(source).with_context(|| ctx("not a checkpoint".into()))?;
    let ck_dir = out.join("checkpoint");
    anyhow::ensure!(
        !ck_dir.exists(),
        "{} already holds a run; a branch needs a new --out",
        out.display()
    );
    // the logs to the checkpoint: progress.csv must end there on a whole row (checked before
    // anything is written)
    let progress = src_run.join("progress.csv");
    anyhow::ensure!(progress.is_file(), "{}", ctx(format!("{} is missing", progress.display())));
    let rows = cut_bytes(&progress, state.progress_bytes)?;
    let text = String::from_utf8_lossy(&rows);
    let last_step = text.lines().last().and_then(|l| l.split(',').nth(1)).map(str::to_owned);
    let at_checkpoint = text.ends_with('\n')
        && text.lines().next().is_some_and(|h| h.split(',').nth(1) == Some("global_step"))
        && last_step == Some(state.global_step.to_string());
    anyhow::ensure!(
        at_checkpoint,
        "{}",
        ctx(format!(
            "{} does not end at the checkpoint's step {} after its first {} bytes: branch from a run's checkpoint/ (a best_lap/ folder is a snapshot taken between checkpoints) whose logs are as the run wrote them",
            progress.display(),
            state.global_step,
            state.progress_bytes
        ))
    );
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let to = out.join("progress.csv");
    write_atomic(&to, &rows).with_context(|| format!("cannot write {}", to.display()))?;
    let episodes = src_run.join(EPISODES_FILE);
    if episodes.is_file() {
        copy_cut(&episodes, &out.join(EPISODES_FILE), state.episodes_bytes)?;
    }
    if let Some(ev) = super::tensorboard::event_file(src_run) {
        copy_cut(&ev, &out.join(ev.file_name().unwrap_or_default()), state.events_bytes)?;
    }
    copy_sessions(&src_run.join("sessions.csv"), &out.join("sessions.csv"), state.global_step)?;
    copy_tests(&src_run.join("tests"), &out.join("tests"), state.global_step)?;

    // the fastest laps' policies, if driven by the checkpoint; otherwise the branch's record of
    // them starts at the checkpoint
    let mut keep_plot = false;
    for (name, step) in
        [("best_lap", state.best_lap_step), ("best_clean_lap", state.best_clean_lap_step)]
    {
        let folder = src_run.join(name);
        let driven = step.is_some_and(|s| s <= state.global_step)
            && TrainState::load(&folder).is_ok_and(|f| Some(f.global_step) == step);
        if driven {
            link_checkpoint(&folder, &out.join(name))?;
            keep_plot |= name == "best_lap";
        } else if step.is_some() {
            eprintln!(
                "note: --branch-from: {} is not the policy of the checkpoint's {name} (at step {}): the branch's {name} counts from the checkpoint",
                folder.display(),
                step.unwrap_or(0)
            );
            match name {
                "best_lap" => (state.best_lap_s, state.best_lap_step) = (None, None),
                _ => (state.best_clean_lap_s, state.best_clean_lap_step) = (None, None),
            }
        }
    }
    let png = src_run.join("best_test_lap.png");
    if keep_plot && png.is_file() {
        std::fs::copy(&png, out.join("best_test_lap.png"))?;
    }

    // the reward scaler as the branch's file wants it: kept, started, or dropped
    match (run.ppo.reward_scaling, state.reward_scaler.is_some()) {
        (RewardScaling::ReturnStd, false) => {
            state.reward_scaler =
                Some(RewardScaler::new(run.env.instances, run.ppo.gamma, run.ppo.reward_clip))
        }
        (RewardScaling::None, true) => state.reward_scaler = None,
        _ => {}
    }
    // (its statistics kept; the discount and clip of the branch's file from here)
    if let Some(s) = state.reward_scaler.as_mut() {
        (s.gamma, s.clip) = (run.ppo.gamma, run.ppo.reward_clip);
    }

    write_atomic(&out.join("config.toml"), run_text.as_bytes())?;
    let record = BranchRecord {
        source_checkpoint: source.to_path_buf(),
        global_step: state.global_step,
        update: state.update,
    };
    write_atomic(
        &out.join("branched_from.json"),
        serde_json::to_string_pretty(&record)?.as_bytes(),
    )?;
    // last, the checkpoint itself (its files linked, its state as amended), renamed into place:
    // a branch cut off before it is no run, and the branch can be made again
    let tmp = out.join("checkpoint.branch");
    link_checkpoint(source, &tmp)?;
    write_atomic(&tmp.join("state.json"), serde_json::to_string_pretty(&state)?.as_bytes())?;
    std::fs::rename(&tmp, &ck_dir)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), ck_dir.display()))?;
    Ok(())
}

/// The first `len` bytes of `from` (its length at the checkpoint).
fn cut_bytes(from: &Path, len: u64) -> Result<Vec<u8>> {
    let mut bytes =
        std::fs::read(from).with_context(|| format!("cannot read {}", from.display()))?;
    anyhow::ensure!(
        bytes.len() as u64 >= len,
        "{} is shorter ({} bytes) than at the checkpoint ({len})",
        from.display(),
        bytes.len()
    );
    bytes.truncate(len as usize);
    Ok(bytes)
}

/// Copies the first `len` bytes of `from` to `to`, atomically.
fn copy_cut(from: &Path, to: &Path, len: u64) -> Result<()> {
    let bytes = cut_bytes(from, len)?;
    write_atomic(to, &bytes).with_context(|| format!("cannot write {}", to.display()))
}

/// The source's `sessions.csv` rows of the sessions that began by `step`.
fn copy_sessions(from: &Path, to: &Path, step: u64) -> Result<()> {
    if !from.is_file() {
        return Ok(());
    }
    let mut rd =
        csv::Reader::from_path(from).with_context(|| format!("cannot read {}", from.display()))?;
    let mut wr = csv::Writer::from_writer(Vec::new());
    for row in rd.deserialize::<SessionRow>() {
        let row = row.with_context(|| format!("{}: malformed row", from.display()))?;
        if row.global_step <= step {
            wr.serialize(row)?;
        }
    }
    write_atomic(to, &wr.into_inner()?).with_context(|| format!("cannot write {}", to.display()))
}

/// The source's test files (`test_STEP*.*`) of the tests at or before `step`, linked.
fn copy_tests(from: &Path, to: &Path, step: u64) -> Result<()> {
    std::fs::create_dir_all(to)?;
    if !from.is_dir() {
        return Ok(());
    }
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let name = entry.file_name();
        let test_step = name
            .to_str()
            .and_then(|n| n.strip_prefix("test_"))
            .and_then(|n| n.get(..10))
            .and_then(|n| n.parse::<u64>().ok());
        if test_step.is_some_and(|s| s <= step) {
            link_file(&entry.path(), &to.join(&name))?;
        }
    }
    Ok(())
}
