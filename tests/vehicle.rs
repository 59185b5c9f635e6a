//! The car: static loads, rest, braking and wheel lock, ABS, damage, fuel, cars in one race,
//! determinism, the baseline lap, malformed car files.

use griplimit::config::Validate;
use griplimit::driver::{BaselineConfig, BaselineDriver, Driver};
use griplimit::sim::{Race, Sim, SimConfig, StartState};
use griplimit::vehicle::{CarSpec, Controls};
use std::path::Path;

mod common;
use common::{car, root, track};

#[test]
fn static_wheel_loads_sum_to_weight() {
    let spec = car();
    let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), StartState::at(20.0));
    for _ in 0..40 {
        sim.step(Controls::default());
    }
    let loads: Vec<f64> = sim.car.wheels.iter().map(|w| w.fz_n).collect();
    let total: f64 = loads.iter().sum();
    let weight = spec.total_mass_kg() * 9.81;
    assert!((total - weight).abs() / weight < 0.01, "loads {loads:?} sum {total} vs m·g {weight}");
    // 50/50 distribution: each wheel within 2 % of a quarter
    for l in &loads {
        assert!((l - weight / 4.0).abs() / (weight / 4.0) < 0.02, "{loads:?}");
    }
}

#[test]
fn car_at_rest_stays_at_rest() {
    let spec = car();
    let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), StartState::at(20.0));
    let p0 = sim.position();
    for _ in 0..200 {
        sim.step(Controls::default());
    }
    let p1 = sim.position();
    let s = sim.sample();
    assert!(s.speed_mps < 1e-3, "speed {}", s.speed_mps);
    let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt();
    assert!(drift < 0.01, "drifted {drift} m");
    assert!(s.wheel_radps.iter().all(|w| w.abs() < 1e-3));
}

#[test]
fn a_rolling_car_coasts_to_rest_and_stays() {
    let spec = car();
    let mut sim = Sim::new(
        track("oval"),
        &spec,
        SimConfig::default(),
        StartState { speed_mps: 8.0, ..StartState::at(5.0) },
    );
    for _ in 0..100 {
        sim.step(Controls::new(-0.3, 0.0));
    }
    for _ in 0..100 {
        sim.step(Controls::default());
    }
    assert!(sim.sample().speed_mps < 1e-3, "speed {}", sim.sample().speed_mps);
}

/// Brakes from `v0` on the oval's straight; returns (any wheel locked while moving fast, distance).
fn brake_test(spec: &CarSpec, v0: f64) -> (bool, f64) {
    let mut sim = Sim::new(
        track("oval"),
        spec,
        SimConfig::default(),
        StartState { speed_mps: v0, ..StartState::at(0.0) },
    );
    sim.step(Controls::default());
    let d0 = sim.odometer.distance_m;
    let mut locked = false;
    for _ in 0..200 {
        sim.step(Controls::new(-1.0, 0.0));
        let s = sim.sample();
        if s.speed_mps > 5.0 && s.wheel_radps.iter().any(|w| w.abs() < 0.5) {
            locked = true;
        }
        if s.speed_mps < 0.05 {
            break;
        }
    }
    (locked, sim.odometer.distance_m - d0)
}

#[test]
fn wheels_lock_when_brake_torque_exceeds_grip() {
    let spec = car();
    // 10 kN·m in all: 3 kN·m per front wheel against ~1.8 kN·m of grip torque at 25 m/s
    let (locked, _) = brake_test(&spec, 25.0);
    assert!(locked, "full brake should lock a wheel");
    // a quarter of it stays below the grip torque: no lock
    let mut weak = spec.clone();
    weak.brakes.max_torque_nm = 2500.0;
    let (locked, _) = brake_test(&weak, 25.0);
    assert!(!locked, "weak brakes must not lock");
}

#[test]
fn abs_prevents_locking_and_brakes_shorter() {
    let spec = car();
    let (locked, d_locked) = brake_test(&spec, 25.0);
    assert!(locked);
    let mut abs = spec.clone();
    abs.brakes.abs = true;
    let (locked, d_abs) = brake_test(&abs, 25.0);
    assert!(!locked, "ABS locked a wheel");
    assert!(d_abs < d_locked, "ABS {d_abs} m vs locked {d_locked} m");
    // friction-limited: from 25 m/s at ~1.6 g the distance is about v²/(2·μ·g) ≈ 20 m
    assert!(d_abs > 15.0 && d_abs < 30.0, "ABS distance {d_abs}");
}

#[test]
fn barrier_impact_adds_damage_by_speed_squared() {
    let spec = car();
    for v in [6.0, 10.0] {
        // pointed straight at the inside barrier of the oval's main straight, 13 m to the left
        let start = StartState {
            s_m: 40.0,
            lateral_m: 0.0,
            heading_offset_rad: std::f64::consts::FRAC_PI_2,
            speed_mps: v,
        };
        let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), start);
        let mut vn = 0.0;
        for _ in 0..40 {
            if sim.car.impacts == 0 {
                vn = sim.sample().speed_mps; // approach speed, perpendicular to the barrier
            }
            sim.step(Controls::default());
        }
        assert!(sim.car.impacts >= 1, "no impact at {v} m/s");
        // TORCS-like: damage = 0.75 · vn²
        let want = spec.damage.barrier_per_mps2 * vn * vn;
        assert!(
            (sim.car.damage - want).abs() / want < 0.15,
            "v {v}: damage {} vs {want}",
            sim.car.damage
        );
    }
}

fn drive_baseline(track_name: &str, steps: usize) -> (Vec<griplimit::sim::Sample>, Vec<f64>) {
    let t = track(track_name);
    let spec = car();
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let mut d = BaselineDriver::new(&t, &spec, BaselineConfig::default(), 9.81);
    let mut out = Vec::new();
    for _ in 0..steps {
        let c = d.act(&sim);
        let lap = sim.step(c);
        out.push(sim.sample());
        if lap.is_some() {
            break;
        }
    }
    (out, sim.odometer.laps.clone())
}

#[test]
fn same_inputs_give_bit_identical_telemetry() {
    let (a, _) = drive_baseline("brondehach", 300);
    let (b, _) = drive_baseline("brondehach", 300);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        // Debug prints each f64 as its shortest round-trip decimal: equal text, equal bits
        assert_eq!(format!("{x:?}"), format!("{y:?}"));
    }
}

fn assert_clean_lap(track_name: &str, max_steps: usize) {
    let (samples, laps) = drive_baseline(track_name, max_steps);
    assert_eq!(laps.len(), 1, "{track_name}: no lap in {} steps", samples.len());
    let max_tp = samples.iter().map(|s| s.track_pos.abs()).fold(0.0, f64::max);
    assert!(max_tp < 1.0, "{track_name}: left the road, max |track_pos| {max_tp}");
    assert!(samples.iter().all(|s| s.damage == 0.0), "{track_name}: damaged");
    let top = samples.iter().map(|s| s.speed_mps).fold(0.0, f64::max);
    assert!(top > 30.0, "{track_name}: top speed only {top} m/s");
}

#[test]
fn baseline_completes_a_clean_lap_of_the_oval() {
    assert_clean_lap("oval", 1000);
}

#[test]
fn baseline_completes_a_clean_lap_of_brondehach() {
    assert_clean_lap("brondehach", 4000);
}

fn car_err(edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(root("configs/cars/155-dtm.toml")).unwrap();
    CarSpec::from_toml_str(&edit(text), Path::new("configs/cars/bad.toml")).unwrap_err().to_string()
}

#[test]
fn malformed_car_files_name_the_field() {
    let e = car_err(|t| t.replace("spring_n_per_m = 150000.0", "spring_n_per_m = -5.0"));
    assert!(
        e.contains("configs/cars/bad.toml")
            && e.contains("suspension.front.spring_n_per_m")
            && e.contains("> 0"),
        "{e}"
    );
    let e = car_err(|t| t.replace("lock_deg = 45.0", "lock_deg = 45.0\nlock_rate = 3.0"));
    assert!(e.contains("unknown field") && e.contains("lock_rate"), "{e}");
    let e = car_err(|t| t.replace("final_drive = 6.0\n", ""));
    assert!(e.contains("missing field") && e.contains("final_drive"), "{e}");
    let e = car_err(|t| t.replace("front_bias = 0.6", "front_bias = 1.6"));
    assert!(e.contains("brakes.front_bias") && e.contains("[0, 1]"), "{e}");
    let e = car_err(|t| t.replace("[2000.0, 310.0]", "[500.0, 310.0]"));
    assert!(e.contains("engine.torque_curve[2]") && e.contains("increasing"), "{e}");
    let e = car_err(|t| t.replace("type = \"open\"", "type = \"spool\""));
    assert!(e.contains("spool") && e.contains("open"), "{e}");
}

#[test]
fn malformed_sim_config_names_the_field() {
    let e = SimConfig::from_toml_str(
        "physics_dt_s = 0.5\nsubsteps = 25\nsolver_iterations = 1\ngravity_mps2 = 9.81",
        Path::new("configs/sim.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("physics_dt_s"), "{e}");
    let e = SimConfig::from_toml_str(
        "physics_dt_s = 0.002\nsubsteps = 25\nsolver_iterations = 1",
        Path::new("configs/sim.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("missing field") && e.contains("gravity_mps2"), "{e}");
}

#[test]
fn out_of_range_controls_are_clipped() {
    let c = Controls::new(3.0, -7.0).clipped();
    assert_eq!((c.throttle_brake(), c.steer), (1.0, -1.0));
    let c = Controls::new(f64::NAN, 0.5).clipped();
    assert_eq!((c.throttle_brake(), c.steer), (0.0, 0.5));
}

/// Speed after 1 s of `controls` from 30 m/s on the oval's straight, m/s.
fn speed_after_1_s(controls: Controls) -> f64 {
    let spec = car();
    let start = StartState { speed_mps: 30.0, ..StartState::at(0.0) };
    let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), start);
    for _ in 0..20 {
        sim.step(controls);
    }
    sim.sample().speed_mps
}

#[test]
fn the_two_pedals_act_apart_and_together() {
    // the paper's single pedal axis: one pedal at a time
    assert_eq!(Controls::new(0.6, 0.1), Controls::pedals(0.6, 0.0, 0.1));
    assert_eq!(Controls::new(-0.3, 0.0), Controls::pedals(0.0, 0.3, 0.0));
    assert_eq!(Controls::pedals(0.75, 0.25, 0.0).throttle_brake(), 0.5);
    // pedals clip to [0, 1], steering to [-1, 1]
    let c = Controls::pedals(1.5, -0.2, 3.0).clipped();
    assert_eq!((c.throttle, c.brake, c.steer), (1.0, 0.0, 1.0));
    // the car feels both: braking against the throttle slows less than braking alone and more
    // than the throttle alone; a step of both is not the step of their difference
    let (thr, brk) =
        (speed_after_1_s(Controls::new(1.0, 0.0)), speed_after_1_s(Controls::new(-0.3, 0.0)));
    let both = speed_after_1_s(Controls::pedals(1.0, 0.3, 0.0));
    assert!(brk < both && both < thr, "brake {brk}, both {both}, throttle {thr} m/s");
    let diff = speed_after_1_s(Controls::new(0.7, 0.0));
    assert!((diff - both).abs() > 0.1, "both {both} vs throttle 0.7 {diff} m/s");
}

/// Largest slip of the driven wheels during a full-throttle launch.
fn launch_max_slip(spec: &CarSpec) -> f64 {
    let mut sim = Sim::new(track("oval"), spec, SimConfig::default(), StartState::at(0.0));
    let mut max = 0.0f64;
    for _ in 0..60 {
        sim.step(Controls::new(1.0, 0.0));
        if sim.sample().speed_mps > 3.0 {
            max = sim.car.wheels.iter().map(|w| w.kappa).fold(max, f64::max);
        }
    }
    max
}

#[test]
fn traction_control_limits_wheel_spin() {
    let mut spec = car();
    // twice the engine torque makes the launch spin the wheels
    spec.engine.torque_curve.iter_mut().for_each(|p| p[1] *= 2.0);
    let free = launch_max_slip(&spec);
    spec.traction_control.enabled = true;
    let tc = launch_max_slip(&spec);
    assert!(free > 0.2, "no wheel spin without TC: {free}");
    // TC cuts the torque fully at twice its target slip; one substep's delay lets the slip overshoot a little
    assert!(tc < 0.15 * free && tc < 2.5 * spec.traction_control.slip, "TC {tc} vs free {free}");
}

/// Largest rear left/right wheel-speed difference under power out of a left corner.
fn rear_speed_split(spec: &CarSpec) -> f64 {
    let start = StartState { speed_mps: 12.0, ..StartState::at(160.0) };
    let mut sim = Sim::new(track("oval"), spec, SimConfig::default(), start);
    let mut max = 0.0f64;
    for _ in 0..30 {
        sim.step(Controls::new(1.0, 0.25));
        let w = sim.sample().wheel_radps;
        max = max.max((w[2] - w[3]).abs());
    }
    max
}

#[test]
fn limited_slip_rear_differential_resists_inside_wheel_spin() {
    let mut spec = car();
    let lsd = rear_speed_split(&spec);
    spec.drivetrain.rear_diff = griplimit::vehicle::spec::DiffSpec::Open;
    let open = rear_speed_split(&spec);
    assert!(lsd < 0.8 * open, "LSD split {lsd} rad/s vs open {open} rad/s");
}

#[test]
fn cached_wheel_ray_matches_the_full_query() {
    use rapier3d::prelude::{Ray, Vector};
    // wheels sliding along Brondehach's bumpy road, kerbs and grass in 2 cm steps (80 km/h at
    // 2 ms substeps): the hit through the last triangle equals the world query's
    let t = track("brondehach");
    let mut sim = Sim::new(t.clone(), &car(), SimConfig::default(), StartState::at(0.0));
    sim.step(Controls::default());
    let (mut cached, mut fresh) = (0usize, 0usize);
    for d in [-7.3, -5.9, -1.3, 0.4, 4.8, 6.6] {
        let mut cache = None;
        let mut s = 100.0;
        while s < 300.0 {
            let p = t.surface_point(s, d, true);
            let ray = Ray::new(
                Vector::new(p[0] as f32, p[1] as f32, p[2] as f32 + 0.2),
                Vector::new(0.0, 0.0, -1.0),
            );
            let had = cache;
            let a = griplimit::vehicle::cast_wheel_ray(
                &mut cache,
                &sim.world,
                &sim.colliders,
                &ray,
                0.33,
            );
            let b = griplimit::vehicle::cast_wheel_ray(
                &mut None,
                &sim.world,
                &sim.colliders,
                &ray,
                0.33,
            );
            let (a, b) = (a.expect("ground under the wheel"), b.expect("ground under the wheel"));
            if had == Some((a.0, a.1)) {
                cached += 1
            } else {
                fresh += 1
            }
            assert!(
                (a.2.time_of_impact - b.2.time_of_impact).abs() < 1e-5,
                "s {s} d {d}: {} vs {}",
                a.2.time_of_impact,
                b.2.time_of_impact
            );
            assert!(
                a.2.normal.dot(b.2.normal) > 0.9999,
                "s {s} d {d}: normals {:?} {:?}",
                a.2.normal,
                b.2.normal
            );
            assert_eq!(
                sim.colliders.material(a.0, a.1),
                sim.colliders.material(b.0, b.1),
                "s {s} d {d}"
            );
            s += 0.02;
        }
    }
    // the cache answers most casts
    assert!(cached > 4 * fresh, "cached {cached}, fresh {fresh}");
}

#[test]
fn the_multibody_mass_matrix_equals_the_dense_sum_over_links() {
    // vendor/rapier3d assembles the mass matrix on each link's own degrees of freedom; check it
    // against M = Σ Jᵢᵀ diag(mᵢ, Iᵢ) Jᵢ + armature over all columns, on a car that rolls, pitches
    // and yaws (so every block of M is populated)
    use rapier3d::na::{DMatrix, Matrix6};
    use rapier3d::prelude::Vector;
    let spec = car();
    let mut sim = Sim::new(
        track("brondehach"),
        &spec,
        SimConfig::default(),
        StartState { speed_mps: 25.0, ..StartState::at(600.0) },
    );
    for k in 0..60 {
        sim.step(Controls::new(0.5, if k < 30 { 0.6 } else { -0.4 }));
    }
    let link = *sim
        .world
        .multibody_joints
        .rigid_body_link(sim.car.chassis)
        .expect("the chassis is a multibody root");
    let world = &mut sim.world;
    let mb = world.multibody_joints.get_multibody_mut(link.multibody).unwrap();
    // re-assembles M (patched code) at the current pose and returns diag(M⁻¹)
    let inv_diag = mb.dof_inverse_inertia(&world.bodies);
    let n = mb.ndofs();
    assert_eq!(n, 10, "free chassis (6) and four suspension joints");
    let mut m = DMatrix::<f32>::zeros(n, n);
    for i in 0..mb.num_links() {
        let rb = &world.bodies[mb.link(i).unwrap().rigid_body_handle()];
        let mp = rb.mass_properties();
        let mass = mp.effective_mass();
        let inertia = mp.effective_angular_inertia();
        let mut m6 = Matrix6::<f32>::zeros();
        for a in 0..3 {
            m6[(a, a)] = mass[a];
            let col = inertia * [Vector::X, Vector::Y, Vector::Z][a];
            for b in 0..3 {
                m6[(3 + b, 3 + a)] = col[b];
            }
        }
        let j = mb.body_jacobian(i);
        m += j.transpose() * m6 * j;
    }
    for k in 0..n {
        m[(k, k)] += mb.armature()[k];
    }
    let dense_inv = m.clone().try_inverse().expect("the mass matrix is invertible");
    for k in 0..n {
        let (a, b) = (inv_diag[k], dense_inv[(k, k)]);
        assert!((a - b).abs() <= 1e-3 * b.abs(), "diag(M⁻¹)[{k}]: rapier {a} vs dense {b}");
    }
    // the coupling between the chassis and each hub is there (non-zero off-diagonal blocks)
    assert!(
        (6..10).all(|h| (0..6).any(|r| m[(r, h)].abs() > 1e-3)),
        "chassis-hub coupling missing"
    );
}

#[test]
fn fuel_burns_as_the_crank_work_says_and_an_empty_tank_gives_no_drive() {
    let spec = car();
    let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), StartState::at(0.0));
    assert_eq!(sim.car.fuel_l, spec.fuel.initial_l);
    // full throttle down the straight: the engine gives its full-load torque at the sampled speed
    // (the first gear's launch included), less the shifts' torque cuts
    let dt = sim.config.control_dt_s();
    let mut work_j = 0.0;
    for _ in 0..100 {
        sim.step(Controls::new(1.0, 0.0));
        let rpm = sim.car.powertrain.rpm;
        work_j += griplimit::vehicle::powertrain::full_torque_nm(&spec, rpm)
            * rpm
            * std::f64::consts::TAU
            / 60.0
            * dt;
    }
    let burnt = spec.fuel.initial_l - sim.car.fuel_l;
    let expected = work_j * 1e-6 * spec.fuel.consumption_l_per_mj;
    assert!(sim.sample().speed_mps > 20.0);
    assert!(
        (burnt - expected).abs() < 0.1 * expected,
        "burnt {burnt} l, crank work says {expected}"
    );
    // an empty tank: the engine is off and full throttle does not move the car
    let mut dry = spec.clone();
    dry.fuel.initial_l = 0.0;
    let mut sim = Sim::new(track("oval"), &dry, SimConfig::default(), StartState::at(0.0));
    for _ in 0..40 {
        sim.step(Controls::new(1.0, 0.0));
    }
    assert!(sim.sample().speed_mps < 0.05, "{}", sim.sample().speed_mps);
    assert_eq!(sim.car.powertrain.rpm, 0.0);
    assert_eq!(sim.car.fuel_l, 0.0);
}

#[test]
fn one_car_in_a_race_drives_exactly_as_in_its_own_sim() {
    let spec = car();
    let start = StartState { speed_mps: 20.0, ..StartState::at(10.0) };
    let mut sim = Sim::new(track("oval"), &spec, SimConfig::default(), start);
    let mut race = Race::new(track("oval"), &spec, SimConfig::default(), &[start]);
    for k in 0..200 {
        let c = Controls::new(if k < 100 { 1.0 } else { -0.5 }, 0.1 * (k as f64 * 0.05).sin());
        let a = sim.step(c);
        let b = race.step(&[c]);
        assert_eq!(a, b[0]);
        assert_eq!(sim.sample(), race.view(0).sample(), "step {k}");
    }
}

#[test]
fn cars_in_one_race_collide_and_share_the_impact() {
    let spec = car();
    let starts = [StartState::at(30.0), StartState::at(0.0)];
    let mut race = Race::new(track("oval"), &spec, SimConfig::default(), &starts);
    // car 0 stands braking; car 1 drives into it down the straight
    let mut before_mps = 0.0;
    let mut hit = None;
    for k in 0..200 {
        race.step(&[Controls::new(-1.0, 0.0), Controls::new(1.0, 0.0)]);
        if race.cars[1].car_contacts > 0 {
            hit = Some(k);
            break;
        }
        before_mps = race.view(1).sample().vx_mps;
    }
    let k = hit.expect("car 1 never reached car 0");
    assert!(before_mps > 10.0, "{before_mps}");
    let (d0, d1) = (race.cars[0].car.damage, race.cars[1].car.damage);
    // equal cars: each takes a wall hit at half the closing speed
    let expected = spec.damage.barrier_per_mps2 * (0.5 * before_mps).powi(2);
    assert_eq!(d0, d1);
    assert!((d0 - expected).abs() < 0.2 * expected, "damage {d0}, {expected} expected, step {k}");
    assert_eq!(race.cars[0].car_contacts, 1);
    assert_eq!(race.cars[0].car.impacts + race.cars[1].car.impacts, 0, "no barrier was hit");
    // the bodies did not pass through each other: car 0 was pushed on, car 1 stays behind it
    for _ in 0..20 {
        race.step(&[Controls::new(-1.0, 0.0), Controls::new(0.0, 0.0)]);
    }
    let (s0, s1) = (race.view(0).sample(), race.view(1).sample());
    assert!(s0.distance_m > 0.5, "car 0 was not pushed: {}", s0.distance_m);
    let gap = 30.0 + s0.distance_m - s1.distance_m;
    assert!(gap > 0.8 * spec.body.size_m[0], "car 1 went into car 0: gap {gap} m");
    // a car put back on a spot another car holds is placed behind it
    let placed = race.reset_car(1, StartState::at(30.0 + s0.distance_m));
    let p0 = race.view(0).position();
    let p1 = race.view(1).position();
    let d = ((p0[0] - p1[0]).powi(2) + (p0[1] - p1[1]).powi(2)).sqrt();
    assert!(d >= griplimit::sim::MIN_START_CLEARANCE_M, "placed {placed:?}, {d} m from car 0");
    assert_eq!(race.view(1).sample().distance_m, 0.0);
}
