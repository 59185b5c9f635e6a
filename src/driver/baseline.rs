//! The classical baseline driver: a pure-pursuit path tracker on the centreline plus a speed
//! profile from the car's grip.
//!
//! Speed profile (computed once per track and car): the cornering limit
//! m·v²·|κ| = μ·(m·g + ½ρ·ClA·v²) on the largest
//! centreline curvature |κ| within ±`smooth_m`, with
//! μ = `grip_fraction` × tire peak × road friction, then a backward pass braking at `brake_fraction`
//! of what the friction ellipse leaves after the lateral demand, so every corner is reached at its
//! limit speed.
//! Control: throttle/brake proportional to the speed error against the profile `preview_s` ahead;
//! steering by pure pursuit (Coulter 1992) on a point `lookahead_s`·v (at least `min_lookahead_m`)
//! ahead on the centreline: δ = atan(2·L·y / d²), L the wheelbase, (x, y) the point in the car frame.

use super::Driver;
use crate::sim::Sim;
use crate::track::{Track, nearest_sample_index};
use crate::vehicle::{CarSpec, Controls};

/// Tuning of the baseline driver (dimensionless unless the name says).
#[derive(Debug, Clone, PartialEq)]
pub struct BaselineConfig {
    /// Fraction of the tire's peak friction used in corners.
    pub grip_fraction: f64,
    /// Braking deceleration as a fraction of μ·g.
    pub brake_fraction: f64,
    /// Half-width of the window whose largest curvature sets the corner speed, m.
    pub smooth_m: f64,
    /// Speed-profile preview, s.
    pub preview_s: f64,
    /// Throttle per m/s of speed error.
    pub speed_gain: f64,
    /// Pure-pursuit look-ahead time, s, and its minimum distance, m.
    pub lookahead_s: f64,
    pub min_lookahead_m: f64,
    /// Highest target speed, m/s.
    pub max_speed_mps: f64,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            grip_fraction: 0.80,
            brake_fraction: 0.75,
            smooth_m: 8.0,
            preview_s: 0.25,
            speed_gain: 0.5,
            lookahead_s: 0.45,
            min_lookahead_m: 7.0,
            max_speed_mps: 95.0,
        }
    }
}

/// The baseline driver with its precomputed speed profile.
#[derive(Debug, Clone)]
pub struct BaselineDriver {
    pub config: BaselineConfig,
    /// Target speed at every track sample, m/s.
    pub profile_mps: Vec<f64>,
    ds_m: f64,
    wheelbase_m: f64,
    lock_rad: f64,
}

impl BaselineDriver {
    pub fn new(track: &Track, car: &CarSpec, config: BaselineConfig, g: f64) -> Self {
        let n = track.samples.len();
        let ds = track.ds_m;
        let w = (config.smooth_m / ds).round() as isize;
        let kappa: Vec<f64> = (0..n as isize)
            .map(|i| {
                (-w..=w)
                    .map(|o| {
                        track.samples[(i + o).rem_euclid(n as isize) as usize].curvature_1pm.abs()
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        let mu = config.grip_fraction * car.tire.pacejka.pdy1 * track.spec.surfaces.road.friction;
        let m = car.total_mass_kg();
        let c_down = 0.5
            * car.aero.air_density_kg_m3
            * (car.aero.downforce_area_front_m2 + car.aero.downforce_area_rear_m2);
        let vmax = config.max_speed_mps;
        let mut v: Vec<f64> = kappa
            .iter()
            .map(|&k| {
                let den = m * k - mu * c_down;
                if den <= 0.0 { vmax } else { (mu * m * g / den).sqrt().min(vmax) }
            })
            .collect();
        // backward pass: braking uses what the friction ellipse leaves after the lateral demand
        for _ in 0..2 {
            for i in (0..n).rev() {
                let next = v[(i + 1) % n];
                let a_tot = mu * (g + c_down * next * next / m);
                let a_lat = next * next * kappa[i];
                let a_brake =
                    config.brake_fraction * (a_tot * a_tot - a_lat * a_lat).max(0.0).sqrt();
                v[i] = v[i].min((next * next + 2.0 * a_brake * ds).sqrt());
            }
        }
        Self {
            config,
            profile_mps: v,
            ds_m: ds,
            wheelbase_m: car.body.wheelbase_m,
            lock_rad: car.steering.lock_deg.to_radians(),
        }
    }

    /// Target speed at lap distance `s`, m/s.
    pub fn target_speed(&self, s: f64) -> f64 {
        self.profile_mps[nearest_sample_index(s, self.ds_m, self.profile_mps.len())]
    }
}

impl Driver for BaselineDriver {
    fn act(&mut self, sim: &Sim) -> Controls {
        let c = &self.config;
        let s = sim.odometer.s_m;
        let smp = sim.sample();
        let v = smp.speed_mps;
        let target = self.target_speed(s + v * c.preview_s);
        let throttle_brake = (c.speed_gain * (target - v)).clamp(-1.0, 1.0);
        let steer = pure_pursuit(
            sim,
            (c.lookahead_s * v).max(c.min_lookahead_m),
            self.wheelbase_m,
            self.lock_rad,
        );
        Controls::new(throttle_brake, steer)
    }
}

/// Pure pursuit (Coulter 1992) on the centreline point `look_m` ahead: the steering input in
/// [−1, 1] for road-wheel angle δ = atan(2·L·y / d²), L the wheelbase, (x, y) the point in the car
/// frame, `lock_rad` the steering lock.
pub fn pure_pursuit(sim: &Sim, look_m: f64, wheelbase_m: f64, lock_rad: f64) -> f64 {
    let p = sim.track.frame(sim.odometer.s_m + look_m).pos_m;
    steer_towards(sim, [p[0], p[1]], wheelbase_m, lock_rad)
}

/// The pure-pursuit steering input in [−1, 1] towards the point `p` (m, world plane).
pub fn steer_towards(sim: &Sim, p: [f64; 2], wheelbase_m: f64, lock_rad: f64) -> f64 {
    let pos = sim.position();
    let (sy, cy) = sim.yaw_rad().sin_cos();
    let (dx, dy) = (p[0] - pos[0], p[1] - pos[1]);
    let x = cy * dx + sy * dy;
    let y = -sy * dx + cy * dy;
    let d2 = (x * x + y * y).max(1e-6);
    ((2.0 * wheelbase_m * y / d2).atan() / lock_rad).clamp(-1.0, 1.0)
}
