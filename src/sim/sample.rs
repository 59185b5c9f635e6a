//! The sim's per-step state: what telemetry records, the environment's `info` carries and the plots
//! draw.

/// The car's state after a control step, as telemetry records it (SI units; the unit is in each
/// name).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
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
