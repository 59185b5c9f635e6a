//! Per-control-step telemetry CSV (one row per step, the sim's [`Sample`] plus the raw action and
//! the reward), its reader, and the episode recorder that writes it with a JSON summary.
//!
//! Files are written to a temporary file and renamed on finish, so a telemetry file on disk is
//! always complete. [`metrics`]: how a lap was driven against the car's limits; [`corners`]: the
//! time it lost per corner against a reference lap; [`laps`]: one lap of an episode of several.

pub mod corners;
pub mod laps;
pub mod metrics;
pub use corners::{CornerLoss, Sector, corner_losses, corner_sectors, lap_start_m, sector_times};
pub use laps::{LapSplit, is_clean, lap_between};
pub use metrics::{DrivingMetrics, driving_metrics};

use crate::config::ConfigError;
use crate::files::{temp_beside, write_atomic};
use crate::sim::Sample;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An `f64` in a CSV cell, written with Rust's `Display`: the shortest decimal that reads back to
/// the same number, without an exponent (the csv crate's own float writer uses exponents).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct CsvF64(pub f64);

impl Serialize for CsvF64 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// One row of a telemetry CSV; the header is the field names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TelemetryRow {
    pub time_s: CsvF64,
    pub lap: usize,
    pub s_m: CsvF64,
    pub distance_m: CsvF64,
    pub track_pos: CsvF64,
    pub lateral_m: CsvF64,
    pub heading_error_rad: CsvF64,
    pub speed_mps: CsvF64,
    pub vx_mps: CsvF64,
    pub vy_mps: CsvF64,
    pub wheel_fl_radps: CsvF64,
    pub wheel_fr_radps: CsvF64,
    pub wheel_rl_radps: CsvF64,
    pub wheel_rr_radps: CsvF64,
    pub ax_mps2: CsvF64,
    pub ay_mps2: CsvF64,
    pub steer: CsvF64,
    pub steer_rad: CsvF64,
    pub throttle: CsvF64,
    pub brake: CsvF64,
    pub gear: usize,
    pub rpm: CsvF64,
    pub damage: CsvF64,
    pub x_m: CsvF64,
    pub y_m: CsvF64,
    pub z_m: CsvF64,
    pub yaw_rad: CsvF64,
    pub load_fl_n: CsvF64,
    pub load_fr_n: CsvF64,
    pub load_rl_n: CsvF64,
    pub load_rr_n: CsvF64,
    /// throttle − brake.
    pub throttle_brake: CsvF64,
    pub pitch_rad: CsvF64,
    pub roll_rad: CsvF64,
    /// The raw (unclipped) action of the step.
    pub action_0: CsvF64,
    pub action_1: CsvF64,
    /// The step's reward (for `griplimit drive`, which has none: the centreline progress, m).
    pub reward: CsvF64,
}

impl TelemetryRow {
    pub fn new(s: &Sample, raw_action: [f64; 2], reward: f64) -> Self {
        let f = CsvF64;
        Self {
            time_s: f(s.time_s),
            lap: s.lap,
            s_m: f(s.s_m),
            distance_m: f(s.distance_m),
            track_pos: f(s.track_pos),
            lateral_m: f(s.lateral_m),
            heading_error_rad: f(s.heading_error_rad),
            speed_mps: f(s.speed_mps),
            vx_mps: f(s.vx_mps),
            vy_mps: f(s.vy_mps),
            wheel_fl_radps: f(s.wheel_radps[0]),
            wheel_fr_radps: f(s.wheel_radps[1]),
            wheel_rl_radps: f(s.wheel_radps[2]),
            wheel_rr_radps: f(s.wheel_radps[3]),
            ax_mps2: f(s.ax_mps2),
            ay_mps2: f(s.ay_mps2),
            steer: f(s.steer),
            steer_rad: f(s.steer_rad),
            throttle: f(s.throttle),
            brake: f(s.brake),
            gear: s.gear,
            rpm: f(s.rpm),
            damage: f(s.damage),
            x_m: f(s.x_m),
            y_m: f(s.y_m),
            z_m: f(s.z_m),
            yaw_rad: f(s.yaw_rad),
            load_fl_n: f(s.wheel_load_n[0]),
            load_fr_n: f(s.wheel_load_n[1]),
            load_rl_n: f(s.wheel_load_n[2]),
            load_rr_n: f(s.wheel_load_n[3]),
            throttle_brake: f(s.throttle - s.brake),
            pitch_rad: f(s.pitch_rad),
            roll_rad: f(s.roll_rad),
            action_0: f(raw_action[0]),
            action_1: f(raw_action[1]),
            reward: f(reward),
        }
    }

    /// The sim's sample this row holds.
    pub fn sample(&self) -> Sample {
        Sample {
            time_s: self.time_s.0,
            lap: self.lap,
            s_m: self.s_m.0,
            distance_m: self.distance_m.0,
            track_pos: self.track_pos.0,
            lateral_m: self.lateral_m.0,
            heading_error_rad: self.heading_error_rad.0,
            speed_mps: self.speed_mps.0,
            vx_mps: self.vx_mps.0,
            vy_mps: self.vy_mps.0,
            wheel_radps: [
                self.wheel_fl_radps.0,
                self.wheel_fr_radps.0,
                self.wheel_rl_radps.0,
                self.wheel_rr_radps.0,
            ],
            ax_mps2: self.ax_mps2.0,
            ay_mps2: self.ay_mps2.0,
            steer: self.steer.0,
            steer_rad: self.steer_rad.0,
            throttle: self.throttle.0,
            brake: self.brake.0,
            gear: self.gear,
            rpm: self.rpm.0,
            damage: self.damage.0,
            x_m: self.x_m.0,
            y_m: self.y_m.0,
            z_m: self.z_m.0,
            yaw_rad: self.yaw_rad.0,
            pitch_rad: self.pitch_rad.0,
            roll_rad: self.roll_rad.0,
            wheel_load_n: [self.load_fl_n.0, self.load_fr_n.0, self.load_rl_n.0, self.load_rr_n.0],
        }
    }
}

/// A CSV error as a [`ConfigError`] naming the file and, where the csv crate knows them, the row
/// and the column.
pub fn csv_error(path: &Path, e: &csv::Error) -> ConfigError {
    let row = e.position().map(|p| format!("row {}", p.line())).unwrap_or_default();
    match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => {
            let field = match err.field() {
                Some(k) => format!("{row} column {}", k + 1),
                None => row,
            };
            let message = match err.kind() {
                csv::DeserializeErrorKind::Message(m) if m.starts_with("missing field") => {
                    m.replacen("missing field", "missing column", 1)
                }
                csv::DeserializeErrorKind::ParseFloat(_)
                | csv::DeserializeErrorKind::ParseInt(_) => {
                    format!("expected a number: {}", err.kind())
                }
                k => k.to_string(),
            };
            ConfigError::new(path, field.trim(), message)
        }
        _ => ConfigError::new(path, row, e.to_string()),
    }
}

/// Reads the rows of a CSV file with a header row into `T` (matched by column name; extra columns
/// are skipped). Errors name the file, the row and column, and what was expected.
pub fn read_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, ConfigError> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
    if r.headers().map_err(|e| csv_error(path, &e))?.is_empty() {
        return Err(ConfigError::new(path, "", "empty file: expected a header row"));
    }
    r.deserialize().map(|row| row.map_err(|e| csv_error(path, &e))).collect()
}

/// Reads a telemetry CSV into the sim's samples. Errors name the file, the row and column, and
/// what was expected.
pub fn read_csv(path: &Path) -> Result<Vec<Sample>, ConfigError> {
    let rows: Vec<TelemetryRow> = read_rows(path)?;
    if rows.is_empty() {
        return Err(ConfigError::new(path, "", "no data rows"));
    }
    Ok(rows.iter().map(TelemetryRow::sample).collect())
}

/// Records an episode: one [`TelemetryRow`] per step to a CSV (via a temporary file beside it)
/// and, on finish, a JSON summary beside it with the extension `json` (atomic). `griplimit
/// drive`, the environment and the trainer's test episodes all use it.
pub struct Recorder {
    csv: csv::Writer<BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
    json: PathBuf,
}

impl Recorder {
    /// Writes the CSV at `csv_path` exactly as given and, on finish, the summary at
    /// `csv_path` with its extension replaced by `json` (`lap.0.8.csv` → `lap.0.8.json`).
    pub fn create(csv_path: &Path) -> std::io::Result<Self> {
        let path = csv_path.to_path_buf();
        let tmp = temp_beside(&path)?;
        let csv = csv::Writer::from_writer(BufWriter::new(File::create(&tmp)?));
        Ok(Self { csv, tmp, json: path.with_extension("json"), path })
    }

    pub fn record(&mut self, s: &Sample, raw_action: [f64; 2], reward: f64) -> std::io::Result<()> {
        self.csv.serialize(TelemetryRow::new(s, raw_action, reward)).map_err(std::io::Error::other)
    }

    /// Completes both files (the CSV synced and renamed into place); returns the CSV path.
    pub fn finish(self, summary: &impl Serialize) -> std::io::Result<PathBuf> {
        let mut out = self.csv.into_inner().map_err(|e| std::io::Error::other(e.to_string()))?;
        out.flush()?;
        out.get_ref().sync_all()?;
        std::fs::rename(&self.tmp, &self.path)?;
        let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
        write_atomic(&self.json, text.as_bytes())?;
        Ok(self.path)
    }
}
