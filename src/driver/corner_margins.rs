//! The racing driver's margins corner by corner: in each corner's sector (from the middle of the
//! straight before it to the middle of the one after, [`crate::telemetry::corner_sectors`], so the
//! sector holds the braking zone, the corner and its exit) the fractions of the tire's lateral and
//! longitudinal peak friction its speed profile is planned with. Uniform margins are the driver's
//! defaults; [`super::practise`] learns them lap by lap; a CSV file keeps them.

use crate::config::ConfigError;
use crate::files::write_csv_atomic;
use crate::telemetry::{Sector, corner_sectors, read_rows};
use crate::track::Track;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One corner's margins (a row of the margins CSV); lap distances in m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CornerMargin {
    pub corner: String,
    pub start_m: f64,
    pub end_m: f64,
    /// Fraction of the tire's lateral peak friction the sector is planned with (1 = the limit).
    pub lateral_fraction: f64,
    /// Fraction of the tire's longitudinal peak friction it brakes and accelerates with.
    pub longitudinal_fraction: f64,
    /// How far ahead the driver takes its speed error in the sector, s.
    pub preview_s: f64,
}

/// Largest fraction a margins file may hold (beyond the tire's peak: a driver that found the plan
/// too cautious, for instance where bumps or kerbs add grip the point-mass model does not see).
pub const MAX_FRACTION: f64 = 1.5;

/// Largest preview a margins file may hold, s.
pub const MAX_PREVIEW_S: f64 = 2.0;

/// The margins of every corner of a track, in the track's corner order.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerMargins {
    pub corners: Vec<CornerMargin>,
}

impl CornerMargins {
    /// The same margins in every corner of `track`.
    pub fn uniform(
        track: &Track,
        lateral_fraction: f64,
        longitudinal_fraction: f64,
        preview_s: f64,
    ) -> Self {
        let corners = corner_sectors(track)
            .into_iter()
            .map(|s| CornerMargin {
                corner: s.name,
                start_m: s.start_m,
                end_m: s.end_m,
                lateral_fraction,
                longitudinal_fraction,
                preview_s,
            })
            .collect();
        Self { corners }
    }

    /// The corner whose sector holds lap distance `s_m` (m).
    pub fn corner_at(&self, s_m: f64) -> usize {
        self.corners.iter().position(|c| self.sector(c).contains(s_m)).unwrap_or(0)
    }

    fn sector(&self, c: &CornerMargin) -> Sector {
        Sector { name: String::new(), start_m: c.start_m, end_m: c.end_m }
    }

    /// The lateral and longitudinal fractions at each of the lap distances `track_s_m` (m).
    pub fn per_point(&self, track_s_m: &[f64]) -> (Vec<f64>, Vec<f64>) {
        track_s_m
            .iter()
            .map(|&s| {
                let c = &self.corners[self.corner_at(s)];
                (c.lateral_fraction, c.longitudinal_fraction)
            })
            .unzip()
    }

    /// The preview at each of the lap distances `track_s_m` (m), s.
    pub fn preview_per_point(&self, track_s_m: &[f64]) -> Vec<f64> {
        track_s_m.iter().map(|&s| self.corners[self.corner_at(s)].preview_s).collect()
    }

    /// Writes the margins as CSV (atomic).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        write_csv_atomic(path, &self.corners)
    }

    /// Reads margins for `track` from a CSV written by [`CornerMargins::save`]: one row per corner of
    /// the track, in its order and with its names and sectors, fractions in (0, [`MAX_FRACTION`]].
    pub fn load(path: &Path, track: &Track) -> Result<Self, ConfigError> {
        let corners: Vec<CornerMargin> = read_rows(path)?;
        let sectors = corner_sectors(track);
        if corners.len() != sectors.len() {
            return Err(ConfigError::new(
                path,
                "",
                format!(
                    "{} rows, expected one per corner of track {} ({})",
                    corners.len(),
                    track.spec.name,
                    sectors.len()
                ),
            ));
        }
        for (i, (c, s)) in corners.iter().zip(&sectors).enumerate() {
            let row = format!("row {}", i + 2);
            if c.corner != s.name
                || (c.start_m - s.start_m).abs() > 1e-6
                || (c.end_m - s.end_m).abs() > 1e-6
            {
                return Err(ConfigError::new(
                    path,
                    format!("{row} corner"),
                    format!(
                        "expected corner {} from {:.3} m to {:.3} m of track {}, got {} from {:.3} m to {:.3} m",
                        s.name, s.start_m, s.end_m, track.spec.name, c.corner, c.start_m, c.end_m
                    ),
                ));
            }
            for (field, v) in [
                ("lateral_fraction", c.lateral_fraction),
                ("longitudinal_fraction", c.longitudinal_fraction),
            ] {
                if !(v > 0.0 && v <= MAX_FRACTION) {
                    return Err(ConfigError::new(
                        path,
                        format!("{row} {field}"),
                        format!("expected a fraction in (0, {MAX_FRACTION}], got {v}"),
                    ));
                }
            }
            if !(0.0..=MAX_PREVIEW_S).contains(&c.preview_s) {
                return Err(ConfigError::new(
                    path,
                    format!("{row} preview_s"),
                    format!("expected a time in [0, {MAX_PREVIEW_S}] s, got {}", c.preview_s),
                ));
            }
        }
        Ok(Self { corners })
    }
}
