//! What an episode did: the summary in the last step's `info` and in the JSON beside a recorded
//! episode's telemetry.

use super::reward::Termination;
use crate::telemetry::is_clean;
use serde::{Deserialize, Serialize};

/// How far an episode got and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Control steps.
    pub steps: u64,
    /// Distance along the centreline from the start, m.
    pub distance_m: f64,
    /// Lap time when the lap was finished, s.
    pub lap_time_s: Option<f64>,
    /// Why it ended; `None` when it was truncated by `env.max_steps` (a finish that
    /// `env.finish_truncates` reports as truncated keeps `Finished`).
    pub termination: Option<Termination>,
    /// Ended by `env.max_steps` (Gymnasium's truncation), or a finish with `env.finish_truncates`.
    pub truncated: bool,
    /// Sum of the rewards.
    pub episode_return: f64,
    /// Largest |lateral offset / half width| of the car centre (1 at an edge).
    pub max_abs_track_pos: f64,
    /// Damage at the end (TORCS's damage points, cumulative).
    pub damage: f64,
}

impl EpisodeSummary {
    /// The termination's name, or `truncated`.
    pub fn end_name(&self) -> &'static str {
        self.termination.map(Termination::name).unwrap_or("truncated")
    }

    /// A finished lap that was clean ([`is_clean`]: within the track edges, no damage): the laps
    /// the lap-time goals count.
    pub fn clean_lap(&self) -> bool {
        self.lap_time_s.is_some() && is_clean(self.max_abs_track_pos, self.damage)
    }
}
