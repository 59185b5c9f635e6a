//! The racing driver: a racing line at its quasi-steady-state speed profile.
//!
//! Plan (once per track and car): the line (`line`): by default the line of least QSS lap time
//! ([`crate::vehicle::min_time_line`], searched from the minimum-curvature line of
//! [`crate::track::path`] with the driver's uniform margins), or the minimum-curvature line
//! itself, keeping `edge_margin_m` beyond the car's half width from the road edges; and the QSS
//! speed profile on it ([`crate::vehicle::qss`]: the car's own tire layer on the friction ellipse,
//! the engine's best gear, drag and grade) with the tire's lateral and longitudinal peak friction
//! scaled by the driver's margins: `grip_fraction` and `longitudinal_grip_fraction` everywhere, or
//! per corner ([`CornerMargins`], as [`super::practise`] learns them).
//! Control each step:
//! - longitudinal: the pedal the plan's acceleration needs at the car's speed (feed-forward: the
//!   force m·a plus drag, rolling resistance and grade, over the engine's best-gear force or the
//!   brakes' full-pedal force), plus `speed_gain` per m/s of speed error against the profile
//!   `preview_s` ahead (per corner, as practice learns it); so the car only uses the longitudinal
//!   grip the friction ellipse leaves;
//! - lateral ([`Steering`]): by default the line's curvature as feed-forward with feedback on the
//!   lateral error projected ahead (Kapania & Gerdes 2015), or pure pursuit (Coulter 1992) on the
//!   line's point `lookahead_s`·v (at least `min_lookahead_m`) ahead;
//! - stability: beyond `max_slip_angle_rad` of body slip the pedal is scaled back by
//!   `slip_pedal_scale` and the steering turns into the slide by `countersteer` per rad of slip.

use super::Driver;
use super::baseline::steer_towards;
use super::corner_margins::CornerMargins;
use crate::config::{Check, ConfigError, Validate};
use crate::sim::Sim;
use crate::track::{LateralGrid, Track, TrackPath, path};
use crate::vehicle::min_time_line::{MinTimeSearch, min_time_line};
use crate::vehicle::qss::{self, Envelope, QssModel, QssResult};
use crate::vehicle::{CarSpec, Controls};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Tuning of the racing driver (dimensionless unless the name says). As a TOML file
/// (`drive --racing-config`), every key is optional and takes the default below when left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RacingConfig {
    /// Fraction of the tire's lateral friction the speed profile is planned with (1 = the QSS
    /// limit): the cornering margin.
    pub grip_fraction: f64,
    /// Fraction of the tire's longitudinal friction the plan brakes and accelerates with.
    pub longitudinal_grip_fraction: f64,
    /// Distance kept between the car's side and the road edge, m.
    pub edge_margin_m: f64,
    /// Spacing of the line's points, m.
    pub line_step_m: f64,
    /// Gradient-descent iterations of the minimum-curvature line.
    pub line_iterations: usize,
    /// Which line the driver follows.
    pub line: LineKind,
    /// Descent steps of the minimum-time line (from the minimum-curvature one), when `line` is
    /// `min_time`.
    pub min_time_iterations: usize,
    /// The QSS model whose lap time the minimum-time line minimises.
    pub min_time_model: QssModel,
    /// Speed-profile preview, s.
    pub preview_s: f64,
    /// Throttle (or brake) per m/s of speed error.
    pub speed_gain: f64,
    /// How the driver steers along its line.
    pub steering: Steering,
    /// Pure-pursuit look-ahead time, s, and its minimum distance, m.
    pub lookahead_s: f64,
    pub min_lookahead_m: f64,
    /// Feedback-feedforward steering: the road-wheel angle per m of projected lateral error,
    /// rad/m.
    pub path_gain_radpm: f64,
    /// Feedback-feedforward steering: the distance ahead the lateral error is projected to along
    /// the car's heading, m.
    pub projection_m: f64,
    /// Feedback-feedforward steering: the understeer gradient of the feed-forward, rad of
    /// road-wheel angle per m/s² of lateral acceleration.
    pub understeer_rad_per_mps2: f64,
    /// Body slip angle atan(v_y / v_x) beyond which the driver catches a slide, rad.
    pub max_slip_angle_rad: f64,
    /// Pedal scale while sliding.
    pub slip_pedal_scale: f64,

    /// Steering input towards the slide per rad of excess slip.
    pub countersteer: f64,
}

impl Default for RacingConfig {
    fn default() -> Self {
        Self {
            grip_fraction: 0.90,
            longitudinal_grip_fraction: 0.70,
            edge_margin_m: 0.3,
            line_step_m: 5.0,
            line_iterations: 20_000,
            line: LineKind::MinTime,
            min_time_iterations: 60,
            min_time_model: QssModel::PointMass,
            preview_s: 0.2,
            speed_gain: 1.0,
            steering: Steering::FeedbackFeedforward,
            lookahead_s: 0.4,
            min_lookahead_m: 8.0,
            path_gain_radpm: 0.06,
            projection_m: 10.0,
            understeer_rad_per_mps2: 0.003,
            max_slip_angle_rad: 0.10,
            slip_pedal_scale: 0.3,
            countersteer: 1.0,
        }
    }
}

/// How the racing driver steers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Steering {
    /// Pure pursuit (Coulter 1992) of the line's point `lookahead_s`·v ahead.
    PurePursuit,
    /// The line's curvature as feed-forward, (L + K_ug·v²)·κ, plus feedback on the lateral error
    /// projected `projection_m` ahead along the car's heading, −k·(e + x·sin Δψ) (Kapania &
    /// Gerdes 2015, "Design of a feedback-feedforward steering controller for accurate path
    /// tracking and stability at the limits of handling").
    FeedbackFeedforward,
}

/// The racing driver's line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineKind {
    /// The minimum-curvature line ([`path::min_curvature_line`]).
    MinCurvature,
    /// The line of least QSS lap time with the driver's uniform margins, searched from the
    /// minimum-curvature one ([`crate::vehicle::min_time_line`]; ~3 s on Brondehach on one core
    /// with the point-mass model, minutes with `min_time_model = "axle_loads"`).
    MinTime,
}

impl Validate for RacingConfig {
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let bad = |field: &str, expected: &str, got: String| {
            Err(ConfigError::new(file, field, format!("expected {expected}, got {got}")))
        };
        for (field, v) in [
            ("grip_fraction", self.grip_fraction),
            ("longitudinal_grip_fraction", self.longitudinal_grip_fraction),
        ] {
            if !(v > 0.0 && v <= 1.5) {
                return bad(field, "a fraction in (0, 1.5]", v.to_string());
            }
        }
        let ck = Check { file };
        ck.positive("line_step_m", self.line_step_m)?;
        ck.positive("lookahead_s", self.lookahead_s)?;
        ck.positive("min_lookahead_m", self.min_lookahead_m)?;
        ck.non_negative("path_gain_radpm", self.path_gain_radpm)?;
        ck.non_negative("projection_m", self.projection_m)?;
        ck.range("understeer_rad_per_mps2", self.understeer_rad_per_mps2, -0.1, 0.1)?;
        ck.positive("max_slip_angle_rad", self.max_slip_angle_rad)?;
        ck.non_negative("edge_margin_m", self.edge_margin_m)?;
        ck.non_negative("preview_s", self.preview_s)?;
        ck.non_negative("speed_gain", self.speed_gain)?;
        ck.non_negative("countersteer", self.countersteer)?;
        ck.range("slip_pedal_scale", self.slip_pedal_scale, 0.0, 1.0)?;
        if self.line_iterations == 0 {
            return bad("line_iterations", "at least 1", "0".into());
        }
        Ok(())
    }
}

/// The racing driver with its line and speed profile.
#[derive(Debug, Clone)]
pub struct RacingDriver {
    pub config: RacingConfig,
    /// The line it follows, sampled evenly in lap distance (`track_s_m`).
    pub line: TrackPath,
    /// The QSS solution on the line with the tire's friction scaled by the margins of each corner.
    pub plan: QssResult,
    /// The plan's longitudinal acceleration at each point of the line, m/s².
    pub plan_accel_mps2: Vec<f64>,
    /// The speed-error preview at each point of the line (its corner's), s.
    pub preview_s: Vec<f64>,
    mass_kg: f64,
    /// Brake force at full pedal, N.
    brake_force_n: f64,
    /// Lap distance between the line's points, m.
    step_m: f64,
    wheelbase_m: f64,
    lock_rad: f64,
    road_friction: f64,
}

impl RacingConfig {
    /// This config's margins (its two grip fractions and its preview) in every corner of `track`.
    pub fn uniform_margins(&self, track: &Track) -> CornerMargins {
        CornerMargins::uniform(
            track,
            self.grip_fraction,
            self.longitudinal_grip_fraction,
            self.preview_s,
        )
    }
}

impl RacingDriver {
    /// The driver with the config's margins in every corner.
    pub fn new(track: &Track, car: &CarSpec, config: RacingConfig, g: f64) -> Self {
        let margins = config.uniform_margins(track);
        let line = Self::plan_line(track, car, &config, g);
        Self::on_line(track, car, config, g, line, &margins)
    }

    /// The line the driver follows (the costly part of its plan, m); `g` in m/s².
    pub fn plan_line(track: &Track, car: &CarSpec, config: &RacingConfig, g: f64) -> TrackPath {
        let margin = 0.5 * car.body.size_m[1] + config.edge_margin_m;
        let line =
            path::min_curvature_line(track, config.line_step_m, margin, config.line_iterations);
        match config.line {
            LineKind::MinCurvature => line,
            LineKind::MinTime => {
                let grid = LateralGrid::new(track, line.s_m.len());
                let env = Envelope {
                    model: config.min_time_model,
                    ..Envelope::new(car, track.spec.surfaces.road.friction, g)
                };
                let n = grid.len();
                let search = MinTimeSearch {
                    iterations: config.min_time_iterations,
                    ..MinTimeSearch::default()
                };
                min_time_line(
                    &grid,
                    &line.offset_m,
                    margin,
                    &env,
                    qss::top_speed(&env),
                    &vec![config.grip_fraction; n],
                    &vec![config.longitudinal_grip_fraction; n],
                    &search,
                )
                .path
            }
        }
    }

    /// The driver on `line` (from [`RacingDriver::plan_line`]) with its margins corner by corner
    /// (`config`'s two grip fractions and its preview are then not used).
    pub fn on_line(
        track: &Track,
        car: &CarSpec,
        config: RacingConfig,
        g: f64,
        line: TrackPath,
        margins: &CornerMargins,
    ) -> Self {
        let env = Envelope::new(car, track.spec.surfaces.road.friction, g);
        let (lateral, longitudinal) = margins.per_point(&line.track_s_m);
        let plan =
            qss::solve_with_margins(&line, &env, qss::top_speed(&env), &lateral, &longitudinal);
        let n = line.s_m.len();
        let plan_accel_mps2 = (0..n)
            .map(|i| {
                let (v0, v1) = (plan.v_mps[i], plan.v_mps[(i + 1) % n]);
                let ds = (line.s_m[(i + 1) % n] - line.s_m[i]).rem_euclid(line.length_m).max(1e-3);
                (v1 * v1 - v0 * v0) / (2.0 * ds)
            })
            .collect();
        let step_m = track.length_m / n as f64;
        Self {
            preview_s: margins.preview_per_point(&line.track_s_m),
            config,
            plan_accel_mps2,
            mass_kg: car.total_mass_kg(),
            brake_force_n: car.brakes.max_torque_nm / car.tire.radius_m,
            road_friction: env.road_friction,
            line,
            plan,
            step_m,
            wheelbase_m: car.body.wheelbase_m,
            lock_rad: car.steering.lock_deg.to_radians(),
        }
    }

    /// The line's index and interpolation weight at lap distance `s`.
    fn locate(&self, s: f64) -> (usize, usize, f64) {
        let n = self.line.s_m.len();
        let u = (s / self.step_m).rem_euclid(n as f64);
        let i = (u.floor() as usize).min(n - 1);
        (i, (i + 1) % n, u - i as f64)
    }

    /// Planned speed at lap distance `s`, m/s.
    pub fn target_speed(&self, s: f64) -> f64 {
        let (i, j, t) = self.locate(s);
        self.plan.v_mps[i] + (self.plan.v_mps[j] - self.plan.v_mps[i]) * t
    }

    /// The line's point at lap distance `s`, m.
    pub fn line_point(&self, s: f64) -> [f64; 2] {
        let (i, j, t) = self.locate(s);
        let (a, b) = (self.line.xy_m[i], self.line.xy_m[j]);
        [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
    }

    /// The car's lateral error from the line (m, + left of it), its heading `yaw_rad` against the
    /// line's (rad, + pointing left of it) and the line's curvature there (1/m), at the line's
    /// segment nearest to the car among the four points either side of lap distance `s`.
    fn path_error(&self, sim: &Sim, s: f64, yaw_rad: f64) -> (f64, f64, f64) {
        let n = self.line.s_m.len();
        let (i0, _, _) = self.locate(s);
        let p = sim.position();
        let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
        for k in 0..9 {
            let i = (i0 + n + k - 4) % n;
            let (a, b) = (self.line.xy_m[i], self.line.xy_m[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = (dx * dx + dy * dy).max(1e-9);
            let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0);
            let (ex, ey) = (p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
            let d2 = ex * ex + ey * ey;
            if d2 < best.0 {
                let e = d2.sqrt().copysign(dx * ey - dy * ex);
                let heading = dy.atan2(dx);
                let kappa = self.line.curvature_1pm[i]
                    + (self.line.curvature_1pm[(i + 1) % n] - self.line.curvature_1pm[i]) * t;
                best = (d2, e, crate::track::wrap_angle(yaw_rad - heading), kappa);
            }
        }
        (best.1, best.2, best.3)
    }

    /// The feed-forward pedal for the plan's acceleration at lap distance `s` and speed `v`.
    fn pedal_feed_forward(&self, sim: &Sim, s: f64, v: f64) -> f64 {
        let (i, _, _) = self.locate(s);
        let env = Envelope::new(&sim.car.spec, self.road_friction, sim.config.gravity_mps2);
        let slope = self.line.slope[i];
        let force =
            self.mass_kg * (self.plan_accel_mps2[i] + env.g * slope) + env.resistance_n(v, slope);
        if force >= 0.0 {
            (force / env.engine_force_n(v).max(1.0)).min(1.0)
        } else {
            (force / self.brake_force_n).max(-1.0)
        }
    }
}

impl Driver for RacingDriver {
    fn act(&mut self, sim: &Sim) -> Controls {
        let c = &self.config;
        let smp = sim.sample();
        let v = smp.speed_mps;
        let (i, _, _) = self.locate(sim.odometer.s_m);
        let target = self.target_speed(sim.odometer.s_m + v * self.preview_s[i]);
        let mut pedal = (self.pedal_feed_forward(sim, sim.odometer.s_m, v)
            + c.speed_gain * (target - v))
            .clamp(-1.0, 1.0);
        let mut steer = match c.steering {
            Steering::PurePursuit => {
                let look = (c.lookahead_s * v).max(c.min_lookahead_m);
                steer_towards(
                    sim,
                    self.line_point(sim.odometer.s_m + look),
                    self.wheelbase_m,
                    self.lock_rad,
                )
            }
            Steering::FeedbackFeedforward => {
                let (e, dpsi, kappa) = self.path_error(sim, sim.odometer.s_m, sim.yaw_rad());
                let delta = (self.wheelbase_m + c.understeer_rad_per_mps2 * v * v) * kappa
                    - c.path_gain_radpm * (e + c.projection_m * dpsi.sin());
                (delta / self.lock_rad).clamp(-1.0, 1.0)
            }
        };
        let slip = if smp.vx_mps > 5.0 { smp.vy_mps.atan2(smp.vx_mps) } else { 0.0 };
        let excess = slip.abs() - c.max_slip_angle_rad;
        if excess > 0.0 {
            pedal *= c.slip_pedal_scale;
            steer = (steer + c.countersteer * excess * slip.signum()).clamp(-1.0, 1.0);
        }
        Controls::new(pedal, steer)
    }
}
