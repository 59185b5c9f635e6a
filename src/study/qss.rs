//! Quasi-steady-state (QSS) minimum lap time: a point mass with the car's grip envelope on a path.
//!
//! On a path sampled every `ds` (Heilmeier et al. 2019; Lenzo & Rossi 2020):
//! 1. the cornering limit v²·|κ| = a_y,max(v) with a_y,max = μ_y(F̄z)·(m·g·cos θ + ½ρ·ClA·v²)/m,
//!    μ_y from the tire layer at the mean wheel load F̄z (load sensitivity) times the road friction,
//!    solved by fixed-point iteration;
//! 2. a forward pass accelerating with what the friction ellipse leaves after the lateral demand,
//!    limited by the engine (the best gear's wheel force at each speed, launch clutch slip below the
//!    launch speed), less drag, rolling resistance and the grade;
//! 3. a backward pass braking the same way (drag and an uphill grade help);
//!
//! run twice round the loop for a flying lap; the lap time is Σ ds / v̄.
//! The path is the centreline or a minimum-curvature line (projected gradient descent on
//! Σ |p_{i−1} − 2·p_i + p_{i+1}|² with the offsets bounded by the road width less a margin).

use crate::track::Track;
use crate::vehicle::CarSpec;
use crate::vehicle::powertrain::full_torque_nm;

/// A closed path in the plane with its curvature and grade.
#[derive(Debug, Clone)]
pub struct Path2 {
    /// Arc length along the path from its start, m.
    pub s_m: Vec<f64>,
    /// Lap distance of the matching centreline point, m.
    pub track_s_m: Vec<f64>,
    pub xy_m: Vec<[f64; 2]>,
    /// Lateral offset from the centreline, m (+ left).
    pub offset_m: Vec<f64>,
    pub curvature_1pm: Vec<f64>,
    pub slope: Vec<f64>,
    pub length_m: f64,
}

/// The QSS solution on a path.
#[derive(Debug, Clone)]
pub struct QssResult {
    pub v_mps: Vec<f64>,
    /// The cornering limit alone, m/s.
    pub v_corner_mps: Vec<f64>,
    pub lap_time_s: f64,
}

fn build_path(track: &Track, n: usize, offsets: &[f64]) -> Path2 {
    let ds = track.length_m / n as f64;
    let xy: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let f = track.frame(i as f64 * ds);
            let (sp, cp) = f.heading_rad.sin_cos();
            [f.pos_m[0] - sp * offsets[i], f.pos_m[1] + cp * offsets[i]]
        })
        .collect();
    let seg = |i: usize| {
        let (a, b) = (xy[i], xy[(i + 1) % n]);
        ((b[0] - a[0]).hypot(b[1] - a[1]), (b[1] - a[1]).atan2(b[0] - a[0]))
    };
    let mut s = vec![0.0; n];
    for i in 1..n {
        s[i] = s[i - 1] + seg(i - 1).0;
    }
    let length = s[n - 1] + seg(n - 1).0;
    let curvature: Vec<f64> = (0..n)
        .map(|i| {
            let (l0, h0) = seg((i + n - 1) % n);
            let (l1, h1) = seg(i);
            crate::track::wrap_angle(h1 - h0) / (0.5 * (l0 + l1)).max(1e-6)
        })
        .collect();
    let slope = (0..n)
        .map(|i| {
            track.samples[((i as f64 * ds / track.ds_m).round() as usize) % track.samples.len()]
                .slope
        })
        .collect();
    Path2 {
        s_m: s,
        track_s_m: (0..n).map(|i| i as f64 * ds).collect(),
        xy_m: xy,
        offset_m: offsets.to_vec(),
        curvature_1pm: curvature,
        slope,
        length_m: length,
    }
}

/// The centreline sampled about every `step_m`.
pub fn centreline(track: &Track, step_m: f64) -> Path2 {
    let n = (track.length_m / step_m).round().max(8.0) as usize;
    build_path(track, n, &vec![0.0; n])
}

/// A minimum-curvature line sampled about every `step_m`, keeping `margin_m` from the road edges.
pub fn min_curvature_line(track: &Track, step_m: f64, margin_m: f64, iterations: usize) -> Path2 {
    let n = (track.length_m / step_m).round().max(8.0) as usize;
    let ds = track.length_m / n as f64;
    let frames: Vec<_> = (0..n).map(|i| track.frame(i as f64 * ds)).collect();
    let c: Vec<[f64; 2]> = frames.iter().map(|f| [f.pos_m[0], f.pos_m[1]]).collect();
    let nrm: Vec<[f64; 2]> =
        frames.iter().map(|f| [-f.heading_rad.sin(), f.heading_rad.cos()]).collect();
    let lim: Vec<f64> = frames.iter().map(|f| (f.half_width_m - margin_m).max(0.0)).collect();
    let mut d = vec![0.0f64; n];
    let p = |d: &[f64], i: usize| [c[i][0] + d[i] * nrm[i][0], c[i][1] + d[i] * nrm[i][1]];
    let alpha = 0.03;
    let mut e = vec![[0.0f64; 2]; n];
    for _ in 0..iterations {
        for i in 0..n {
            let (a, b, q) = (p(&d, (i + n - 1) % n), p(&d, i), p(&d, (i + 1) % n));
            e[i] = [a[0] - 2.0 * b[0] + q[0], a[1] - 2.0 * b[1] + q[1]];
        }
        for i in 0..n {
            let (em, ei, ep) = (e[(i + n - 1) % n], e[i], e[(i + 1) % n]);
            let g = [em[0] - 2.0 * ei[0] + ep[0], em[1] - 2.0 * ei[1] + ep[1]];
            let gn = g[0] * nrm[i][0] + g[1] * nrm[i][1];
            d[i] = (d[i] - alpha * gn).clamp(-lim[i], lim[i]);
        }
    }
    build_path(track, n, &d)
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
    fn normal_n(&self, v: f64, slope: f64) -> f64 {
        self.mass() * self.g * (1.0 + slope * slope).sqrt().recip() + self.c_down() * v * v
    }
    /// Largest lateral acceleration at speed `v`, m/s².
    pub fn ay_max(&self, v: f64, slope: f64) -> f64 {
        let n = self.normal_n(v, slope);
        self.car.tire.pacejka.peak_mu_y(n / 4.0, self.road_friction) * n / self.mass()
    }
    /// Largest longitudinal (braking) acceleration from the tires at speed `v`, m/s².
    pub fn ax_max(&self, v: f64, slope: f64) -> f64 {
        let n = self.normal_n(v, slope);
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
    /// Drag plus rolling resistance at speed `v`, N.
    pub fn resistance_n(&self, v: f64, slope: f64) -> f64 {
        0.5 * self.car.aero.air_density_kg_m3 * self.car.aero.drag_area_m2 * v * v
            + self.car.tire.rolling_resistance * self.normal_n(v, slope)
    }
    /// The cornering speed limit for curvature `k` (fixed point of v² = a_y,max(v)/|k|), m/s.
    pub fn corner_speed(&self, k: f64, slope: f64, v_cap: f64) -> f64 {
        let k = k.abs();
        if k < 1e-9 {
            return v_cap;
        }
        let mut v = v_cap;
        for _ in 0..100 {
            let next = (self.ay_max(v, slope) / k).sqrt().min(v_cap);
            if (next - v).abs() < 1e-9 {
                break;
            }
            v = next;
        }
        v
    }
}

/// Solves the QSS speed profile on `path`; `v_cap` bounds the speed (m/s).
pub fn solve(path: &Path2, env: &Envelope, v_cap: f64) -> QssResult {
    let n = path.s_m.len();
    let m = env.car.total_mass_kg();
    let ds = |i: usize| {
        if i + 1 < n { path.s_m[i + 1] - path.s_m[i] } else { path.length_m - path.s_m[n - 1] }
    };
    let vc: Vec<f64> =
        (0..n).map(|i| env.corner_speed(path.curvature_1pm[i], path.slope[i], v_cap)).collect();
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
                env.ax_max(vi, sl),
                vi,
                kk,
                env.ay_max(vi, sl),
            ));
            let a = drive - env.resistance_n(vi, sl) / m - env.g * sl;
            v[k] = v[k].min((vi * vi + 2.0 * a * ds(i)).max(0.0).sqrt());
        }
        for j in 0..n {
            let k = (start + n - j) % n;
            let i = (k + n - 1) % n;
            let (vk, sl, kk) = (v[k], path.slope[i], path.curvature_1pm[i]);
            let brake = ellipse(env.ax_max(vk, sl), vk, kk, env.ay_max(vk, sl))
                + env.resistance_n(vk, sl) / m
                + env.g * sl;
            v[i] = v[i].min((vk * vk + 2.0 * brake.max(0.0) * ds(i)).sqrt());
        }
    }
    let lap: f64 = (0..n).map(|i| ds(i) / (0.5 * (v[i] + v[(i + 1) % n])).max(0.1)).sum();
    QssResult { v_mps: v, v_corner_mps: vc, lap_time_s: lap }
}

/// The speed at which drive force equals resistance on the flat (top speed), m/s.
pub fn top_speed(env: &Envelope) -> f64 {
    let mut v = 1.0;
    while v < 150.0 && env.engine_force_n(v) > env.resistance_n(v, 0.0) {
        v += 0.05;
    }
    v
}
