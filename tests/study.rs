//! Physics fidelity: the manoeuvres against the tire layer's own limits, energy, repeatability,
//! plausibility for a 336 kW, 1100 kg touring car on slicks.

use griplimit::sim::{Sim, SimConfig, StartState};
use griplimit::study::manoeuvres::{launch, skidpad, step_steer, stop};
use griplimit::track::Track;
use griplimit::track::path;
use griplimit::vehicle::Controls;
use griplimit::vehicle::qss::{self, Envelope};
use std::path::Path;
use std::sync::Arc;

mod common;
use common::{car, root, track};

#[test]
fn skidpad_maximum_agrees_with_the_tire_layer() {
    let pts = skidpad(track("skidpad"), &car(), &SimConfig::default());
    let max = pts.iter().copied().fold(pts[0], |a, p| if p.ay_mps2 > a.ay_mps2 { p } else { a });
    // Below the point-mass bound μy(F̄z)·(mg + downforce)/m: lateral load transfer moves load onto the
    // outer tires, whose friction coefficient falls with load (pDy2 = −0.1), and a steady state must
    // stay short of the peak. With this car's roll stiffness distribution the loss is 10–20 %.
    let ratio = max.ay_mps2 / max.ay_theory_mps2;
    assert!(
        ratio > 0.78 && ratio <= 1.0,
        "ay {} vs bound {} ({ratio})",
        max.ay_mps2,
        max.ay_theory_mps2
    );
    // at low lateral acceleration the steer angle is the Ackermann angle L/R
    let low = pts[0];
    let ack = 2.55 / 100.0;
    assert!((low.steer_rad - ack).abs() < 0.1 * ack, "steer {} vs L/R {ack}", low.steer_rad);
    // steady points are repeatable run to run
    let again = skidpad(track("skidpad"), &car(), &SimConfig::default());
    assert_eq!(pts.len(), again.len());
    assert!(pts.iter().zip(&again).all(|(a, b)| a.ay_mps2.to_bits() == b.ay_mps2.to_bits()));
}

#[test]
fn braking_deceleration_agrees_with_the_tire_layer() {
    let t = track("dragstrip");
    let c = car();
    let env = Envelope::new(&c, 1.1, 9.81);
    for kmh in [100.0, 200.0] {
        let v0 = kmh / 3.6;
        let abs = stop(t.clone(), &c, &SimConfig::default(), v0, true);
        let locked = stop(t.clone(), &c, &SimConfig::default(), v0, false);
        // ABS holds the tires near their peak: the peak deceleration reaches 85–105 % of the bound
        // μx(F̄z)·(mg + downforce)/m at the start speed (drag adds a little, weight transfer takes a little)
        let bound = env.ax_max(v0, 0.0);
        assert!(
            abs.peak_decel_mps2 > 0.85 * bound && abs.peak_decel_mps2 < 1.05 * bound,
            "{kmh}: {} vs {bound}",
            abs.peak_decel_mps2
        );
        assert_eq!(abs.lock_events, 0);
        assert!(locked.lock_events > 0 && locked.distance_m > abs.distance_m);
        // the stop is no shorter than the QSS-ideal braking distance with the same envelope
        let ideal = v0 * v0 / (2.0 * bound);
        assert!(abs.distance_m > 0.9 * ideal, "{kmh}: {} m vs ideal {ideal} m", abs.distance_m);
    }
}

#[test]
fn qss_cornering_speed_is_the_analytic_one() {
    let c = car();
    let env = Envelope::new(&c, 1.1, 9.81);
    let path = path::centreline(&track("skidpad"), 2.5);
    let res = qss::solve(&path, &env, 100.0);
    // on a constant radius of 100 m the QSS speed is where v²/R = μy(Fz(v))·(g + c·v²/m)
    let m = c.total_mass_kg();
    let f = |v: f64| {
        v * v / 100.0
            - c.tire.pacejka.peak_mu_y((m * 9.81 + env.c_down() * v * v) / 4.0, 1.1)
                * (9.81 + env.c_down() * v * v / m)
    };
    let (mut lo, mut hi) = (1.0, 100.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    for v in &res.v_mps {
        assert!((v - lo).abs() / lo < 2e-3, "QSS {v} vs analytic {lo}");
    }
    assert!((res.lap_time_s - path.length_m / lo).abs() / res.lap_time_s < 2e-3);
}

#[test]
fn qss_sees_the_load_a_crest_takes() {
    let c = car();
    let env = Envelope::new(&c, 1.1, 9.81);
    // N = m·(g + v²·κv) + c·v²: at 25 m/s over a crest of 1/500 m the tires carry 1.25 m/s² less
    let (m, v, kv) = (c.total_mass_kg(), 25.0, -1.0 / 500.0);
    let n = m * (9.81 + v * v * kv) + env.c_down() * v * v;
    let want = c.tire.pacejka.peak_mu_y(n / 4.0, 1.1) * n / m;
    assert!((env.ay_max_on(v, 0.0, kv) - want).abs() < 1e-9);
    assert!(env.ay_max_on(v, 0.0, kv) < env.ay_max(v, 0.0));
    assert!(
        env.corner_speed(1.0 / 60.0, 0.0, kv, 100.0)
            < env.corner_speed(1.0 / 60.0, 0.0, 0.0, 100.0)
    );
    // Brondehach's hairpin curve73–75 sits over a crest: the grade goes from +4 % to −9 %, so the
    // grade angle turns by about −0.13 rad between 560 m and 690 m
    let t = track("brondehach");
    let p = path::centreline(&t, 2.5);
    let turn: f64 = (0..p.s_m.len())
        .filter(|&i| (560.0..690.0).contains(&p.track_s_m[i]))
        .map(|i| p.vertical_curvature_1pm[i] * p.step_m(i))
        .sum();
    assert!((turn - ((-0.09f64).atan() - 0.04f64.atan())).abs() < 0.02, "{turn}");
    // and over the whole (closed) lap it turns back to where it started, to the sampling's rounding
    let lap: f64 = (0..p.s_m.len()).map(|i| p.vertical_curvature_1pm[i] * p.step_m(i)).sum();
    assert!(lap.abs() < 0.02, "{lap}");
}

#[test]
fn racing_line_is_faster_and_stays_on_the_road() {
    let t = track("brondehach");
    let c = car();
    let env = Envelope::new(&c, 1.1, 9.81);
    let vcap = qss::top_speed(&env);
    let cl = qss::solve(&path::centreline(&t, 2.5), &env, vcap);
    let line = path::min_curvature_line(&t, 5.0, 1.25, 20_000);
    let rl = qss::solve(&line, &env, vcap);
    assert!(
        rl.lap_time_s < 0.95 * cl.lap_time_s,
        "line {} vs centreline {}",
        rl.lap_time_s,
        cl.lap_time_s
    );
    for (i, d) in line.offset_m.iter().enumerate() {
        let hw = t.frame(line.track_s_m[i]).half_width_m;
        assert!(d.abs() <= hw - 1.25 + 1e-9);
    }
    // the physical limit is faster than the cautious baseline driver (about 103 s on its flying lap)
    assert!(cl.lap_time_s > 70.0 && cl.lap_time_s < 100.0, "{}", cl.lap_time_s);
}

#[test]
fn the_minimum_time_line_is_faster_than_the_minimum_curvature_line_and_stays_on_the_road() {
    use griplimit::track::LateralGrid;
    use griplimit::vehicle::min_time_line::{MinTimeSearch, min_time_line};
    let (t, c) = (track("brondehach"), car());
    let env = Envelope::new(&c, 1.1, 9.81);
    let vcap = qss::top_speed(&env);
    let margin = 1.25;
    let line = path::min_curvature_line(&t, 5.0, margin, 20_000);
    let grid = LateralGrid::new(&t, line.s_m.len());
    // the grid lays the same path through the line's offsets
    assert_eq!(grid.path(&line.offset_m).xy_m, line.xy_m);
    let ones = vec![1.0; grid.len()];
    let search = MinTimeSearch { iterations: 8, ..MinTimeSearch::default() };
    let mt = min_time_line(&grid, &line.offset_m, margin, &env, vcap, &ones, &ones, &search);
    assert_eq!(mt.start_lap_time_s, qss::solve(&line, &env, vcap).lap_time_s);
    assert_eq!(mt.lap_time_s, qss::solve(&mt.path, &env, vcap).lap_time_s);
    assert!(mt.accepted_steps > 0 && mt.accepted_steps <= 8, "{}", mt.accepted_steps);
    assert!(
        mt.lap_time_s < 0.995 * mt.start_lap_time_s,
        "min-time {} s vs min-curvature {} s",
        mt.lap_time_s,
        mt.start_lap_time_s
    );
    // on the road less the margin, and as smooth as the bumps: no curvature spikes
    for (i, d) in mt.path.offset_m.iter().enumerate() {
        assert!(d.abs() <= grid.half_width_m[i] - margin + 1e-9, "point {i}: {d} m");
    }
    let peak = |p: &griplimit::track::TrackPath| {
        p.curvature_1pm.iter().fold(0.0f64, |m, k| m.max(k.abs()))
    };
    assert!(peak(&mt.path) < 1.25 * peak(&line), "{} vs {} 1/m", peak(&mt.path), peak(&line));
    // deterministic
    let again = min_time_line(&grid, &line.offset_m, margin, &env, vcap, &ones, &ones, &search);
    assert_eq!(again.path.offset_m, mt.path.offset_m);
}

#[test]
fn without_tire_forces_and_drag_the_car_coasts_at_constant_speed() {
    let mut c = car();
    c.aero.drag_area_m2 = 0.0;
    let mut sim = Sim::new(
        track("dragstrip"),
        &c,
        SimConfig::default(),
        StartState { speed_mps: 30.0, ..StartState::at(100.0) },
    );
    sim.car.planar_tire_forces = false;
    for _ in 0..10 {
        sim.step(Controls::default());
    }
    let v0 = sim.sample().speed_mps;
    for _ in 0..60 {
        sim.step(Controls::default());
    }
    let v1 = sim.sample().speed_mps;
    assert!((v1 - v0).abs() / v0 < 0.002, "{v0} -> {v1}");
}

#[test]
fn coasting_down_a_grade_gains_the_energy_of_the_drop() {
    // an oval whose first straight falls at 6 % and second climbs back
    let text = std::fs::read_to_string(root("tracks/oval.toml"))
        .unwrap()
        .replacen("length_m = 150.0\n", "length_m = 150.0\ngrade_pct = -6.0\n", 1)
        .replace(
            "name = \"back_straight\"\ntype = \"straight\"\nlength_m = 150.0\n",
            "name = \"back_straight\"\ntype = \"straight\"\nlength_m = 150.0\ngrade_pct = 6.0\n",
        );
    let t = Arc::new(Track::from_toml_str(&text, Path::new("grade.toml")).unwrap());
    let mut c = car();
    c.aero.drag_area_m2 = 0.0;
    let mut sim =
        Sim::new(t, &c, SimConfig::default(), StartState { speed_mps: 8.0, ..StartState::at(5.0) });
    sim.car.planar_tire_forces = false;
    for _ in 0..5 {
        sim.step(Controls::default());
    }
    let (v0, z0) = (sim.sample().speed_mps, sim.position()[2]);
    for _ in 0..200 {
        sim.step(Controls::default());
        if sim.odometer.s_m > 140.0 {
            break; // stay on the straight: without tire forces nothing steers
        }
    }
    let (v1, z1) = (sim.sample().speed_mps, sim.position()[2]);
    assert!(z0 - z1 > 2.0, "dropped only {} m", z0 - z1);
    // ½·v1² − ½·v0² = g·Δh (per unit mass; the unsprung masses fall with the body)
    let gained = 0.5 * (v1 * v1 - v0 * v0);
    let drop = 9.81 * (z0 - z1);
    assert!((gained - drop).abs() / drop < 0.03, "gained {gained} J/kg for {drop} J/kg");
}

#[test]
fn figures_are_plausible_for_a_336_kw_touring_car_on_slicks() {
    let c = car();
    let l = launch(track("dragstrip"), &c, &SimConfig::default(), false, 2400.0);
    let t100 = l.t_100_s.unwrap();
    // published: 0–100 km/h in 2.5 s for the real car (drives.today); 4WD, 305 W/kg
    assert!(t100 > 2.0 && t100 < 3.5, "0–100 in {t100} s");
    let top = l.top_speed_mps * 3.6;
    assert!(top > 230.0 && top < 300.0, "top speed {top} km/h");
    assert!(l.shifts.iter().filter(|s| s.1 == 6).count() == 1, "reaches sixth gear once");
    let pts = skidpad(track("skidpad"), &c, &SimConfig::default());
    let ay = pts.iter().map(|p| p.ay_mps2).fold(0.0, f64::max) / 9.81;
    assert!(ay > 1.8 && ay < 3.0, "lateral {ay} g");
}

#[test]
fn step_steer_response_is_stable_and_mildly_understeering() {
    let r = step_steer(track("dragstrip"), &car(), &SimConfig::default(), 100.0 / 3.6, 1.0);
    let neutral = (100.0 / 3.6) / (2.55 / 1f64.to_radians());
    assert!(
        r.yaw_rate_ss > 0.8 * neutral && r.yaw_rate_ss <= 1.02 * neutral,
        "yaw {} vs neutral {neutral}",
        r.yaw_rate_ss
    );
    assert!(r.rise_time_s > 0.02 && r.rise_time_s < 0.5, "rise {}", r.rise_time_s);
    assert!(r.overshoot < 0.3);
    assert!(
        (r.ay_ss - r.yaw_rate_ss * 100.0 / 3.6).abs() < 0.15 * r.ay_ss.abs(),
        "ay {} vs v·r {}",
        r.ay_ss,
        r.yaw_rate_ss * 100.0 / 3.6
    );
}

#[test]
fn study_command_writes_csv_png_and_summary() {
    let dir = std::env::temp_dir().join(format!("griplimit-study-{}", std::process::id()));
    for (name, files) in [
        ("tire", vec!["tire_fx.csv", "tire_fy.csv", "tire_combined.csv", "tire.png"]),
        ("step-steer", vec!["step_steer.csv", "step_steer.png"]),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_griplimit"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["study", name, "--out"])
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        for f in files.iter().chain(&["summary.md"]) {
            assert!(dir.join(name).join(f).exists(), "{name}: {f} missing");
        }
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_griplimit"))
        .args(["study", "wind-tunnel", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("invalid value 'wind-tunnel'")
            && err.contains("possible values: tire, skidpad"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn lap_study_on_the_oval_laps_clean_and_its_corner_losses_add_up_to_the_lap() {
    // (three drivers: the baseline, the racing driver, and the racing driver after practice)
    let dir = std::env::temp_dir().join(format!("griplimit-lap-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_griplimit"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["study", "lap", "--track", "tracks/oval.toml", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    // "| racing driver, second (flying) lap | 17.45 s (... clean) |"
    let lap = |driver: &str| -> (f64, bool) {
        let line = summary
            .lines()
            .find(|l| l.starts_with(&format!("| {driver} driver, second (flying) lap |")))
            .unwrap_or_else(|| panic!("no {driver} lap in\n{summary}"));
        let cell = line.split('|').nth(2).unwrap().trim();
        let t: f64 = cell.split(' ').next().unwrap().parse().unwrap();
        (t, cell.contains("; clean)"))
    };
    let mut rd = csv::Reader::from_path(dir.join("corner_losses.csv")).unwrap();
    let rows: Vec<(String, String, f64, f64, f64)> = rd
        .records()
        .map(|r| {
            let r = r.unwrap();
            let f = |i: usize| r[i].parse::<f64>().unwrap();
            (r[0].to_string(), r[1].to_string(), f(4), f(5), f(6))
        })
        .collect();
    assert_eq!(rows.len(), 6, "two corners for each of three drivers: {rows:?}");
    let sum = |d: &str, i: usize| -> f64 {
        rows.iter().filter(|r| r.0 == d).map(|r| [r.2, r.3, r.4][i]).sum()
    };
    for d in ["baseline", "racing", "practised racing"] {
        let (t, _) = lap(d);
        assert!(
            (sum(d, 0) - t).abs() < 0.1,
            "{d}: sectors {} s against the lap's {t} s",
            sum(d, 0)
        );
        assert!((sum(d, 2) - (sum(d, 0) - sum(d, 1))).abs() < 1e-9);
        assert!(sum(d, 2) > 0.0, "{d} is slower than the QSS limit");
    }
    assert!((sum("baseline", 1) - sum("racing", 1)).abs() < 1e-9, "one reference");
    assert!(sum("racing", 2) < sum("baseline", 2), "the racing driver loses less");
    assert!(lap("racing").1 && lap("baseline").1, "both laps of the oval are clean");
    // practice keeps the uniform margins' lap unless it found a faster held one
    assert!(lap("practised racing").1 && lap("practised racing").0 <= lap("racing").0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn qss_with_axle_loads_matches_hand_computed_load_transfer_and_equivalent_mass() {
    use griplimit::vehicle::qss::QssModel;
    let c = car();
    let (g, road) = (9.81, 1.1);
    let pm = Envelope::new(&c, road, g);
    let al = Envelope { model: QssModel::AxleLoads, ..Envelope::new(&c, road, g) };
    let m = c.total_mass_kg();
    let p = &c.tire.pacejka;
    // at 30 m/s on the flat, the axle loads from the weight distribution and the downforce areas
    let v = 30.0;
    let q = 0.5 * c.aero.air_density_kg_m3 * v * v;
    let wf = c.body.weight_front_fraction;
    let loads = [
        m * g * wf + q * c.aero.downforce_area_front_m2,
        m * g * (1.0 - wf) + q * c.aero.downforce_area_rear_m2,
    ];
    // roll stiffness per axle: springs k·t²/2 and the anti-roll bar k·t²
    let (f, r) = (&c.suspension.front, &c.suspension.rear);
    let kf = f.spring_n_per_m * f.track_m.powi(2) / 2.0 + f.anti_roll_n_per_m * f.track_m.powi(2);
    let kr = r.spring_n_per_m * r.track_m.powi(2) / 2.0 + r.anti_roll_n_per_m * r.track_m.powi(2);
    // scan a_y upwards in small steps until an axle cannot carry its share m·a_y·(b or a)/L
    let holds = |ay: f64| {
        let moment = m * ay * c.body.cg_height_m;
        let axle = |n: f64, share: f64, t: f64, need: f64| {
            let d = (moment * share / t).min(n / 2.0);
            let (fi, fo) = (n / 2.0 - d, n / 2.0 + d);
            let cap = |fz: f64| if fz > 0.0 { p.peak_mu_y(fz, road) * fz } else { 0.0 };
            cap(fi) + cap(fo) >= need
        };
        axle(loads[0], kf / (kf + kr), f.track_m, m * ay * wf)
            && axle(loads[1], kr / (kf + kr), r.track_m, m * ay * (1.0 - wf))
    };
    let mut ay = 0.0;
    while holds(ay + 1e-4) {
        ay += 1e-4;
    }
    let got = al.ay_max(v, 0.0);
    assert!((got - ay).abs() < 2e-4, "lateral limit {got} against the scan's {ay}");
    // load transfer onto a tire whose μ falls with load costs grip: a few per cent here
    let loss = 1.0 - got / pm.ay_max(v, 0.0);
    assert!(loss > 0.02 && loss < 0.15, "{loss}");
    // braking: m·a_x·h/L moves onto the front axle, each wheel at its own peak
    let mut ax = 0.0;
    let brakes = |ax: f64| {
        let shift = m * ax * c.body.cg_height_m / c.body.wheelbase_m;
        let cap = |fz: f64| p.peak_mu_x(fz, road) * fz;
        2.0 * cap((loads[0] + shift) / 2.0) + 2.0 * cap((loads[1] - shift) / 2.0) >= m * ax
    };
    while brakes(ax + 1e-4) {
        ax += 1e-4;
    }
    assert!((al.ax_max(v, 0.0) - ax).abs() < 2e-4, "{} against {ax}", al.ax_max(v, 0.0));
    assert!(al.ax_max(v, 0.0) < pm.ax_max(v, 0.0));
    // the engine's acceleration in each gear over the mass plus the rotating parts' equivalent
    // mass (4·I_w/r² + I_e·(gear·final)²/r²); at 30 m/s the best gear
    let (e, gb, rad) = (&c.engine, &c.gearbox, c.tire.radius_m);
    let best = gb
        .ratios
        .iter()
        .map(|gear| gear * gb.final_drive)
        .filter(|ratio| v / rad * ratio * 60.0 / std::f64::consts::TAU < e.rev_limit_rpm)
        .map(|ratio| {
            let rpm = v / rad * ratio * 60.0 / std::f64::consts::TAU;
            let torque = griplimit::vehicle::powertrain::full_torque_nm(&c, rpm.max(e.launch_rpm));
            let m_eff = m
                + 4.0 * c.tire.spin_inertia_kgm2 / (rad * rad)
                + e.inertia_kgm2 * ratio * ratio / (rad * rad);
            torque * ratio * gb.efficiency / rad / m_eff
        })
        .fold(0.0, f64::max);
    assert!(
        (al.drive_accel_mps2(v) - best).abs() < 1e-9,
        "{} against {best}",
        al.drive_accel_mps2(v)
    );
    assert!(al.drive_accel_mps2(v) < pm.drive_accel_mps2(v));
    assert!((pm.drive_accel_mps2(v) - pm.engine_force_n(v) / m).abs() < 1e-12);
    // without a CG height, rotating parts or load sensitivity, and with the downforce split like
    // the weight, the axle-load model is the point mass again
    let mut flat = c.clone();
    flat.body.cg_height_m = 0.0;
    flat.tire.spin_inertia_kgm2 = 0.0;
    flat.engine.inertia_kgm2 = 0.0;
    flat.tire.pacejka.pdy2 = 0.0;
    flat.tire.pacejka.pdx2 = 0.0;
    let total = flat.aero.downforce_area_front_m2 + flat.aero.downforce_area_rear_m2;
    flat.aero.downforce_area_front_m2 = total * wf;
    flat.aero.downforce_area_rear_m2 = total * (1.0 - wf);
    let pm = Envelope::new(&flat, road, g);
    let al = Envelope { model: QssModel::AxleLoads, ..Envelope::new(&flat, road, g) };
    for v in [10.0, 40.0, 70.0] {
        assert!((al.ay_max(v, 0.0) / pm.ay_max(v, 0.0) - 1.0).abs() < 1e-6, "{v}");
        assert!((al.ax_max(v, 0.0) / pm.ax_max(v, 0.0) - 1.0).abs() < 1e-6, "{v}");
        assert!((al.drive_accel_mps2(v) / pm.drive_accel_mps2(v) - 1.0).abs() < 1e-9, "{v}");
    }
    // on Brondehach's line the lap is slower than the point mass's
    let t = track("brondehach");
    let line = path::min_curvature_line(&t, 5.0, 0.5 * c.body.size_m[1] + 0.3, 20_000);
    let pm = Envelope::new(&c, road, g);
    let al = Envelope { model: QssModel::AxleLoads, ..Envelope::new(&c, road, g) };
    let (a, b) = (qss::solve(&line, &pm, 100.0), qss::solve(&line, &al, 100.0));
    assert!(b.lap_time_s > a.lap_time_s && b.lap_time_s < 1.1 * a.lap_time_s);
}

/// `plot compare --qss` draws the QSS profile under every lap a drive covers, from where the drive
/// began on the lap: a 1,000 m lap, a drive from lap distance 900 m over 1,500 m.
#[test]
fn the_reference_profile_repeats_for_each_lap_from_the_drives_start() {
    let r = griplimit::plot::laps::ReferenceLap {
        name: "ref".into(),
        speed_kmh: (0..10).map(|i| (i as f64 * 100.0, i as f64)).collect(),
        gg_g: Vec::new(),
        track_length_m: 1000.0,
    };
    let pts = r.speed_along(900.0, 1500.0);
    // lap distance 900 m is the drive's 0 m, 0 m its 100 m; the second lap from 1,000 m to 1,500 m
    let want: Vec<(f64, f64)> = [
        (0.0, 9.0),
        (100.0, 0.0),
        (200.0, 1.0),
        (300.0, 2.0),
        (400.0, 3.0),
        (500.0, 4.0),
        (600.0, 5.0),
        (700.0, 6.0),
        (800.0, 7.0),
        (900.0, 8.0),
        (1000.0, 9.0),
        (1100.0, 0.0),
        (1200.0, 1.0),
        (1300.0, 2.0),
        (1400.0, 3.0),
        (1500.0, 4.0),
    ]
    .to_vec();
    assert_eq!(pts.len(), want.len(), "{pts:?}");
    for (p, w) in pts.iter().zip(&want) {
        assert!((p.0 - w.0).abs() < 1e-9 && p.1 == w.1, "{pts:?}");
    }
}
