//! Physics-fidelity studies: each writes CSV data, PNG plots and a Markdown summary to a folder.
//!
//! - `tire`: the tire layer's Fx(κ), Fy(α) at several loads and the combined-slip envelope.
//! - `skidpad`: steady-state cornering on `tracks/skidpad.toml` at increasing speed.
//! - `braking`: 100–0 and 200–0 km/h, with and without ABS.
//! - `acceleration`: 0–100, 0–200 km/h and top speed, with and without traction control.
//! - `step-steer`: yaw-rate and lateral-acceleration response to a steering step at 100 km/h.
//! - `bumps`: a constant-speed pass over Brondehach's bumpy section against the same pass smooth.
//! - `qss`: the quasi-steady-state minimum lap time on the centreline and on a minimum-curvature line.
//! - `lap`: the baseline and racing drivers' flying laps as ratios to both QSS laps.

pub mod manoeuvres;
pub mod rows;
pub mod tire;

use crate::files::{write_atomic, write_csv_atomic};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub use manoeuvres::run;

/// Where a study writes, and its Markdown summary as it grows.
pub struct Report {
    pub dir: PathBuf,
    pub title: String,
    pub md: String,
}

impl Report {
    pub fn new(dir: &Path, title: &str) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        Ok(Self { dir: dir.to_path_buf(), title: title.into(), md: format!("# {title}\n\n") })
    }

    /// Writes `rows` as a CSV (the header is the row struct's field names), atomically.
    pub fn csv<R: serde::Serialize>(&self, name: &str, rows: &[R]) -> std::io::Result<()> {
        write_csv_atomic(&self.dir.join(name), rows)
    }

    pub fn line(&mut self, text: impl AsRef<str>) {
        let _ = writeln!(self.md, "{}", text.as_ref());
    }

    /// A Markdown table.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) {
        self.line(format!("| {} |", header.join(" | ")));
        self.line(format!("|{}|", header.iter().map(|_| "---").collect::<Vec<_>>().join("|")));
        for r in rows {
            self.line(format!("| {} |", r.join(" | ")));
        }
        self.line("");
    }

    /// Writes `summary.md`; returns its path.
    pub fn finish(self) -> std::io::Result<PathBuf> {
        let p = self.dir.join("summary.md");
        write_atomic(&p, self.md.as_bytes())?;
        Ok(p)
    }
}

/// The studies (their command-line names are the kebab-case variant names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StudyKind {
    Tire,
    Skidpad,
    Braking,
    Acceleration,
    StepSteer,
    Bumps,
    Qss,
    Lap,
}

/// Least-squares line fit y = a + b·x; returns (a, b).
pub fn fit_line(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (my - b * mx, b)
}
