//! The driven studies: skidpad, braking, acceleration, step steer, bumps, QSS and the lap.

use super::rows::{
    AccelerationRow, BrakingRow, BumpsRow, CornerLossRow, QssCentrelineRow, QssRacingLineRow,
    SkidpadRow, StepSteerRow,
};
use super::{Report, StudyKind, fit_line};
use crate::driver::{
    BaselineConfig, BaselineDriver, DriveLimits, Driver, DriverKind, LineKind, PracticeConfig,
    RacingConfig, RacingDriver, drive, practise, pure_pursuit,
};
use crate::plot::{Panel, Series, save};
use crate::sim::{Sample, Sim, SimConfig, StartState};
use crate::telemetry::CsvF64 as F;
use crate::telemetry::{CornerLoss, corner_losses, driving_metrics, is_clean};
use crate::track::path;
use crate::track::{Track, TrackPath};
use crate::vehicle::qss::{self, Envelope, QssModel, QssResult};
use crate::vehicle::{CarSpec, Controls};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const G: f64 = 9.81;

/// Throttle/brake holding `target` m/s (proportional; the car's own drag is the integral).
fn hold_speed(v: f64, target: f64) -> f64 {
    (0.8 * (target - v) + 0.15).clamp(-1.0, 1.0)
}

fn lock_rad(car: &CarSpec) -> f64 {
    car.steering.lock_deg.to_radians()
}

// ---------------------------------------------------------------- skidpad

/// One steady-state skidpad point.
#[derive(Debug, Clone, Copy)]
pub struct SkidpadPoint {
    pub speed_mps: f64,
    pub ay_mps2: f64,
    pub steer_rad: f64,
    pub body_slip_rad: f64,
    pub track_pos: f64,
    /// The tire layer's bound μ_y(F̄z)·(m·g + downforce)/m at this speed.
    pub ay_theory_mps2: f64,
}

/// Steady-state cornering at increasing speed on the skidpad's centreline circle until the car
/// can no longer hold it. Returns the steady points.
pub fn skidpad(track: Arc<Track>, car: &CarSpec, sim_cfg: &SimConfig) -> Vec<SkidpadPoint> {
    let mut sim = Sim::new(
        track.clone(),
        car,
        sim_cfg.clone(),
        StartState { speed_mps: 8.0, ..StartState::at(0.0) },
    );
    let env = Envelope::new(car, track.spec.surfaces.road.friction, sim_cfg.gravity_mps2);
    let mut out = Vec::new();
    let mut target = 8.0;
    loop {
        let (mut n, mut acc) = (0.0, [0.0f64; 5]);
        let mut lost = false;
        for k in 0..120 {
            let smp = sim.sample();
            let steer = pure_pursuit(&sim, 12.0, car.body.wheelbase_m, lock_rad(car));
            sim.step(Controls::new(hold_speed(smp.speed_mps, target), steer));
            let s = sim.sample();
            if s.track_pos.abs() > 0.8 {
                lost = true;
                break;
            }
            if k >= 80 {
                n += 1.0;
                acc[0] += s.speed_mps;
                acc[1] += s.ay_mps2;
                acc[2] += s.steer_rad;
                acc[3] += s.vy_mps.atan2(s.vx_mps);
                acc[4] += s.track_pos;
            }
        }
        if lost || n == 0.0 {
            break;
        }
        let v = acc[0] / n;
        if (v - target).abs() > 1.0 {
            break; // cannot hold the speed any more
        }
        out.push(SkidpadPoint {
            speed_mps: v,
            ay_mps2: acc[1] / n,
            steer_rad: acc[2] / n,
            body_slip_rad: acc[3] / n,
            track_pos: acc[4] / n,
            ay_theory_mps2: env.ay_max(v, 0.0),
        });
        target += 2.0;
        if target > 90.0 {
            break;
        }
    }
    out
}

fn skidpad_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let pts = skidpad(track.clone(), car, sim_cfg);
    anyhow::ensure!(pts.len() >= 3, "skidpad: the car could not hold the circle at low speed");
    let mut rep = Report::new(out, &format!("Skidpad: {} on {}", car.name, track.name))?;
    let radius = 1.0 / track.samples[0].curvature_1pm.abs();
    let max = pts.iter().copied().fold(pts[0], |a, p| if p.ay_mps2 > a.ay_mps2 { p } else { a });
    let low: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.ay_mps2 < 0.5 * max.ay_mps2)
        .map(|p| (p.ay_mps2, p.steer_rad))
        .collect();
    let (a, k) = if low.len() >= 2 { fit_line(&low) } else { (f64::NAN, f64::NAN) };
    let rows: Vec<SkidpadRow> = pts
        .iter()
        .map(|p| SkidpadRow {
            speed_mps: F(p.speed_mps),
            ay_mps2: F(p.ay_mps2),
            steer_rad: F(p.steer_rad),
            body_slip_rad: F(p.body_slip_rad),
            track_pos: F(p.track_pos),
            ay_theory_mps2: F(p.ay_theory_mps2),
        })
        .collect();
    rep.csv("skidpad.csv", &rows)?;
    let panels = [
        Panel::new("Lateral acceleration", "speed (m/s)", "ay (m/s²)")
            .with(Series::line(
                "measured",
                0,
                pts.iter().map(|p| (p.speed_mps, p.ay_mps2)).collect(),
            ))
            .with(Series::line(
                "tire-layer bound μy·(mg + downforce)/m",
                1,
                pts.iter().map(|p| (p.speed_mps, p.ay_theory_mps2)).collect(),
            )),
        Panel::new(
            "Steer angle against lateral acceleration",
            "ay (m/s²)",
            "road-wheel angle (deg)",
        )
        .with(Series::points(
            "measured",
            0,
            pts.iter().map(|p| (p.ay_mps2, p.steer_rad.to_degrees())).collect(),
        ))
        .with(Series::line(
            "Ackermann L/R",
            6,
            vec![
                (0.0, (car.body.wheelbase_m / radius).to_degrees()),
                (max.ay_mps2, (car.body.wheelbase_m / radius).to_degrees()),
            ],
        )),
        Panel::new("Body slip angle", "ay (m/s²)", "β (deg)").with(Series::points(
            "",
            2,
            pts.iter().map(|p| (p.ay_mps2, p.body_slip_rad.to_degrees())).collect(),
        )),
    ];
    save(&out.join("skidpad.png"), 1500, 480, 1, 3, &panels)?;
    rep.line(format!("Circle of radius {radius:.0} m, speed raised by 2 m/s every 6 s, averages over the last 2 s of each step."));
    rep.line("");
    rep.table(
        &["quantity", "value"],
        &[
            vec![
                "maximum steady lateral acceleration".into(),
                format!(
                    "{:.2} m/s² ({:.2} g) at {:.1} m/s",
                    max.ay_mps2,
                    max.ay_mps2 / G,
                    max.speed_mps
                ),
            ],
            vec![
                "tire-layer bound at that speed".into(),
                format!(
                    "{:.2} m/s² ({:.0} % reached)",
                    max.ay_theory_mps2,
                    100.0 * max.ay_mps2 / max.ay_theory_mps2
                ),
            ],
            vec![
                "understeer gradient (fit below half the maximum)".into(),
                format!("{:.2} deg/g", k.to_degrees() * G),
            ],
            vec![
                "steer intercept (Ackermann L/R)".into(),
                format!(
                    "{:.2} deg ({:.2} deg)",
                    a.to_degrees(),
                    (car.body.wheelbase_m / radius).to_degrees()
                ),
            ],
        ],
    );
    rep.line("The measured maximum stays below the bound because lateral load transfer loads the outer tires into their falling friction coefficient (load sensitivity) and the steady state is held just short of the peak.");
    Ok(rep.finish()?)
}

// ---------------------------------------------------------------- braking

/// A straight-line stop.
#[derive(Debug, Clone)]
pub struct Stop {
    pub from_mps: f64,
    pub abs: bool,
    pub distance_m: f64,
    pub peak_decel_mps2: f64,
    pub lock_events: u32,
    pub trace: Vec<Sample>,
}

/// Full braking from `v0` on the first straight of `track` (a dragstrip).
pub fn stop(track: Arc<Track>, car: &CarSpec, sim_cfg: &SimConfig, v0: f64, abs: bool) -> Stop {
    let mut spec = car.clone();
    spec.brakes.abs = abs;
    let mut sim = Sim::new(
        track,
        &spec,
        sim_cfg.clone(),
        StartState { speed_mps: v0, ..StartState::at(50.0) },
    );
    let mut locked = [false; 4];
    let mut events = 0;
    let mut peak = 0.0f64;
    let mut trace: Vec<Sample> = Vec::new();
    for _ in 0..2000 {
        let steer = pure_pursuit(&sim, 15.0, spec.body.wheelbase_m, lock_rad(&spec));
        sim.step(Controls::new(-1.0, steer));
        let s = sim.sample();
        // peak of the deceleration averaged over 0.25 s (5 control steps)
        if trace.len() >= 4 {
            let n = trace.len();
            let avg = (trace[n - 4..].iter().map(|t| -t.ax_mps2).sum::<f64>() - s.ax_mps2) / 5.0;
            peak = peak.max(avg);
        }
        for w in 0..4 {
            let l = s.speed_mps > 3.0 && s.wheel_radps[w].abs() < 0.5;
            if l && !locked[w] {
                events += 1;
            }
            locked[w] = l;
        }
        trace.push(s);
        if s.speed_mps < 0.1 {
            break;
        }
    }
    Stop {
        from_mps: v0,
        abs,
        distance_m: sim.odometer.distance_m,
        peak_decel_mps2: peak,
        lock_events: events,
        trace,
    }
}

fn braking_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let mut rep = Report::new(out, &format!("Straight-line braking: {}", car.name))?;
    let env = Envelope::new(car, track.spec.surfaces.road.friction, sim_cfg.gravity_mps2);
    let mut rows = Vec::new();
    let mut table = Vec::new();
    let mut panel =
        Panel::new("Deceleration during the stop", "speed (km/h)", "deceleration (m/s²)");
    for (c, (kmh, abs)) in
        [(100.0, false), (100.0, true), (200.0, false), (200.0, true)].into_iter().enumerate()
    {
        let st = stop(track.clone(), car, sim_cfg, kmh / 3.6, abs);
        for s in &st.trace {
            rows.push(BrakingRow {
                from_kmh: F(kmh),
                abs: abs as u8,
                time_s: F(s.time_s),
                distance_m: F(s.distance_m),
                speed_mps: F(s.speed_mps),
                ax_mps2: F(s.ax_mps2),
                wheel_fl_radps: F(s.wheel_radps[0]),
                wheel_rl_radps: F(s.wheel_radps[2]),
            });
        }
        panel.series.push(Series::line(
            format!("{kmh:.0}–0 km/h, ABS {}", if abs { "on" } else { "off" }),
            c,
            st.trace.iter().map(|s| (s.speed_mps * 3.6, -s.ax_mps2)).collect(),
        ));
        let bound = env.ax_max(kmh / 3.6, 0.0);
        table.push(vec![
            format!("{kmh:.0}–0 km/h"),
            if abs { "on" } else { "off" }.into(),
            format!("{:.1} m", st.distance_m),
            format!("{:.1} m/s² ({:.2} g)", st.peak_decel_mps2, st.peak_decel_mps2 / G),
            format!("{:.1} m/s²", bound),
            format!("{}", st.lock_events),
        ]);
    }
    rep.csv("braking.csv", &rows)?;
    save(&out.join("braking.png"), 1000, 600, 1, 1, &[panel])?;
    rep.line(format!(
        "Full pedal from the speed to rest on {}, ABS (slip target {}) off and on.",
        track.name, car.brakes.abs_slip
    ));
    rep.line("");
    rep.table(
        &[
            "stop",
            "ABS",
            "distance",
            "peak deceleration (0.25 s average)",
            "tire-layer bound at the start speed μx·(mg + downforce)/m",
            "wheel-lock events",
        ],
        &table,
    );
    Ok(rep.finish()?)
}

// ---------------------------------------------------------------- acceleration

/// A standing-start run.
#[derive(Debug, Clone)]
pub struct Launch {
    pub tc: bool,
    pub t_100_s: Option<f64>,
    pub t_200_s: Option<f64>,
    pub top_speed_mps: f64,
    /// (time s, new gear, speed m/s)
    pub shifts: Vec<(f64, usize, f64)>,
    pub trace: Vec<Sample>,
}

/// Full throttle from rest along the first straight of `track` (a dragstrip).
pub fn launch(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    tc: bool,
    straight_m: f64,
) -> Launch {
    let mut spec = car.clone();
    spec.traction_control.enabled = tc;
    let mut sim = Sim::new(track, &spec, sim_cfg.clone(), StartState::at(0.0));
    let mut r = Launch {
        tc,
        t_100_s: None,
        t_200_s: None,
        top_speed_mps: 0.0,
        shifts: Vec::new(),
        trace: Vec::new(),
    };
    let mut gear = 1;
    while sim.odometer.distance_m < straight_m && sim.time_s < 120.0 {
        let steer = pure_pursuit(&sim, 15.0, spec.body.wheelbase_m, lock_rad(&spec));
        sim.step(Controls::new(1.0, steer));
        let s = sim.sample();
        if r.t_100_s.is_none() && s.speed_mps >= 100.0 / 3.6 {
            r.t_100_s = Some(s.time_s);
        }
        if r.t_200_s.is_none() && s.speed_mps >= 200.0 / 3.6 {
            r.t_200_s = Some(s.time_s);
        }
        if s.gear != gear {
            r.shifts.push((s.time_s, s.gear, s.speed_mps));
            gear = s.gear;
        }
        r.top_speed_mps = r.top_speed_mps.max(s.speed_mps);
        r.trace.push(s);
    }
    r
}

fn acceleration_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let straight = track.segments[0].length_m;
    let mut rep = Report::new(out, &format!("Acceleration: {}", car.name))?;
    let env = Envelope::new(car, track.spec.surfaces.road.friction, sim_cfg.gravity_mps2);
    let mut rows = Vec::new();
    let mut table = Vec::new();
    let mut speed = Panel::new("Speed from a standing start", "time (s)", "speed (km/h)");
    let mut gears = Panel::new("Gear", "time (s)", "gear");
    let fmt =
        |t: Option<f64>| t.map(|t| format!("{t:.2} s")).unwrap_or_else(|| "not reached".into());
    for (c, tc) in [false, true].into_iter().enumerate() {
        let l = launch(track.clone(), car, sim_cfg, tc, straight - 50.0);
        for s in &l.trace {
            rows.push(AccelerationRow {
                tc: tc as u8,
                time_s: F(s.time_s),
                distance_m: F(s.distance_m),
                speed_mps: F(s.speed_mps),
                gear: s.gear,
                rpm: F(s.rpm),
                wheel_rl_radps: F(s.wheel_radps[2]),
            });
        }
        let name = if tc { "traction control on" } else { "traction control off" };
        speed.series.push(Series::line(
            name,
            c,
            l.trace.iter().map(|s| (s.time_s, s.speed_mps * 3.6)).collect(),
        ));
        gears.series.push(Series::line(
            name,
            c,
            l.trace.iter().map(|s| (s.time_s, s.gear as f64)).collect(),
        ));
        let shifts: Vec<String> = l
            .shifts
            .iter()
            .map(|(t, g, v)| format!("{g} at {t:.2} s/{:.0} km/h", v * 3.6))
            .collect();
        table.push(vec![
            name.into(),
            fmt(l.t_100_s),
            fmt(l.t_200_s),
            format!("{:.1} km/h", l.top_speed_mps * 3.6),
            shifts.join(", "),
        ]);
    }
    rep.csv("acceleration.csv", &rows)?;
    save(&out.join("acceleration.png"), 1400, 500, 1, 2, &[speed, gears])?;
    rep.line(format!(
        "Full throttle from rest over {:.0} m of straight on {}.",
        straight - 50.0,
        track.name
    ));
    rep.line("");
    rep.table(
        &[
            "run",
            "0–100 km/h",
            "0–200 km/h",
            "top speed in the distance",
            "up-shifts (gear at time/speed)",
        ],
        &table,
    );
    let vmax = qss::top_speed(&env);
    rep.line(format!("Top speed where the best gear's wheel force equals drag and rolling resistance: {:.1} km/h (the rev limit in top gear is {:.1} km/h).", vmax * 3.6, car.engine.rev_limit_rpm * std::f64::consts::TAU / 60.0 / (car.gearbox.ratios.last().unwrap() * car.gearbox.final_drive) * car.tire.radius_m * 3.6));
    rep.line("");
    rep.line("Published figures for the real car (the TORCS model differs: 336 kW at 8000 rpm against the real 313 kW at 11,500 rpm):");
    rep.line("- 0–100 km/h in 2.5 s, 313 kW in 1993, minimum weight 1,060 kg (drives.today, \"1993 Alfa Romeo 155 V6 Ti DTM\").");
    rep.line("- 420 hp at 11,800 rpm, 1,040 kg, 33 % / 67 % front/rear torque split (kessel.ch, Alfa Romeo 155 V6 TI).");
    Ok(rep.finish()?)
}

// ---------------------------------------------------------------- step steer

/// Yaw-rate response to a steering step at constant speed.
#[derive(Debug, Clone)]
pub struct StepResponse {
    /// (time after the step s, yaw rate rad/s, lateral acceleration m/s²)
    pub trace: Vec<(f64, f64, f64)>,
    pub yaw_rate_ss: f64,
    pub ay_ss: f64,
    pub rise_time_s: f64,
    pub overshoot: f64,
    pub peak_time_s: f64,
}

/// A step of `steer_deg` road-wheel angle at `speed_mps` on the first straight of `track`.
pub fn step_steer(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    speed_mps: f64,
    steer_deg: f64,
) -> StepResponse {
    // control every physics step for a fine time base
    let fine = SimConfig { substeps: 1, ..sim_cfg.clone() };
    let dt = fine.physics_dt_s;
    let mut sim = Sim::new(track, car, fine, StartState { speed_mps, ..StartState::at(100.0) });
    let u = steer_deg / car.steering.lock_deg;
    let before = (1.0 / dt) as usize;
    // 2.5 s after the step: long enough to settle, short enough to stay on a 40 m wide road
    let after = (2.5 / dt) as usize;
    let mut trace = Vec::with_capacity(after);
    let mut vel_hist: Vec<[f64; 3]> = Vec::new();
    for k in 0..before + after {
        let v = sim.sample().speed_mps;
        let steer = if k < before { 0.0 } else { u };
        sim.step(Controls::new(hold_speed(v, speed_mps), steer));
        let body = &sim.world.bodies[sim.car.chassis];
        let up = body.rotation() * rapier3d::math::Vector::Z;
        let r = body.angvel().dot(up) as f64;
        let (vw, _) = sim.car.velocity(&sim.world);
        vel_hist.push(vw);
        if k >= before {
            // lateral acceleration over 10 ms, in the body frame
            let w = 5;
            let n = vel_hist.len();
            let ay = if n > 2 * w {
                let (a, b) = (vel_hist[n - 1 - 2 * w], vel_hist[n - 1]);
                let left = body.rotation() * rapier3d::math::Vector::Y;
                ((b[0] - a[0]) * left.x as f64
                    + (b[1] - a[1]) * left.y as f64
                    + (b[2] - a[2]) * left.z as f64)
                    / (2 * w) as f64
                    / dt
            } else {
                0.0
            };
            trace.push(((k - before) as f64 * dt, r, ay));
        }
    }
    let tail = &trace[trace.len() - (0.5 / dt) as usize..];
    let yaw_ss = tail.iter().map(|p| p.1).sum::<f64>() / tail.len() as f64;
    let ay_ss = tail.iter().map(|p| p.2).sum::<f64>() / tail.len() as f64;
    let t10 = trace.iter().find(|p| p.1 >= 0.1 * yaw_ss).map(|p| p.0).unwrap_or(f64::NAN);
    let t90 = trace.iter().find(|p| p.1 >= 0.9 * yaw_ss).map(|p| p.0).unwrap_or(f64::NAN);
    let peak =
        trace.iter().copied().fold((0.0, f64::MIN), |m, p| if p.1 > m.1 { (p.0, p.1) } else { m });
    StepResponse {
        yaw_rate_ss: yaw_ss,
        ay_ss,
        rise_time_s: t90 - t10,
        overshoot: (peak.1 - yaw_ss) / yaw_ss,
        peak_time_s: peak.0,
        trace,
    }
}

fn step_steer_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let (v, deg) = (100.0 / 3.6, 1.0);
    let r = step_steer(track.clone(), car, sim_cfg, v, deg);
    let mut rep = Report::new(out, &format!("Step steer at 100 km/h: {}", car.name))?;
    rep.csv(
        "step_steer.csv",
        &r.trace
            .iter()
            .map(|p| StepSteerRow { time_s: F(p.0), yaw_rate_radps: F(p.1), ay_mps2: F(p.2) })
            .collect::<Vec<_>>(),
    )?;
    let panels = [
        Panel::new("Yaw rate after the step", "time after the step (s)", "yaw rate (deg/s)")
            .with(Series::line("", 0, r.trace.iter().map(|p| (p.0, p.1.to_degrees())).collect())),
        Panel::new("Lateral acceleration after the step", "time after the step (s)", "ay (m/s²)")
            .with(Series::line("", 1, r.trace.iter().map(|p| (p.0, p.2)).collect())),
    ];
    save(&out.join("step_steer.png"), 1400, 500, 1, 2, &panels)?;
    rep.line(format!("A {deg}° road-wheel step at {:.0} km/h held by a speed controller; physics and control at {} s.", v * 3.6, sim_cfg.physics_dt_s));
    rep.line("");
    let neutral = v / (car.body.wheelbase_m / deg.to_radians());
    rep.table(
        &["quantity", "value"],
        &[
            vec![
                "steady yaw rate".into(),
                format!(
                    "{:.2} deg/s (neutral steer: {:.2} deg/s)",
                    r.yaw_rate_ss.to_degrees(),
                    neutral.to_degrees()
                ),
            ],
            vec!["steady lateral acceleration".into(), format!("{:.2} m/s²", r.ay_ss)],
            vec!["yaw-rate rise time (10–90 %)".into(), format!("{:.3} s", r.rise_time_s)],
            vec![
                "yaw-rate overshoot".into(),
                format!("{:.1} % at {:.3} s", 100.0 * r.overshoot, r.peak_time_s),
            ],
        ],
    );
    Ok(rep.finish()?)
}

// ---------------------------------------------------------------- bumps

/// Loads over a section at constant speed.
#[derive(Debug, Clone)]
pub struct SectionPass {
    pub trace: Vec<Sample>,
    /// Per wheel: mean and standard deviation of the load, N; share of samples with no load.
    pub mean_n: [f64; 4],
    pub std_n: [f64; 4],
    pub airborne: [f64; 4],
    /// Σ μy(Fz)·Fz over the wheels, averaged over the section, divided by the same at each wheel's
    /// mean load: the lateral grip left by the load variation (concave μ·Fz loses grip).
    pub grip_ratio: f64,
    pub section_time_s: f64,
}

/// The bumpy section of a track: from the first to the last segment with bumps.
pub fn bumpy_section(track: &Track) -> Option<(f64, f64)> {
    let segs: Vec<_> = track.segments.iter().filter(|s| !s.bumps.waves.is_empty()).collect();
    Some((segs.first()?.s_start_m, segs.last().map(|s| s.s_start_m + s.length_m)?))
}

/// Drives through `[s0, s1]` at constant `speed` with the baseline driver's steering.
pub fn section_pass(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    s0: f64,
    s1: f64,
    speed: f64,
) -> SectionPass {
    let base = BaselineConfig::default();
    let mut sim = Sim::new(
        track,
        car,
        sim_cfg.clone(),
        StartState { speed_mps: speed, ..StartState::at(s0 - 150.0) },
    );
    let mut trace = Vec::new();
    let mut t_in = None;
    for _ in 0..20_000 {
        let v = sim.sample().speed_mps;
        let steer = pure_pursuit(
            &sim,
            (base.lookahead_s * v).max(base.min_lookahead_m),
            car.body.wheelbase_m,
            lock_rad(car),
        );
        sim.step(Controls::new(hold_speed(v, speed), steer));
        let s = sim.sample();
        let d = sim.track.delta_s(s0, s.s_m);
        if d >= 0.0 && sim.track.delta_s(s.s_m, s1) > 0.0 {
            t_in.get_or_insert(s.time_s);
            trace.push(s);
        } else if !trace.is_empty() {
            break;
        }
    }
    let n = trace.len().max(1) as f64;
    let mut mean = [0.0; 4];
    let mut std = [0.0; 4];
    let mut air = [0.0; 4];
    for w in 0..4 {
        mean[w] = trace.iter().map(|s| s.wheel_load_n[w]).sum::<f64>() / n;
        std[w] =
            (trace.iter().map(|s| (s.wheel_load_n[w] - mean[w]).powi(2)).sum::<f64>() / n).sqrt();
        air[w] = trace.iter().filter(|s| s.wheel_load_n[w] <= 0.0).count() as f64 / n;
    }
    let t = &car.tire.pacejka;
    let mu = 1.0;
    let grip = |f: f64| if f > 0.0 { t.peak_mu_y(f, mu) * f } else { 0.0 };
    let actual =
        trace.iter().map(|s| s.wheel_load_n.iter().map(|&f| grip(f)).sum::<f64>()).sum::<f64>() / n;
    let steady: f64 = mean.iter().map(|&f| grip(f)).sum();
    let time = trace.last().map(|s| s.time_s).unwrap_or(0.0) - t_in.unwrap_or(0.0);
    SectionPass {
        trace,
        mean_n: mean,
        std_n: std,
        airborne: air,
        grip_ratio: actual / steady.max(1e-9),
        section_time_s: time,
    }
}

fn bumps_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let (s0, s1) = bumpy_section(&track).context("bumps: the track has no bumpy segment")?;
    let driver = BaselineDriver::new(&track, car, BaselineConfig::default(), sim_cfg.gravity_mps2);
    let n = track.samples.len();
    let i0 = (s0 / track.ds_m) as usize;
    let i1 = (s1 / track.ds_m) as usize;
    let vmin = (i0..i1.max(i0 + 1)).map(|i| driver.profile_mps[i % n]).fold(f64::MAX, f64::min);
    let speed = 0.9 * vmin;
    let mut smooth_spec = track.spec.clone();
    for seg in &mut smooth_spec.segments {
        seg.bumps = None;
    }
    let smooth = Arc::new(Track::build(smooth_spec, &track.file)?);
    let bumpy = section_pass(track.clone(), car, sim_cfg, s0, s1, speed);
    let flat = section_pass(smooth, car, sim_cfg, s0, s1, speed);
    let mut rep = Report::new(
        out,
        &format!("Bumps: {} through the bumpy section of {}", car.name, track.name),
    )?;
    let row = |bumpy: u8, s: &Sample| BumpsRow {
        bumpy,
        s_m: F(s.s_m),
        load_fl_n: F(s.wheel_load_n[0]),
        load_fr_n: F(s.wheel_load_n[1]),
        load_rl_n: F(s.wheel_load_n[2]),
        load_rr_n: F(s.wheel_load_n[3]),
        track_pos: F(s.track_pos),
    };
    let rows: Vec<BumpsRow> =
        bumpy.trace.iter().map(|s| row(1, s)).chain(flat.trace.iter().map(|s| row(0, s))).collect();
    rep.csv("bumps.csv", &rows)?;
    let panel = |w: usize, name: &str| {
        Panel::new(format!("{name} wheel load"), "lap distance (m)", "Fz (N)")
            .with(Series::line(
                "bumpy",
                1,
                bumpy.trace.iter().map(|s| (s.s_m, s.wheel_load_n[w])).collect(),
            ))
            .with(Series::line(
                "smooth",
                0,
                flat.trace.iter().map(|s| (s.s_m, s.wheel_load_n[w])).collect(),
            ))
    };
    save(
        &out.join("bumps.png"),
        1400,
        800,
        2,
        2,
        &[
            panel(0, "Front-left"),
            panel(1, "Front-right"),
            panel(2, "Rear-left"),
            panel(3, "Rear-right"),
        ],
    )?;
    rep.line(format!("Section {s0:.0}–{s1:.0} m at a constant {:.1} m/s (0.9 × the baseline profile's lowest speed there), steered by pure pursuit; the same pass with the bumps removed.", speed));
    rep.line("");
    let wheel = |p: &SectionPass| {
        (0..4)
            .map(|w| {
                format!("{:.0} ± {:.0} ({:.0} %)", p.mean_n[w], p.std_n[w], 100.0 * p.airborne[w])
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    rep.table(
        &[
            "pass",
            "load FL; FR; RL; RR: mean ± std N (share unloaded)",
            "lateral grip left by the load variation",
            "section time",
        ],
        &[
            vec![
                "bumpy".into(),
                wheel(&bumpy),
                format!("{:.1} %", 100.0 * bumpy.grip_ratio),
                format!("{:.2} s", bumpy.section_time_s),
            ],
            vec![
                "smooth".into(),
                wheel(&flat),
                format!("{:.1} %", 100.0 * flat.grip_ratio),
                format!("{:.2} s", flat.section_time_s),
            ],
        ],
    );
    rep.line(format!(
        "Grip cost of the bumps: {:.1} % of the tires' lateral force potential (load sensitivity makes μ·Fz concave, so a fluctuating load gives less on average).",
        100.0 * (flat.grip_ratio - bumpy.grip_ratio)
    ));
    Ok(rep.finish()?)
}

// ---------------------------------------------------------------- QSS and lap

/// The QSS study's two laps: on the centreline and on the minimum-curvature line (kept a body
/// half-width plus 0.3 m inside the edges), each path with its speed profile.
pub struct QssLaps {
    pub centreline: TrackPath,
    pub centreline_lap: QssResult,
    pub line: TrackPath,
    pub line_lap: QssResult,
    /// The line's lap with [`QssModel::AxleLoads`]: load transfer and rotating inertia.
    pub line_lap_axle_loads: QssResult,
}

impl QssLaps {
    /// The line's QSS lap as (lap distance, time) pairs: the reference of the time lost per corner.
    pub fn line_trace(&self, track: &Track) -> Vec<(f64, f64)> {
        qss::lap_trace(&self.line, &self.line_lap, track.length_m)
    }
}

/// Solves both QSS laps of `car` on `track` (gravity `g`, m/s²).
pub fn qss_laps(track: &Track, car: &CarSpec, g: f64) -> QssLaps {
    let env = Envelope::new(car, track.spec.surfaces.road.friction, g);
    let vcap = qss::top_speed(&env);
    let margin = 0.5 * car.body.size_m[1] + 0.3;
    let centreline = path::centreline(track, 2.5);
    let line = path::min_curvature_line(track, 5.0, margin, 20_000);
    let centreline_lap = qss::solve(&centreline, &env, vcap);
    let line_lap = qss::solve(&line, &env, vcap);
    let axle_loads = Envelope { model: QssModel::AxleLoads, ..env };
    let line_lap_axle_loads = qss::solve(&line, &axle_loads, vcap);
    QssLaps { centreline, centreline_lap, line, line_lap, line_lap_axle_loads }
}

fn qss_report(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    out: &Path,
    laps: &[FlyingLap],
) -> Result<PathBuf> {
    let env = Envelope::new(car, track.spec.surfaces.road.friction, sim_cfg.gravity_mps2);
    let vcap = qss::top_speed(&env);
    let QssLaps {
        centreline: cl,
        centreline_lap: a,
        line: rl,
        line_lap: b,
        line_lap_axle_loads: c,
    } = qss_laps(&track, car, sim_cfg.gravity_mps2);
    let title = if !laps.is_empty() {
        "Classical drivers' laps against the QSS limit"
    } else {
        "Quasi-steady-state lap time"
    };
    let mut rep = Report::new(out, &format!("{title}: {} on {}", car.name, track.name))?;
    let centreline: Vec<QssCentrelineRow> = (0..cl.s_m.len())
        .map(|i| QssCentrelineRow {
            s_m: F(cl.s_m[i]),
            x_m: F(cl.xy_m[i][0]),
            y_m: F(cl.xy_m[i][1]),
            curvature_1pm: F(cl.curvature_1pm[i]),
            v_mps: F(a.v_mps[i]),
            v_corner_mps: F(a.v_corner_mps[i]),
        })
        .collect();
    rep.csv("qss_centreline.csv", &centreline)?;
    let line: Vec<QssRacingLineRow> = (0..rl.s_m.len())
        .map(|i| QssRacingLineRow {
            s_m: F(rl.s_m[i]),
            track_s_m: F(rl.track_s_m[i]),
            offset_m: F(rl.offset_m[i]),
            x_m: F(rl.xy_m[i][0]),
            y_m: F(rl.xy_m[i][1]),
            curvature_1pm: F(rl.curvature_1pm[i]),
            v_mps: F(b.v_mps[i]),
            v_corner_mps: F(b.v_corner_mps[i]),
        })
        .collect();
    rep.csv("qss_racing_line.csv", &line)?;
    let mut speed = Panel::new("QSS speed profile", "lap distance (m)", "speed (km/h)")
        .with(Series::line(
            format!("centreline {:.2} s", a.lap_time_s),
            0,
            (0..cl.s_m.len()).map(|i| (cl.track_s_m[i], a.v_mps[i] * 3.6)).collect(),
        ))
        .with(Series::line(
            format!("min-curvature line {:.2} s", b.lap_time_s),
            1,
            (0..rl.s_m.len()).map(|i| (rl.track_s_m[i], b.v_mps[i] * 3.6)).collect(),
        ));
    let mut rows = vec![
        vec![
            "QSS on the centreline (flying lap)".into(),
            format!("{:.2} s", a.lap_time_s),
            format!("{:.1} m", cl.length_m),
        ],
        vec![
            "QSS on the minimum-curvature line (flying lap)".into(),
            format!("{:.2} s", b.lap_time_s),
            format!("{:.1} m", rl.length_m),
        ],
        vec![
            "QSS with load transfer and rotating inertia, on the line (flying lap)".into(),
            format!("{:.2} s", c.lap_time_s),
            format!("{:.1} m", rl.length_m),
        ],
    ];
    // the racing driver's own line, when it is not the minimum-curvature one
    let racing = RacingConfig::default();
    if racing.line == LineKind::MinTime {
        let dl = RacingDriver::plan_line(&track, car, &racing, sim_cfg.gravity_mps2);
        let d = qss::solve(&dl, &env, vcap);
        rows.push(vec![
            format!(
                "QSS on the racing driver's line (least QSS lap time at its margins {:.2} / {:.2}), at full grip (flying lap)",
                racing.grip_fraction, racing.longitudinal_grip_fraction
            ),
            format!("{:.2} s", d.lap_time_s),
            format!("{:.1} m", dl.length_m),
        ]);
        speed.series.push(Series::line(
            format!("min-time line {:.2} s", d.lap_time_s),
            5,
            (0..dl.s_m.len()).map(|i| (dl.track_s_m[i], d.v_mps[i] * 3.6)).collect(),
        ));
    }
    for (k, lap) in laps.iter().enumerate() {
        let t = lap.lap_time_s;
        speed.series.push(Series::line(
            format!("{} driver {t:.2} s", lap.name),
            2 + k,
            lap.trace.iter().map(|s| (s.s_m, s.speed_mps * 3.6)).collect(),
        ));
        rows.push(vec![
            format!("{} driver, second (flying) lap", lap.name),
            format!(
                "{t:.2} s ({:.3} × the centreline limit, {:.3} × the line's, {:.3} × the line's with load transfer; {})",
                t / a.lap_time_s,
                t / b.lap_time_s,
                t / c.lap_time_s,
                if lap.clean { "clean" } else { "not clean" }
            ),
            lap.path.into(),
        ]);
    }
    let mut map = Panel::new("Minimum-curvature line", "x (m)", "y (m)");
    map.equal_aspect = true;
    for side in [-1.0, 1.0] {
        map.series.push(Series::line(
            "",
            6,
            (0..track.samples.len())
                .step_by(4)
                .map(|i| track.samples[i])
                .map(|s| {
                    (
                        s.pos_m[0] - side * s.half_width_m * s.heading_rad.sin(),
                        s.pos_m[1] + side * s.half_width_m * s.heading_rad.cos(),
                    )
                })
                .collect(),
        ));
    }
    map.series.push(Series::line("racing line", 1, rl.xy_m.iter().map(|p| (p[0], p[1])).collect()));
    save(&out.join("qss.png"), 1600, 600, 1, 2, &[speed, map])?;
    rep.line(format!(
        "Point mass of {:.0} kg, the tire layer's peak μ at the mean wheel load (road friction {}), the load a crest takes (v² times the road's vertical curvature), downforce {:.2}·v² N, drag {:.2}·v² N, the engine's best gear, top speed {:.1} km/h; forward and backward passes on the friction ellipse (Heilmeier et al. 2019; Lenzo & Rossi 2020).",
        car.total_mass_kg(),
        track.spec.surfaces.road.friction,
        env.c_down(),
        0.5 * car.aero.air_density_kg_m3 * car.aero.drag_area_m2,
        vcap * 3.6
    ));
    rep.line("");
    rep.table(&["lap", "time", "path length"], &rows);
    if !laps.is_empty() {
        let road = track.spec.surfaces.road.friction;
        let rows: Vec<Vec<String>> = laps
            .iter()
            .map(|l| {
                let m = driving_metrics(&l.trace, car, road, sim_cfg.gravity_mps2);
                vec![
                    l.name.clone(),
                    format!("{:.0} %", 100.0 * m.full_throttle_share),
                    format!("{:.0} %", 100.0 * m.braking_share),
                    format!(
                        "{:.1} m/s² ({:.2} of the bound)",
                        m.peak_braking_mps2, m.peak_braking_of_bound
                    ),
                    format!("{:.1} m/s²", m.mean_braking_mps2),
                    format!("{:.0} %", 100.0 * m.at_limit_share),
                    format!("{:.1} m/s²", m.peak_lateral_mps2),
                    format!("{:.2} s / {:.2} s", m.wheel_lock_s, m.wheel_spin_s),
                ]
            })
            .collect();
        rep.line("How each flying lap was driven (the bounds: the tire layer's peak friction at that speed, as in the QSS model):");
        rep.line("");
        rep.table(
            &[
                "driver",
                "full throttle",
                "braking",
                "peak braking",
                "mean braking",
                "≥ 80 % of the friction ellipse",
                "peak lateral",
                "wheel locked / spinning",
            ],
            &rows,
        );
        // time lost per corner against the QSS lap on the line
        let reference = qss::lap_trace(&rl, &b, track.length_m);
        let losses: Vec<Vec<CornerLoss>> = laps
            .iter()
            .map(|l| corner_losses(&l.trace, track.length_m, &track, &reference))
            .collect();
        let csv: Vec<CornerLossRow> = laps
            .iter()
            .zip(&losses)
            .flat_map(|(l, ls)| {
                ls.iter().map(|c| CornerLossRow {
                    driver: l.name.clone(),
                    corner: c.corner.clone(),
                    start_m: F(c.start_m),
                    end_m: F(c.end_m),
                    time_s: F(c.time_s),
                    qss_s: F(c.reference_s),
                    loss_s: F(c.loss_s),
                })
            })
            .collect();
        rep.csv("corner_losses.csv", &csv)?;
        let mut header = vec!["corner (sector from mid-straight to mid-straight)", "QSS line"];
        header.extend(laps.iter().map(|l| l.name.as_str()));
        let mut rows: Vec<Vec<String>> = (0..losses[0].len())
            .map(|k| {
                let c = &losses[0][k];
                let mut row = vec![
                    format!("{} ({:.0}–{:.0} m)", c.corner, c.start_m, c.end_m),
                    format!("{:.2} s", c.reference_s),
                ];
                row.extend(losses.iter().map(|ls| format!("{:+.2} s", ls[k].loss_s)));
                row
            })
            .collect();
        let mut total = vec!["whole lap".to_string(), format!("{:.2} s", b.lap_time_s)];
        total.extend(
            losses.iter().map(|ls| format!("{:+.2} s", ls.iter().map(|c| c.loss_s).sum::<f64>())),
        );
        rows.push(total);
        rep.line("");
        rep.line("Time lost per corner against the QSS lap on the minimum-curvature line (each sector runs from the middle of the straight before the corner to the middle of the one after it, so it holds the braking zone and the exit):");
        rep.line("");
        let header: Vec<&str> = header.iter().map(|h| h.as_ref()).collect();
        rep.table(&header, &rows);
    }
    Ok(rep.finish()?)
}

/// A classical driver's second lap (a flying lap from a standing start at s = 0).
pub struct FlyingLap {
    /// The driver, as the report names it.
    pub name: String,
    /// The path it follows, in words.
    pub path: &'static str,
    /// Every control step of the lap.
    pub trace: Vec<Sample>,
    pub lap_time_s: f64,
    /// |track_pos| ≤ 1 throughout the lap and no damage.
    pub clean: bool,
}

/// Drives two laps with `driver`; the second one.
pub fn flying_lap(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    driver: DriverKind,
) -> Result<FlyingLap> {
    let mut d = driver.make(&track, car, None, sim_cfg.gravity_mps2);
    let path = match driver {
        DriverKind::Baseline => "centreline",
        DriverKind::Racing => racing_line_name(),
    };
    second_lap(track, car, sim_cfg, d.as_mut(), driver.name().into(), path)
}

/// The racing driver's flying lap after practice ([`practise`], its default settings) with the
/// margins practice kept.
pub fn practised_flying_lap(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
) -> Result<FlyingLap> {
    let racing = RacingConfig::default();
    let p = practise(&track, car, sim_cfg, &racing, &PracticeConfig::default(), |_, _| {})?;
    let mut d = p.driver(&track, car, racing, sim_cfg.gravity_mps2);
    let name = "practised racing".to_string();
    second_lap(track, car, sim_cfg, &mut d, name, racing_line_name())
}

/// The racing driver's default line, in words.
fn racing_line_name() -> &'static str {
    match RacingConfig::default().line {
        LineKind::MinCurvature => "minimum-curvature line",
        LineKind::MinTime => "minimum-time line",
    }
}

/// Drives two laps with `driver` from a standing start at s = 0; the second one.
fn second_lap(
    track: Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
    driver: &mut dyn Driver,
    name: String,
    path: &'static str,
) -> Result<FlyingLap> {
    let mut sim = Sim::new(track.clone(), car, sim_cfg.clone(), StartState::at(0.0));
    let limits = DriveLimits { laps: 2, max_lap_time_s: 300.0 };
    let mut trace = Vec::new();
    let summary = drive(&mut sim, driver, &limits, None, |s, _| {
        if s.lap == 2 {
            trace.push(*s);
        }
    })?;
    if let Some(why) = summary.failure(&limits) {
        anyhow::bail!("the {name} driver did not complete two laps: {why}");
    }
    // the flying lap's own track positions; the damage of both laps
    let max_abs_track_pos = trace.iter().map(|s| s.track_pos.abs()).fold(0.0, f64::max);
    let clean = is_clean(max_abs_track_pos, summary.damage);
    Ok(FlyingLap { name, path, trace, lap_time_s: summary.lap_times_s[1], clean })
}

/// Runs the named study; returns the path of its summary.
pub fn run(
    study: StudyKind,
    car: &CarSpec,
    track: Option<Arc<Track>>,
    sim_cfg: &SimConfig,
    out: &Path,
) -> Result<PathBuf> {
    let need = |t: Option<Arc<Track>>, default: &str| -> Result<Arc<Track>> {
        match t {
            Some(t) => Ok(t),
            None => Ok(Arc::new(Track::load(Path::new(default))?)),
        }
    };
    match study {
        StudyKind::Tire => {
            let road = track.map(|t| t.spec.surfaces.road.friction).unwrap_or(1.1);
            super::tire::run(car, road, out)
        }
        StudyKind::Skidpad => {
            skidpad_report(need(track, "tracks/skidpad.toml")?, car, sim_cfg, out)
        }
        StudyKind::Braking => {
            braking_report(need(track, "tracks/dragstrip.toml")?, car, sim_cfg, out)
        }
        StudyKind::Acceleration => {
            acceleration_report(need(track, "tracks/dragstrip.toml")?, car, sim_cfg, out)
        }
        StudyKind::StepSteer => {
            step_steer_report(need(track, "tracks/dragstrip.toml")?, car, sim_cfg, out)
        }
        StudyKind::Bumps => bumps_report(need(track, "tracks/brondehach.toml")?, car, sim_cfg, out),
        StudyKind::Qss => {
            qss_report(need(track, "tracks/brondehach.toml")?, car, sim_cfg, out, &[])
        }
        StudyKind::Lap => {
            let t = need(track, "tracks/brondehach.toml")?;
            let mut laps = [DriverKind::Baseline, DriverKind::Racing]
                .map(|d| flying_lap(t.clone(), car, sim_cfg, d))
                .into_iter()
                .collect::<Result<Vec<_>>>()?;
            laps.push(practised_flying_lap(t.clone(), car, sim_cfg)?);
            qss_report(t, car, sim_cfg, out, &laps)
        }
    }
}
