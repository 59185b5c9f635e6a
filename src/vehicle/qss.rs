//! Quasi-steady-state (QSS) minimum lap time: a point mass with the car's grip envelope on a path.
//!
//! On a path sampled every `ds` (Heilmeier et al. 2019; Lenzo & Rossi 2020):
//! 1. the cornering limit v²·|κ| = a_y,max(v) with
//!    a_y,max = μ_y(F̄z)·(m·(g·cos θ + v²·κ_v) + ½ρ·ClA·v²)/m, μ_y from the tire layer at the mean
//!    wheel load F̄z (load sensitivity) times the road friction, κ_v the road's vertical curvature
//!    (a crest, κ_v < 0, unloads the tires), solved by fixed-point iteration;
//! 2. a forward pass accelerating with what the friction ellipse leaves after the lateral demand,
//!    limited by the engine (the best gear's wheel force at each speed, launch clutch slip below the
//!    launch speed), less drag, rolling resistance and the grade;
//! 3. a backward pass braking the same way (drag and an uphill grade help);
//!
//! run twice round the loop for a flying lap; the lap time is Σ ds / v̄.
//! The path is the centreline or a minimum-curvature line ([`crate::track::path`]).

use super::CarSpec;
use super::powertrain::full_torque_nm;
use crate::track::TrackPath;

/// The QSS solution on a path.
#[derive(Debug, Clone)]
pub struct QssResult {
    pub v_mps: Vec<f64>,
    /// The cornering limit alone, m/s.
    pub v_corner_mps: Vec<f64>,
    pub lap_time_s: f64,
}

/// The car's grip and power envelope for the point mass.
pub struct Envelope<'a> {
    pub car: &'a CarSpec,
    pub road_friction: f64,
    pub g: f64,
}

impl Envelope<'_> {
    fn mass(&self) -> f64 {
        self.car.total_mass_kg()
    }
    /// Downforce coefficient, N/(m/s)².
    pub fn c_down(&self) -> f64 {
        0.5 * self.car.aero.air_density_kg_m3
            * (self.car.aero.downforce_area_front_m2 + self.car.aero.downforce_area_rear_m2)
    }
    /// The road's normal force on the car at speed `v` on grade `slope` with vertical curvature
    /// `kv` (1/m), N.
    fn normal_n(&self, v: f64, slope: f64, kv: f64) -> f64 {
        let weight = self.g * (1.0 + slope * slope).sqrt().recip() + v * v * kv;
        (self.mass() * weight + self.c_down() * v * v).max(0.0)
    }
    /// Largest lateral acceleration at speed `v`, m/s².
    pub fn ay_max(&self, v: f64, slope: f64) -> f64 {
        self.ay_max_on(v, slope, 0.0)
    }
    /// [`Envelope::ay_max`] where the road has vertical curvature `kv`, 1/m.
    pub fn ay_max_on(&self, v: f64, slope: f64, kv: f64) -> f64 {
        let n = self.normal_n(v, slope, kv);
        self.car.tire.pacejka.peak_mu_y(n / 4.0, self.road_friction) * n / self.mass()
    }
    /// Largest longitudinal (braking) acceleration from the tires at speed `v`, m/s².
    pub fn ax_max(&self, v: f64, slope: f64) -> f64 {
        self.ax_max_on(v, slope, 0.0)
    }
    /// [`Envelope::ax_max`] where the road has vertical curvature `kv`, 1/m.
    pub fn ax_max_on(&self, v: f64, slope: f64, kv: f64) -> f64 {
        let n = self.normal_n(v, slope, kv);
        self.car.tire.pacejka.peak_mu_x(n / 4.0, self.road_friction) * n / self.mass()
    }
    /// Best wheel force of the engine at speed `v`, N.
    pub fn engine_force_n(&self, v: f64) -> f64 {
        let (e, g) = (&self.car.engine, &self.car.gearbox);
        let r = self.car.tire.radius_m;
        g.ratios
            .iter()
            .filter_map(|gear| {
                let ratio = gear * g.final_drive;
                let rpm = v / r * ratio * 60.0 / std::f64::consts::TAU;
                (rpm < e.rev_limit_rpm).then(|| {
                    full_torque_nm(self.car, rpm.max(e.launch_rpm)) * ratio * g.efficiency / r
                })
            })
            .fold(0.0, f64::max)
    }
    /// Drag plus rolling resistance at speed `v`, N (the rolling part without the vertical
    /// curvature's share of the load: a fraction of a per cent of it).
    pub fn resistance_n(&self, v: f64, slope: f64) -> f64 {
        0.5 * self.car.aero.air_density_kg_m3 * self.car.aero.drag_area_m2 * v * v
            + self.car.tire.rolling_resistance * self.normal_n(v, slope, 0.0)
    }
    /// The cornering speed limit for curvature `k` on grade `slope` with vertical curvature `kv`
    /// (fixed point of v² = a_y,max(v)/|k|), m/s.
    pub fn corner_speed(&self, k: f64, slope: f64, kv: f64, v_cap: f64) -> f64 {
        let k = k.abs();
        if k < 1e-9 {
            return v_cap;
        }
        let mut v = v_cap;
        for _ in 0..100 {
            let next = (self.ay_max_on(v, slope, kv) / k).sqrt().min(v_cap);
            if (next - v).abs() < 1e-9 {
                break;
            }
            v = next;
        }
        v
    }
}

/// Solves the QSS speed profile on `path`; `v_cap` bounds the speed (m/s).
pub fn solve(path: &TrackPath, env: &Envelope, v_cap: f64) -> QssResult {
    let n = path.s_m.len();
    let m = env.car.total_mass_kg();
    let ds = |i: usize| path.step_m(i);
    let kv = &path.vertical_curvature_1pm;
    let vc: Vec<f64> = (0..n)
        .map(|i| env.corner_speed(path.curvature_1pm[i], path.slope[i], kv[i], v_cap))
        .collect();
    let mut v = vc.clone();
    let ellipse = |a_max: f64, v: f64, k: f64, ay_max: f64| {
        let ay = v * v * k.abs();
        a_max * (1.0 - (ay / ay_max).powi(2)).max(0.0).sqrt()
    };
    // start the passes at the slowest point so both passes see a whole lap
    let start = (0..n).min_by(|&a, &b| vc[a].partial_cmp(&vc[b]).unwrap()).unwrap_or(0);
    for _ in 0..2 {
        for j in 0..n {
            let i = (start + j) % n;
            let k = (i + 1) % n;
            let (vi, sl, kk) = (v[i], path.slope[i], path.curvature_1pm[i]);
            let drive = (env.engine_force_n(vi) / m).min(ellipse(
                env.ax_max_on(vi, sl, kv[i]),
                vi,
                kk,
                env.ay_max_on(vi, sl, kv[i]),
            ));
            let a = drive - env.resistance_n(vi, sl) / m - env.g * sl;
            v[k] = v[k].min((vi * vi + 2.0 * a * ds(i)).max(0.0).sqrt());
        }
        for j in 0..n {
            let k = (start + n - j) % n;
            let i = (k + n - 1) % n;
            let (vk, sl, kk) = (v[k], path.slope[i], path.curvature_1pm[i]);
            let brake = ellipse(env.ax_max_on(vk, sl, kv[i]), vk, kk, env.ay_max_on(vk, sl, kv[i]))
                + env.resistance_n(vk, sl) / m
                + env.g * sl;
            v[i] = v[i].min((vk * vk + 2.0 * brake.max(0.0) * ds(i)).sqrt());
        }
    }
    let lap: f64 = (0..n).map(|i| ds(i) / (0.5 * (v[i] + v[(i + 1) % n])).max(0.1)).sum();
    QssResult { v_mps: v, v_corner_mps: vc, lap_time_s: lap }
}

/// The QSS lap as (lap distance of the track, time) pairs from the path's first point (time 0) to
/// a full lap (the pair `(track length, lap time)`), for time comparisons against a driven lap.
pub fn lap_trace(path: &TrackPath, result: &QssResult, track_length_m: f64) -> Vec<(f64, f64)> {
    let n = path.s_m.len();
    let mut out = Vec::with_capacity(n + 1);
    let mut t = 0.0;
    for i in 0..n {
        out.push((path.track_s_m[i], t));
        let ds =
            if i + 1 < n { path.s_m[i + 1] - path.s_m[i] } else { path.length_m - path.s_m[i] };
        t += ds / (0.5 * (result.v_mps[i] + result.v_mps[(i + 1) % n])).max(0.1);
    }
    out.push((track_length_m, t));
    out
}

/// The speed at which drive force equals resistance on the flat (top speed), m/s.
pub fn top_speed(env: &Envelope) -> f64 {
    let mut v = 1.0;
    while v < 150.0 && env.engine_force_n(v) > env.resistance_n(v, 0.0) {
        v += 0.05;
    }
    v
}
