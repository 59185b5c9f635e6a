//! Per-control-step telemetry and its CSV writer (written to a temporary file, renamed on finish,
//! so a telemetry file on disk is always complete).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// One telemetry sample (SI units; the unit is in each name).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub time_s: f64,
    /// 1-based lap being driven.
    pub lap: usize,
    /// Lap distance along the centreline, m.
    pub s_m: f64,
    /// Distance along the centreline since the start, m.
    pub distance_m: f64,
    /// Lateral offset / half width: +1 left edge, −1 right edge.
    pub track_pos: f64,
    pub lateral_m: f64,
    /// Track direction minus car yaw, rad.
    pub heading_error_rad: f64,
    pub speed_mps: f64,
    /// Body-frame velocity: forward and left, m/s.
    pub vx_mps: f64,
    pub vy_mps: f64,
    /// Wheel spin speeds FL, FR, RL, RR, rad/s.
    pub wheel_radps: [f64; 4],
    /// Body-frame acceleration: longitudinal and lateral, m/s².
    pub ax_mps2: f64,
    pub ay_mps2: f64,
    /// Steering input in [−1, 1] (+ left) and the road-wheel angle, rad.
    pub steer: f64,
    pub steer_rad: f64,
    pub throttle: f64,
    pub brake: f64,
    pub gear: usize,
    pub rpm: f64,
    pub damage: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub yaw_rad: f64,
    /// Body attitude (ISO 8855, z-y-x order): pitch (+ nose down) and roll (+ right side down), rad.
    pub pitch_rad: f64,
    pub roll_rad: f64,
    /// Tire normal loads FL, FR, RL, RR, N.
    pub wheel_load_n: [f64; 4],
}

/// Column names of the CSV, in order.
pub const COLUMNS: [&str; 34] = [
    "time_s", "lap", "s_m", "distance_m", "track_pos", "lateral_m", "heading_error_rad", "speed_mps", "vx_mps", "vy_mps",
    "wheel_fl_radps", "wheel_fr_radps", "wheel_rl_radps", "wheel_rr_radps", "ax_mps2", "ay_mps2", "steer", "steer_rad",
    "throttle", "brake", "gear", "rpm", "damage", "x_m", "y_m", "z_m", "yaw_rad", "load_fl_n", "load_fr_n", "load_rl_n",
    "load_rr_n", "throttle_brake", "pitch_rad", "roll_rad",
];

impl Sample {
    /// Values in the order of [`COLUMNS`].
    pub fn values(&self) -> [f64; 34] {
        [
            self.time_s, self.lap as f64, self.s_m, self.distance_m, self.track_pos, self.lateral_m, self.heading_error_rad,
            self.speed_mps, self.vx_mps, self.vy_mps, self.wheel_radps[0], self.wheel_radps[1], self.wheel_radps[2],
            self.wheel_radps[3], self.ax_mps2, self.ay_mps2, self.steer, self.steer_rad, self.throttle, self.brake,
            self.gear as f64, self.rpm, self.damage, self.x_m, self.y_m, self.z_m, self.yaw_rad, self.wheel_load_n[0],
            self.wheel_load_n[1], self.wheel_load_n[2], self.wheel_load_n[3], self.throttle - self.brake, self.pitch_rad,
            self.roll_rad,
        ]
    }
}

/// Writes samples to `path` via `path.tmp`; [`CsvWriter::finish`] renames it into place.
pub struct CsvWriter {
    out: BufWriter<File>,
    tmp: PathBuf,
    path: PathBuf,
}

impl CsvWriter {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Self::create_with_extra(path, &[])
    }

    /// A writer with `extra` columns after [`COLUMNS`] (filled by [`CsvWriter::write_with_extra`]).
    pub fn create_with_extra(path: &Path, extra: &[&str]) -> std::io::Result<Self> {
        let tmp = temp_beside(path)?;
        let mut out = BufWriter::new(File::create(&tmp)?);
        let mut header = COLUMNS.join(",");
        for e in extra {
            header.push(',');
            header.push_str(e);
        }
        writeln!(out, "{header}")?;
        Ok(Self { out, tmp, path: path.to_path_buf() })
    }

    pub fn write(&mut self, s: &Sample) -> std::io::Result<()> {
        self.write_with_extra(s, &[])
    }

    /// Writes a row with values for the extra columns.
    pub fn write_with_extra(&mut self, s: &Sample, extra: &[f64]) -> std::io::Result<()> {
        let mut line = String::with_capacity(400);
        for (i, x) in s.values().iter().chain(extra).enumerate() {
            if i > 0 {
                line.push(',');
            }
            // shortest representation that round-trips exactly
            line.push_str(&format!("{x}"));
        }
        writeln!(self.out, "{line}")
    }

    /// Flushes, syncs and renames the file into place.
    pub fn finish(mut self) -> std::io::Result<PathBuf> {
        self.out.flush()?;
        self.out.get_ref().sync_all()?;
        std::fs::rename(&self.tmp, &self.path)?;
        Ok(self.path)
    }
}

/// Reads a telemetry CSV written by [`CsvWriter`]. Errors name the file, the column or row, and
/// what was expected.
pub fn read_csv(path: &Path) -> Result<Vec<Sample>, crate::config::ConfigError> {
    use crate::config::ConfigError;
    let text = std::fs::read_to_string(path).map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().filter(|h| !h.trim().is_empty()).ok_or_else(|| ConfigError::new(path, "", "empty file: expected a header row"))?.split(',').map(str::trim).collect();
    let mut index = [0usize; COLUMNS.len()];
    for (k, name) in COLUMNS.iter().enumerate() {
        index[k] = header.iter().position(|h| h == name).ok_or_else(|| ConfigError::new(path, *name, "missing column"))?;
    }
    let mut out = Vec::new();
    for (r, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != header.len() {
            return Err(ConfigError::new(path, format!("row {}", r + 2), format!("expected {} values, got {}", header.len(), cells.len())));
        }
        let mut v = [0f64; COLUMNS.len()];
        for k in 0..COLUMNS.len() {
            let cell = cells[index[k]].trim();
            v[k] = cell.parse().map_err(|_| ConfigError::new(path, format!("row {} column {}", r + 2, COLUMNS[k]), format!("expected a number, got {cell:?}")))?;
        }
        out.push(Sample::from_values(&v));
    }
    if out.is_empty() {
        return Err(ConfigError::new(path, "", "no data rows"));
    }
    Ok(out)
}

impl Sample {
    /// The inverse of [`Sample::values`].
    pub fn from_values(v: &[f64; COLUMNS.len()]) -> Self {
        Sample {
            time_s: v[0],
            lap: v[1] as usize,
            s_m: v[2],
            distance_m: v[3],
            track_pos: v[4],
            lateral_m: v[5],
            heading_error_rad: v[6],
            speed_mps: v[7],
            vx_mps: v[8],
            vy_mps: v[9],
            wheel_radps: [v[10], v[11], v[12], v[13]],
            ax_mps2: v[14],
            ay_mps2: v[15],
            steer: v[16],
            steer_rad: v[17],
            throttle: v[18],
            brake: v[19],
            gear: v[20] as usize,
            rpm: v[21],
            damage: v[22],
            x_m: v[23],
            y_m: v[24],
            z_m: v[25],
            yaw_rad: v[26],
            wheel_load_n: [v[27], v[28], v[29], v[30]],
            pitch_rad: v[32],
            roll_rad: v[33],
        }
    }
}

/// What ended a recorded episode and how far it got (the JSON summary next to the CSV).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeSummary {
    pub steps: u64,
    /// Distance along the centreline from the start, m.
    pub distance_m: f64,
    /// Lap time when the lap was finished, s.
    pub lap_time_s: Option<f64>,
    /// `finished`, `off_track`, `turned_back`, `damaged`, `backwards`, `low_progress`,
    /// `truncated`, or (for `griplimit drive`) `laps_done` / the failure.
    pub termination: String,
    /// Sum of rewards (0 for drives without a reward).
    pub episode_return: f64,
    pub max_abs_track_pos: f64,
    pub damage: f64,
}

/// Records an episode: per-step telemetry plus the raw action and the reward (CSV, atomic), and a
/// JSON summary at the end (atomic). `griplimit drive`, the environment and the trainer's test
/// episodes all use it.
pub struct Recorder {
    csv: CsvWriter,
    json: PathBuf,
}

/// Extra columns the recorder adds after [`COLUMNS`].
pub const RECORDER_COLUMNS: [&str; 3] = ["action_0", "action_1", "reward"];

impl Recorder {
    /// Writes `PREFIX.csv` and, on finish, `PREFIX.json`.
    pub fn create(prefix: &Path) -> std::io::Result<Self> {
        let csv = CsvWriter::create_with_extra(&prefix.with_extension("csv"), &RECORDER_COLUMNS)?;
        Ok(Self { csv, json: prefix.with_extension("json") })
    }

    pub fn record(&mut self, s: &Sample, raw_action: [f64; 2], reward: f64) -> std::io::Result<()> {
        self.csv.write_with_extra(s, &[raw_action[0], raw_action[1], reward])
    }

    /// Completes both files; returns the CSV path.
    pub fn finish(self, summary: &EpisodeSummary) -> std::io::Result<PathBuf> {
        let csv = self.csv.finish()?;
        let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
        write_atomic(&self.json, text.as_bytes())?;
        Ok(csv)
    }
}

/// Writes `bytes` to `path` via a temporary file and a rename, so readers never see half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_beside(path)?;
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// Creates the parent folder of `path` and returns `path` with `.tmp` appended: where a file is
/// written before it is renamed into place.
pub fn temp_beside(path: &Path) -> std::io::Result<PathBuf> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    Ok(PathBuf::from(tmp))
}
