//! A run folder's logs: `progress.csv` (one [`ProgressRow`] per update), the same scalars as
//! TensorBoard events, `episodes.csv` (one [`EpisodeRow`] per training episode that ended, like
//! Stable-Baselines3's `Monitor` file) and `sessions.csv` (one [`SessionRow`] per start or resume).

use super::tensorboard::EventWriter;
use crate::config::ConfigError;
use crate::env::{EpisodeSummary, Termination};
use crate::telemetry::{CsvF64, read_rows};
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

/// How the training episodes of an update ended: one count per [`Termination`] and the truncated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EpisodeEnds {
    pub terminated: [u64; Termination::ALL.len()],
    pub truncated: u64,
}

impl EpisodeEnds {
    pub fn count(&mut self, ep: &EpisodeSummary) {
        match ep.termination {
            Some(t) => self.terminated[t as usize] += 1,
            None => self.truncated += 1,
        }
    }
}

/// One row of `progress.csv`: an update's counters, means of its episodes and gradient steps, the
/// latest test episode, and where its wall time went. `env_s`, `policy_s`, `learn_s` and `test_s`
/// split the update's wall time: stepping the environments (physics and camera), the rollout's
/// forward passes, the gradient steps, the test episode; `grad_steps` is the number of minibatch
/// steps taken (fewer than epochs × minibatches when `target_kl` stopped the update early);
/// `ends_*` count the training episodes that ended this update by each reason; `action_std_*` are
/// the policy's action noise σ = exp(log-std) per component that the update's rollout drew its
/// actions with; `action_out_of_bound_share` is the share of the rollout's raw action components
/// beyond `reward.action_bound` and `action_penalty_per_step` the rollout's mean action-bound
/// penalty r_act per step (both of the actions as drawn, before the environment clips them: a
/// policy whose means run out of the bounds shows here before its returns fall). NaN where there is nothing to average, and in the columns a file's older rows
/// lack (a run resumed by a later build keeps its header: see [`RunLogs::append`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProgressRow {
    pub update: u64,
    pub global_step: u64,
    pub wall_s: CsvF64,
    pub steps_per_s: CsvF64,
    pub learning_rate: CsvF64,
    pub episodes: u64,
    pub mean_return: CsvF64,
    pub mean_length: CsvF64,
    pub mean_distance_m: CsvF64,
    pub policy_loss: CsvF64,
    pub value_loss: CsvF64,
    pub entropy: CsvF64,
    pub approx_kl: CsvF64,
    pub clip_frac: CsvF64,
    pub explained_variance: CsvF64,
    pub test_distance_m: CsvF64,
    pub test_lap_time_s: CsvF64,
    /// The latest test episode's driving measures (telemetry/metrics.rs): shares of its time at
    /// full throttle and braking, its peak braking over the tire-implied bound, its share at
    /// ≥ 80 % of the friction ellipse, its peak lateral acceleration (m/s²).
    pub test_full_throttle_share: CsvF64,
    pub test_braking_share: CsvF64,
    pub test_peak_braking_of_bound: CsvF64,
    pub test_at_limit_share: CsvF64,
    pub test_peak_lateral_mps2: CsvF64,
    pub env_s: CsvF64,
    pub policy_s: CsvF64,
    pub learn_s: CsvF64,
    pub test_s: CsvF64,
    pub grad_steps: u64,
    pub ends_finished: u64,
    pub ends_off_track: u64,
    pub ends_turned_back: u64,
    pub ends_damaged: u64,
    pub ends_backwards: u64,
    pub ends_low_progress: u64,
    pub ends_truncated: u64,
    #[serde(default = "nan")]
    pub action_std_throttle_brake: CsvF64,
    #[serde(default = "nan")]
    pub action_std_steer: CsvF64,
    #[serde(default = "nan")]
    pub action_out_of_bound_share: CsvF64,
    #[serde(default = "nan")]
    pub action_penalty_per_step: CsvF64,
}

fn nan() -> CsvF64 {
    CsvF64(f64::NAN)
}

impl ProgressRow {
    /// Sets the `ends_*` columns.
    pub fn with_ends(mut self, e: &EpisodeEnds) -> Self {
        let t = |k: Termination| e.terminated[k as usize];
        self.ends_finished = t(Termination::Finished);
        self.ends_off_track = t(Termination::OffTrack);
        self.ends_turned_back = t(Termination::TurnedBack);
        self.ends_damaged = t(Termination::Damaged);
        self.ends_backwards = t(Termination::Backwards);
        self.ends_low_progress = t(Termination::LowProgress);
        self.ends_truncated = e.truncated;
        self
    }

    /// The row's TensorBoard scalars (CleanRL's tags where it has them).
    pub fn scalars(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("charts/learning_rate", self.learning_rate.0),
            ("charts/steps_per_s", self.steps_per_s.0),
            ("charts/episodic_return", self.mean_return.0),
            ("charts/episodic_length", self.mean_length.0),
            ("charts/episode_distance_m", self.mean_distance_m.0),
            ("losses/policy_loss", self.policy_loss.0),
            ("losses/value_loss", self.value_loss.0),
            ("losses/entropy", self.entropy.0),
            ("losses/approx_kl", self.approx_kl.0),
            ("losses/clip_frac", self.clip_frac.0),
            ("losses/explained_variance", self.explained_variance.0),
            ("test/distance_m", self.test_distance_m.0),
            ("test/lap_time_s", self.test_lap_time_s.0),
            ("test/full_throttle_share", self.test_full_throttle_share.0),
            ("test/braking_share", self.test_braking_share.0),
            ("test/peak_braking_of_bound", self.test_peak_braking_of_bound.0),
            ("test/at_limit_share", self.test_at_limit_share.0),
            ("test/peak_lateral_mps2", self.test_peak_lateral_mps2.0),
            ("episodes/ends_finished", self.ends_finished as f64),
            ("episodes/ends_off_track", self.ends_off_track as f64),
            ("episodes/ends_turned_back", self.ends_turned_back as f64),
            ("episodes/ends_damaged", self.ends_damaged as f64),
            ("episodes/ends_backwards", self.ends_backwards as f64),
            ("episodes/ends_low_progress", self.ends_low_progress as f64),
            ("episodes/ends_truncated", self.ends_truncated as f64),
            ("policy/action_std_throttle_brake", self.action_std_throttle_brake.0),
            ("policy/action_std_steer", self.action_std_steer.0),
            ("policy/action_out_of_bound_share", self.action_out_of_bound_share.0),
            ("policy/action_penalty_per_step", self.action_penalty_per_step.0),
        ]
    }
}

/// One row of `episodes.csv`: a training episode that ended, and where on the track it did (the
/// place a collapse shows first: a policy that forgets a corner ends its episodes there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Environment steps of the run (all instances) when the episode ended.
    pub global_step: u64,
    /// The training instance, 0-based.
    pub instance: usize,
    /// Lap distance along the centreline where the episode ended, m.
    pub end_s_m: CsvF64,
    /// Distance along the centreline from the episode's start, m.
    pub distance_m: CsvF64,
    /// Control steps.
    pub steps: u64,
    pub episode_return: CsvF64,
    /// The termination's name (`finished`, `off_track`, ...) or `truncated`.
    pub end: String,
    /// Lap time of a finished lap, s (NaN otherwise).
    pub lap_time_s: CsvF64,
    pub max_abs_track_pos: CsvF64,
}

impl EpisodeRow {
    /// The row of `ep`, which ended at lap distance `end_s_m` on `instance` at `global_step`.
    pub fn new(global_step: u64, instance: usize, end_s_m: f64, ep: &EpisodeSummary) -> Self {
        Self {
            global_step,
            instance,
            end_s_m: CsvF64(end_s_m),
            distance_m: CsvF64(ep.distance_m),
            steps: ep.steps,
            episode_return: CsvF64(ep.episode_return),
            end: ep.end_name().to_string(),
            lap_time_s: CsvF64(ep.lap_time_s.unwrap_or(f64::NAN)),
            max_abs_track_pos: CsvF64(ep.max_abs_track_pos),
        }
    }
}

/// Reads a run's `episodes.csv`.
pub fn read_episodes(path: &Path) -> Result<Vec<EpisodeRow>, ConfigError> {
    read_rows(path)
}

/// Reads a run's `progress.csv`.
pub fn read_progress(path: &Path) -> Result<Vec<ProgressRow>, ConfigError> {
    read_rows(path)
}

/// The file name of a run folder's episode log.
pub const EPISODES_FILE: &str = "episodes.csv";

/// The logs a training run appends to.
pub struct RunLogs {
    pub progress_path: PathBuf,
    pub episodes_path: PathBuf,
    pub events: EventWriter,
}

impl RunLogs {
    /// Opens `progress.csv` and `episodes.csv` (created empty if missing: a header comes with
    /// the first row) and the TensorBoard event file of `dir`.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        let (progress_path, episodes_path) = (dir.join("progress.csv"), dir.join(EPISODES_FILE));
        for p in [&progress_path, &episodes_path] {
            OpenOptions::new().create(true).append(true).open(p)?;
        }
        Ok(Self { progress_path, episodes_path, events: EventWriter::open(dir)? })
    }

    /// Appends the ended episodes `rows` to `episodes.csv`.
    pub fn append_episodes(&mut self, rows: &[EpisodeRow]) -> std::io::Result<()> {
        append_rows(&self.episodes_path, rows)
    }

    /// Appends `row` to `progress.csv` and its scalars to the event file at `step`. A file begun
    /// by an older build keeps its header: the row is written in that file's columns (the new
    /// ones go to the event file only).
    pub fn append(&mut self, row: &ProgressRow, step: u64) -> std::io::Result<()> {
        append_row(&self.progress_path, row)?;
        self.events.scalars(step, &row.scalars())?;
        self.events.flush()
    }

    /// Lengths of `progress.csv`, of the event file and of `episodes.csv` once everything
    /// written is on disk, bytes.
    pub fn synced_lens(&mut self) -> std::io::Result<(u64, u64, u64)> {
        let synced = |p: &Path| -> std::io::Result<u64> {
            let f = File::open(p)?;
            f.sync_data()?;
            Ok(f.metadata()?.len())
        };
        Ok((synced(&self.progress_path)?, self.events.synced_len()?, synced(&self.episodes_path)?))
    }
}

/// Appends one serialised row to a CSV file: [`append_rows`] of one.
fn append_row(path: &Path, row: &impl Serialize) -> std::io::Result<()> {
    append_rows(path, std::slice::from_ref(row))
}

/// Appends serialised rows of one type to a CSV file, opened once, with the header first if the
/// file is empty. If the file's header differs from the rows' fields (a run folder written by
/// another build), the rows are written in the file's columns, so the file stays one table; a
/// column the rows do not have is an error naming it.
fn append_rows<R: Serialize>(path: &Path, rows: &[R]) -> std::io::Result<()> {
    let Some(first) = rows.first() else { return Ok(()) };
    let names = header_and_record(first)?.0;
    let f = OpenOptions::new().create(true).append(true).open(path)?;
    let empty = f.metadata()?.len() == 0;
    let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(f);
    // for each column of the file, the index of the rows' field that fills it
    let columns: Vec<usize> = if empty {
        w.write_record(&names)?;
        (0..names.len()).collect()
    } else {
        let existing =
            csv::Reader::from_path(path).and_then(|mut r| r.headers().cloned()).map_err(|e| {
                std::io::Error::other(format!("{}: cannot read the header: {e}", path.display()))
            })?;
        existing
            .iter()
            .map(|column| {
                names.iter().position(|n| n == column).ok_or_else(|| {
                    std::io::Error::other(format!(
                        "{}: column `{column}` is not one this build writes (expected a subset of: {})",
                        path.display(),
                        names.iter().collect::<Vec<_>>().join(", ")
                    ))
                })
            })
            .collect::<std::io::Result<_>>()?
    };
    for row in rows {
        let values = header_and_record(row)?.1;
        w.write_record(columns.iter().map(|&i| &values[i]))?;
    }
    w.flush()
}

/// The CSV header (field names) and record of one serialised row.
fn header_and_record(
    row: &impl Serialize,
) -> std::io::Result<(csv::StringRecord, csv::StringRecord)> {
    let mut mem = csv::Writer::from_writer(Vec::new());
    mem.serialize(row).map_err(std::io::Error::other)?;
    let bytes = mem.into_inner().map_err(|e| std::io::Error::other(e.to_string()))?;
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let names = r.headers().map_err(std::io::Error::other)?.clone();
    let values = r
        .records()
        .next()
        .ok_or_else(|| std::io::Error::other("a serialised row wrote no record"))?
        .map_err(std::io::Error::other)?;
    Ok((names, values))
}

/// One row of `sessions.csv`: when a start or resume happened, from which step, on which backend
/// and how many cores, so a run's record says where each part of it was computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionRow {
    pub unix_time_s: u64,
    pub global_step: u64,
    /// Training wall time so far, s (to 0.1 s).
    pub wall_s: CsvF64,
    pub backend: String,
    pub backend_threads: usize,
    pub cores: usize,
    /// Worker threads of the environments.
    pub env_threads: usize,
}

/// Appends `row` to `dir/sessions.csv`.
pub fn log_session(dir: &Path, row: &SessionRow) -> std::io::Result<()> {
    append_row(&dir.join("sessions.csv"), row)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Wide {
        a: u32,
        b: CsvF64,
        c: u32,
    }

    #[test]
    fn rows_follow_an_existing_header() {
        let dir = std::env::temp_dir().join(format!("griplimit-logs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        // a fresh file: header and row
        let _ = std::fs::remove_file(&p);
        append_row(&p, &Wide { a: 1, b: CsvF64(0.5), c: 3 }).unwrap();
        append_row(&p, &Wide { a: 2, b: CsvF64(0.25), c: 4 }).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "a,b,c\n1,0.5,3\n2,0.25,4\n");
        // a file with fewer (and reordered) columns keeps them
        std::fs::write(&p, "c,a\n7,8\n").unwrap();
        append_row(&p, &Wide { a: 1, b: CsvF64(0.5), c: 3 }).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "c,a\n7,8\n3,1\n");
        // a column this row lacks is an error naming the file and the column
        std::fs::write(&p, "a,zeta\n1,2\n").unwrap();
        let e = append_row(&p, &Wide { a: 1, b: CsvF64(0.5), c: 3 }).unwrap_err().to_string();
        assert!(e.contains("t.csv") && e.contains("`zeta`"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
