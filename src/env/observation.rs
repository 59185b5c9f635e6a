//! The state-vector observation (TORCS/SCR-like sensors) and the declared spaces.
//!
//! State vector, 28 values, scaled to about ±1:
//! - 19 range finders at −90, −75, −60, −45, −30, −20, −15, −10, −5, 0, 5, 10, 15, 20, 30, 45,
//!   60, 75, 90° from the car's heading (positive left): distance along the ray, in the plane, to
//!   the road edge (|track_pos| = 1), / 200 m (200 m at most; 0 when the car is off the road);
//! - speed forward and left in the body frame, / 50 m/s;
//! - heading error (track direction minus yaw), / π;
//! - track_pos;
//! - four wheel spin speeds, / 150 rad/s;
//! - engine speed, / 10 000 rpm;
//!
//! then, for each distance d of `env.state_preview_m` (none by default), the road d ahead of the
//! car along the centreline: its curvature × 50 m (1 for a 50 m radius, + left) and its vertical
//! curvature × 500 m (−1 over a crest of 500 m radius, which unloads the tires by v²/500). Range
//! finders see neither a crest nor a corner beyond 200 m; the preview is the course information
//! racing agents are commonly given (Fuchs et al. 2021, "Super-human performance in Gran Turismo
//! Sport using deep reinforcement learning", course points ahead).

use crate::sim::Sim;
use crate::track::{Track, TrackPath, path};

/// Range-finder angles, degrees (SCR's default set).
pub const RANGE_ANGLES_DEG: [f64; 19] = [
    -90.0, -75.0, -60.0, -45.0, -30.0, -20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0,
    45.0, 60.0, 75.0, 90.0,
];
/// Longest range, m.
pub const RANGE_MAX_M: f64 = 200.0;
/// Length of the state vector.
pub const STATE_LEN: usize = 28;

/// A box space: shape and bounds (same for every element).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    pub shape: Vec<usize>,
    pub low: f64,
    pub high: f64,
    /// `u8` for pixels, `f32` for state vectors and actions.
    pub dtype: &'static str,
}

/// Distance along a ray from (x, y) with heading `angle` to the road edge, by sphere tracing on
/// the distance to the edge (which bounds the distance along any ray), m.
pub fn range_to_edge(track: &Track, p: [f64; 3], hint_s: f64, angle: f64) -> f64 {
    let (sa, ca) = angle.sin_cos();
    let mut t = 0.0;
    let mut s = hint_s;
    for _ in 0..64 {
        let q = [p[0] + t * ca, p[1] + t * sa, p[2]];
        let c = track.project(q, Some(s));
        s = c.s_m;
        let half = track.frame(s).half_width_m;
        let margin = half - c.lateral_m.abs();
        if margin <= 0.01 {
            return if t == 0.0 && margin < 0.0 { 0.0 } else { t.min(RANGE_MAX_M) };
        }
        t += margin.max(0.05);
        if t >= RANGE_MAX_M {
            return RANGE_MAX_M;
        }
    }
    t.min(RANGE_MAX_M)
}

/// Spacing of the centreline samples the preview reads, m.
const PREVIEW_STEP_M: f64 = 2.5;

/// The road ahead for the state vector's preview: the centreline's curvature and vertical
/// curvature every [`PREVIEW_STEP_M`], and the distances ahead to read them at.
#[derive(Debug, Clone)]
pub struct RoadAhead {
    distances_m: Vec<f64>,
    /// Empty when there are no distances.
    centreline: Option<TrackPath>,
}

impl RoadAhead {
    pub fn new(track: &Track, distances_m: &[f64]) -> Self {
        let centreline = (!distances_m.is_empty()).then(|| path::centreline(track, PREVIEW_STEP_M));
        Self { distances_m: distances_m.to_vec(), centreline }
    }

    /// Appends the preview at lap distance `s_m` (m) to `out`.
    fn extend(&self, track_length_m: f64, s_m: f64, out: &mut Vec<f32>) {
        let Some(c) = &self.centreline else { return };
        let n = c.s_m.len();
        for d in &self.distances_m {
            let u = (s_m + d).rem_euclid(track_length_m) / track_length_m * n as f64;
            let i = (u.round() as usize) % n;
            out.push((c.curvature_1pm[i] * 50.0) as f32);
            out.push((c.vertical_curvature_1pm[i] * 500.0) as f32);
        }
    }
}

/// The state vector of `sim` with the preview of `ahead` (see the module documentation).
pub fn state_vector(sim: &Sim, ahead: &RoadAhead) -> Vec<f32> {
    let mut out = vec![0f32; STATE_LEN];
    let p = sim.position();
    let yaw = sim.yaw_rad();
    let smp = sim.sample();
    let on_road = smp.track_pos.abs() <= 1.0;
    for (i, a) in RANGE_ANGLES_DEG.iter().enumerate() {
        let r = if on_road {
            range_to_edge(&sim.track, p, sim.odometer.s_m, yaw + a.to_radians())
        } else {
            0.0
        };
        out[i] = (r / RANGE_MAX_M) as f32;
    }
    out[19] = (smp.vx_mps / 50.0) as f32;
    out[20] = (smp.vy_mps / 50.0) as f32;
    out[21] = (smp.heading_error_rad / std::f64::consts::PI) as f32;
    out[22] = smp.track_pos as f32;
    for k in 0..4 {
        out[23 + k] = (smp.wheel_radps[k] / 150.0) as f32;
    }
    out[27] = (smp.rpm / 10_000.0) as f32;
    ahead.extend(sim.track.length_m, sim.odometer.s_m, &mut out);
    out
}
