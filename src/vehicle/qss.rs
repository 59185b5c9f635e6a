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

/// How the envelope turns the car into limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QssModel {
    /// A point mass: the tire's peak μ at the mean wheel load on all four wheels.
    PointMass,
    /// The point mass with its loads per wheel: steady lateral load transfer m·a_y·h split between
    /// the axles by their roll stiffness (springs k·t²/2 plus anti-roll bars k·t², roll centres on
    /// the ground), the lateral force each axle must carry by the weight distribution (m·a_y·b/L at
    /// the front), each wheel's μ at its own load (so transfer costs grip where μ falls with load);
    /// longitudinal load transfer m·a_x·h/L in braking with each wheel at its peak (ABS);
    /// downforce at each axle; and when the engine accelerates the car, the wheels' and the
    /// engine's rotating inertia (I_w·4/r² + I_e·(gear·final)²/r² of equivalent mass in the gear
    /// that accelerates most). Milliken & Milliken 1995, ch. 18 (load transfer), Gillespie 1992,
    /// ch. 2 (equivalent mass).
    AxleLoads,
}

/// The car's grip and power envelope for the point mass.
pub struct Envelope<'a> {
    pub car: &'a CarSpec,
    pub road_friction: f64,
    pub g: f64,
    pub model: QssModel,
}

impl<'a> Envelope<'a> {
    /// The point-mass envelope ([`QssModel::PointMass`]).
    pub fn new(car: &'a CarSpec, road_friction: f64, g: f64) -> Self {
        Self { car, road_friction, g, model: QssModel::PointMass }
    }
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
        let point_mass =
            self.car.tire.pacejka.peak_mu_y(n / 4.0, self.road_friction) * n / self.mass();
        match self.model {
            QssModel::PointMass => point_mass,
            QssModel::AxleLoads => {
                // the largest a_y both axles carry (each axle's margin falls as a_y rises)
                let margin = |ay: f64| self.lateral_margin(v, slope, kv, ay);
                bisect_last(0.0, point_mass, margin)
            }
        }
    }

    /// Axle loads (front, rear) at speed `v`, N: weight by the weight distribution, downforce by
    /// its areas.
    fn axle_loads_n(&self, v: f64, slope: f64, kv: f64) -> [f64; 2] {
        let c = self.car;
        let weight =
            self.mass() * (self.g * (1.0 + slope * slope).sqrt().recip() + v * v * kv).max(0.0);
        let half_rho_v2 = 0.5 * c.aero.air_density_kg_m3 * v * v;
        let wf = c.body.weight_front_fraction;
        [
            weight * wf + half_rho_v2 * c.aero.downforce_area_front_m2,
            weight * (1.0 - wf) + half_rho_v2 * c.aero.downforce_area_rear_m2,
        ]
    }

    /// The smaller of the axles' spare lateral force at lateral acceleration `ay`, as a fraction of
    /// what each must carry (≥ 0 while both carry it).
    fn lateral_margin(&self, v: f64, slope: f64, kv: f64, ay: f64) -> f64 {
        let c = self.car;
        let (f, r) = (&c.suspension.front, &c.suspension.rear);
        let roll = |s: &super::spec::SuspensionSpec| {
            s.spring_n_per_m * s.track_m * s.track_m / 2.0
                + s.anti_roll_n_per_m * s.track_m * s.track_m
        };
        let front_share = roll(f) / (roll(f) + roll(r)).max(1e-9);
        let moment = self.mass() * ay * c.body.cg_height_m;
        let loads = self.axle_loads_n(v, slope, kv);
        let wf = c.body.weight_front_fraction;
        let need = [self.mass() * ay * wf, self.mass() * ay * (1.0 - wf)];
        let shares = [front_share, 1.0 - front_share];
        let tracks = [f.track_m, r.track_m];
        (0..2)
            .map(|a| {
                let transfer = (moment * shares[a] / tracks[a]).min(0.5 * loads[a]);
                let cap = self.wheel_pair_mu_load(loads[a], transfer, true);
                cap / need[a].max(1e-9) - 1.0
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Σ μ(F_z)·F_z of an axle's two wheels with `transfer` N moved from one to the other
    /// (lateral μ when `lateral`, else longitudinal).
    fn wheel_pair_mu_load(&self, axle_n: f64, transfer: f64, lateral: bool) -> f64 {
        let p = &self.car.tire.pacejka;
        let mu = |fz: f64| {
            if lateral {
                p.peak_mu_y(fz, self.road_friction)
            } else {
                p.peak_mu_x(fz, self.road_friction)
            }
        };
        [0.5 * axle_n - transfer, 0.5 * axle_n + transfer]
            .into_iter()
            .map(|fz| if fz > 0.0 { mu(fz) * fz } else { 0.0 })
            .sum()
    }
    /// Largest longitudinal (braking) acceleration from the tires at speed `v`, m/s².
    pub fn ax_max(&self, v: f64, slope: f64) -> f64 {
        self.ax_max_on(v, slope, 0.0)
    }
    /// [`Envelope::ax_max`] where the road has vertical curvature `kv`, 1/m.
    pub fn ax_max_on(&self, v: f64, slope: f64, kv: f64) -> f64 {
        let n = self.normal_n(v, slope, kv);
        let point_mass =
            self.car.tire.pacejka.peak_mu_x(n / 4.0, self.road_friction) * n / self.mass();
        match self.model {
            QssModel::PointMass => point_mass,
            QssModel::AxleLoads => {
                // braking at a_x moves m·a_x·h/L onto the front axle; each wheel at its peak
                let c = self.car;
                let loads = self.axle_loads_n(v, slope, kv);
                let spare = |ax: f64| {
                    let shift =
                        (self.mass() * ax * c.body.cg_height_m / c.body.wheelbase_m).min(loads[1]);
                    let (front, rear) = (loads[0] + shift, loads[1] - shift);
                    let cap = self.wheel_pair_mu_load(front, 0.0, false)
                        + self.wheel_pair_mu_load(rear, 0.0, false);
                    cap / (self.mass() * ax).max(1e-9) - 1.0
                };
                bisect_last(0.0, 1.5 * point_mass, spare)
            }
        }
    }
    /// The engine's acceleration of the car at speed `v` before resistance, m/s²: the best gear's
    /// wheel force over the mass (with [`QssModel::AxleLoads`], over the mass plus the wheels' and
    /// the engine's rotating inertia as equivalent mass, in the gear that accelerates most).
    pub fn drive_accel_mps2(&self, v: f64) -> f64 {
        match self.model {
            QssModel::PointMass => self.engine_force_n(v) / self.mass(),
            QssModel::AxleLoads => {
                let r = self.car.tire.radius_m;
                let wheels = 4.0 * self.car.tire.spin_inertia_kgm2 / (r * r);
                let engine = |ratio: f64| self.car.engine.inertia_kgm2 * ratio * ratio / (r * r);
                self.gear_forces(v)
                    .map(|(ratio, force)| force / (self.mass() + wheels + engine(ratio)))
                    .fold(0.0, f64::max)
            }
        }
    }
    /// Best wheel force of the engine at speed `v`, N.
    pub fn engine_force_n(&self, v: f64) -> f64 {
        self.gear_forces(v).map(|(_, force)| force).fold(0.0, f64::max)
    }
    /// The engine's full-throttle wheel force at speed `v` in each gear below the rev limit:
    /// (overall ratio gear·final, force in N).
    fn gear_forces(&self, v: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (e, g) = (&self.car.engine, &self.car.gearbox);
        let r = self.car.tire.radius_m;
        g.ratios.iter().filter_map(move |gear| {
            let ratio = gear * g.final_drive;
            let rpm = v / r * ratio * 60.0 / std::f64::consts::TAU;
            (rpm < e.rev_limit_rpm).then(|| {
                (ratio, full_torque_nm(self.car, rpm.max(e.launch_rpm)) * ratio * g.efficiency / r)
            })
        })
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
        self.corner_speed_scaled(k, slope, kv, v_cap, 1.0)
    }
    /// [`Envelope::corner_speed`] with the lateral limit scaled by `lateral` (1 = the limit).
    pub fn corner_speed_scaled(
        &self,
        k: f64,
        slope: f64,
        kv: f64,
        v_cap: f64,
        lateral: f64,
    ) -> f64 {
        let k = k.abs();
        if k < 1e-9 {
            return v_cap;
        }
        let mut v = v_cap;
        for _ in 0..100 {
            let next = (lateral * self.ay_max_on(v, slope, kv) / k).sqrt().min(v_cap);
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
    let ones = vec![1.0; path.s_m.len()];
    solve_with_margins(path, env, v_cap, &ones, &ones)
}

/// [`solve`] with the lateral and longitudinal limits at each point of the path scaled by
/// `lateral[i]` and `longitudinal[i]` (a driver's margins, which may vary along the lap; 1 = the
/// envelope's limit).
pub fn solve_with_margins(
    path: &TrackPath,
    env: &Envelope,
    v_cap: f64,
    lateral: &[f64],
    longitudinal: &[f64],
) -> QssResult {
    let n = path.s_m.len();
    assert!(lateral.len() == n && longitudinal.len() == n, "one margin per point of the path");
    let m = env.car.total_mass_kg();
    let ds = |i: usize| path.step_m(i);
    let kv = &path.vertical_curvature_1pm;
    let vc: Vec<f64> = (0..n)
        .map(|i| {
            env.corner_speed_scaled(path.curvature_1pm[i], path.slope[i], kv[i], v_cap, lateral[i])
        })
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
            let drive = env.drive_accel_mps2(vi).min(ellipse(
                longitudinal[i] * env.ax_max_on(vi, sl, kv[i]),
                vi,
                kk,
                lateral[i] * env.ay_max_on(vi, sl, kv[i]),
            ));
            let a = drive - env.resistance_n(vi, sl) / m - env.g * sl;
            v[k] = v[k].min((vi * vi + 2.0 * a * ds(i)).max(0.0).sqrt());
        }
        for j in 0..n {
            let k = (start + n - j) % n;
            let i = (k + n - 1) % n;
            let (vk, sl, kk) = (v[k], path.slope[i], path.curvature_1pm[i]);
            let brake = ellipse(
                longitudinal[i] * env.ax_max_on(vk, sl, kv[i]),
                vk,
                kk,
                lateral[i] * env.ay_max_on(vk, sl, kv[i]),
            ) + env.resistance_n(vk, sl) / m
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

/// The last `x` in [lo, hi] where the decreasing `f(x)` is still ≥ 0 (bisection to 1e-9 of the
/// range; `hi` when f(hi) ≥ 0, `lo` when f(lo) < 0).
fn bisect_last(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    if f(hi) >= 0.0 {
        return hi;
    }
    let (mut a, mut b) = (lo, hi);
    while b - a > 1e-9 * (hi - lo).max(1e-12) {
        let m = 0.5 * (a + b);
        if f(m) >= 0.0 { a = m } else { b = m }
    }
    a
}

/// The speed at which drive force equals resistance on the flat (top speed), m/s.
pub fn top_speed(env: &Envelope) -> f64 {
    let mut v = 1.0;
    while v < 150.0 && env.engine_force_n(v) > env.resistance_n(v, 0.0) {
        v += 0.05;
    }
    v
}
