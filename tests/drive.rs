//! The drive loop (`griplimit drive`'s library function): laps done, and each way a drive fails.

use griplimit::driver::{
    BaselineConfig, BaselineDriver, DriveEnd, DriveLimits, Driver, DriverKind, RacingConfig,
    RacingDriver, drive,
};
use griplimit::sim::{Sim, SimConfig, StartState};
use griplimit::telemetry::{Recorder, read_csv};
use griplimit::vehicle::Controls;

mod common;
use common::{car, track};

#[test]
fn the_baseline_driver_laps_the_oval_clean_and_the_drive_is_recorded() {
    let (t, spec) = (track("oval"), car());
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let mut driver = BaselineDriver::new(&t, &spec, BaselineConfig::default(), 9.81);
    let dir = std::env::temp_dir().join(format!("griplimit-drive-{}", std::process::id()));
    let mut rec = Recorder::create(&dir.join("lap.csv")).unwrap();
    let limits = DriveLimits { laps: 1, max_lap_time_s: 300.0 };
    let mut steps = 0u64;
    let mut laps = Vec::new();
    let s = drive(&mut sim, &mut driver, &limits, Some(&mut rec), |_, lap| {
        steps += 1;
        laps.extend(lap);
    })
    .unwrap();
    rec.finish(&s).unwrap();
    assert_eq!(s.end, DriveEnd::LapsDone);
    assert!(s.clean() && s.failure(&limits).is_none(), "{s:?}");
    assert_eq!(s.lap_times_s.len(), 1);
    assert_eq!(laps.len(), 1);
    assert_eq!(laps[0].lap_time_s, s.lap_times_s[0]);
    assert_eq!(steps, s.steps);
    // every step was recorded, and the reward column holds the progress: it sums to the distance
    let samples = read_csv(&dir.join("lap.csv")).unwrap();
    assert_eq!(samples.len() as u64, s.steps);
    assert!((samples.last().unwrap().distance_m - s.distance_m).abs() < 1e-9);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lap.json")).unwrap()).unwrap();
    assert_eq!(json["end"], "laps_done");
    std::fs::remove_dir_all(&dir).ok();
}

/// Full throttle, wheel straight: the car misses the oval's first corner.
struct Straight;

impl Driver for Straight {
    fn act(&mut self, _: &Sim) -> Controls {
        Controls::new(1.0, 0.0)
    }
}

#[test]
fn a_drive_ends_when_the_car_leaves_the_track_or_runs_out_of_time() {
    let (t, spec) = (track("oval"), car());
    let limits = DriveLimits { laps: 1, max_lap_time_s: 60.0 };
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let s = drive(&mut sim, &mut Straight, &limits, None, |_, _| {}).unwrap();
    assert_ne!(s.end, DriveEnd::LapsDone, "{s:?}");
    assert!(s.failure(&limits).is_some() && !s.clean() && s.lap_times_s.is_empty(), "{s:?}");
    if s.end == DriveEnd::LeftTrack {
        assert!(s.end_track_pos.abs() > griplimit::driver::LEFT_TRACK_POS);
    }
    // the baseline driver, given 5 s for a lap of the oval
    let short = DriveLimits { laps: 1, max_lap_time_s: 5.0 };
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let mut driver = BaselineDriver::new(&t, &spec, BaselineConfig::default(), 9.81);
    let s = drive(&mut sim, &mut driver, &short, None, |_, _| {}).unwrap();
    assert_eq!(s.end, DriveEnd::LapTimeout);
    assert_eq!(s.failure(&short).unwrap(), "lap 1 not finished within 5 s");
    assert!((100..=101).contains(&s.steps), "{} steps of 0.05 s", s.steps);
}

#[test]
fn the_racing_driver_laps_the_oval_clean_and_faster_than_the_baseline() {
    let (t, spec) = (track("oval"), car());
    let limits = DriveLimits { laps: 2, max_lap_time_s: 120.0 };
    let mut laps = Vec::new();
    for kind in [DriverKind::Baseline, DriverKind::Racing] {
        let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
        let mut d = kind.make(&t, &spec, None, 9.81);
        let s = drive(&mut sim, d.as_mut(), &limits, None, |_, _| {}).unwrap();
        assert!(s.end == DriveEnd::LapsDone && s.clean(), "{kind:?}: {s:?}");
        laps.push(s.lap_times_s[1]);
    }
    // the racing driver's line and speed plan: the flying lap within 10 % of its own QSS plan
    let racing = RacingDriver::new(&t, &spec, RacingConfig::default(), 9.81);
    assert!(laps[1] < laps[0], "racing {} s against baseline {} s", laps[1], laps[0]);
    assert!(
        laps[1] < 1.10 * racing.plan.lap_time_s,
        "racing {} s against its plan {} s",
        laps[1],
        racing.plan.lap_time_s
    );
}

#[test]
fn driving_metrics_of_a_scripted_lap_match_the_hand_computed_ones() {
    use griplimit::sim::Sample;
    use griplimit::telemetry::driving_metrics;
    let spec = car();
    let (road, g, v) = (1.1, 9.81, 30.0);
    // the tire-implied bounds at 30 m/s on the flat, from the car file's numbers
    let m = spec.total_mass_kg();
    let c_down = 0.5
        * spec.aero.air_density_kg_m3
        * (spec.aero.downforce_area_front_m2 + spec.aero.downforce_area_rear_m2);
    let n = m * g + c_down * v * v;
    let ax_max = spec.tire.pacejka.peak_mu_x(n / 4.0, road) * n / m;
    let ay_max = spec.tire.pacejka.peak_mu_y(n / 4.0, road) * n / m;
    let r = spec.tire.radius_m;
    let roll = v / r;
    // 10 steps of 0.05 s: 4 at full throttle (one with a wheel spinning at slip 0.3), 2 braking
    // at 0.9·ax_max (one wheel locked at slip −0.5), 4 cornering at 0.5·ay_max at part throttle
    let mut samples =
        vec![Sample { speed_mps: v, vx_mps: v, wheel_radps: [roll; 4], ..Default::default() }];
    for k in 1..=10 {
        let mut s = Sample {
            time_s: 0.05 * k as f64,
            speed_mps: v,
            vx_mps: v,
            wheel_radps: [roll; 4],
            ..Default::default()
        };
        match k {
            1..=4 => {
                s.throttle = 1.0;
                s.ax_mps2 = 3.0;
                if k == 2 {
                    s.wheel_radps[2] = 1.3 * roll;
                }
            }
            5..=6 => {
                s.brake = 0.8;
                s.ax_mps2 = -0.9 * ax_max;
                if k == 5 {
                    s.wheel_radps[0] = 0.5 * roll;
                }
            }
            _ => {
                s.throttle = 0.5;
                s.ay_mps2 = -0.5 * ay_max;
            }
        }
        samples.push(s);
    }
    let d = driving_metrics(&samples, &spec, road, g);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    assert!(close(d.time_s, 0.5), "{d:?}");
    assert!(close(d.full_throttle_share, 0.4) && close(d.braking_share, 0.2), "{d:?}");
    assert!(close(d.peak_braking_mps2, 0.9 * ax_max) && close(d.mean_braking_mps2, 0.9 * ax_max));
    assert!(close(d.peak_braking_of_bound, 0.9), "{d:?}");
    // only the braking steps use ≥ 80 % of the ellipse (3/ax_max and 0.5 are below it)
    assert!(close(d.at_limit_share, 0.2), "{d:?}");
    assert!(close(d.peak_lateral_mps2, 0.5 * ay_max), "{d:?}");
    assert!(close(d.wheel_lock_s, 0.05) && close(d.wheel_spin_s, 0.05), "{d:?}");
}

#[test]
fn practice_keeps_its_fastest_held_run_and_its_margins_reproduce_the_lap() {
    use griplimit::driver::{PracticeConfig, practise};
    let (t, spec) = (track("oval"), car());
    let racing = RacingConfig::default();
    let cfg = PracticeConfig::default();
    let mut seen = Vec::new();
    let p = practise(&t, &spec, &SimConfig::default(), &racing, &cfg, |k, r| {
        seen.push((k, r.flying_lap_s))
    })
    .unwrap();
    assert!(!p.runs.is_empty() && p.runs.len() <= cfg.max_runs);
    assert_eq!(seen.len(), p.runs.len());
    // the first run is the driver's uniform margins, and the oval holds it
    let uniform = racing.uniform_margins(&t);
    assert_eq!(p.runs[0].margins, uniform);
    assert!(p.runs[0].held, "{:?}", p.runs[0]);
    // the kept run is held and no held run is faster
    let best = p.best_run();
    assert!(best.held && best.kept);
    for r in p.runs.iter().filter(|r| r.held) {
        assert!(r.objective_s() >= best.objective_s());
    }
    // a run that was not held has a corner not held, and practice moved on from its margins
    for (k, r) in p.runs.iter().enumerate().filter(|(_, r)| !r.held) {
        assert!(r.corners_held.iter().any(|h| !h) || r.end != DriveEnd::LapsDone, "{r:?}");
        if let Some(next) = p.runs.get(k + 1) {
            assert_ne!(next.margins, r.margins, "run {k} was not held, run {} repeats it", k + 1);
        }
    }
    // the sector times add up to the flying lap, which lies within a control step of its own
    let t_fly = best.flying_lap_s.unwrap();
    assert!((best.sector_times_s.iter().sum::<f64>() - t_fly).abs() < 1e-9);
    assert!(
        (t_fly - best.lap_times_s[1]).abs() <= 0.05 + 1e-9,
        "{t_fly} against {:?}",
        best.lap_times_s
    );
    // the kept margins, driven again, give the same laps (deterministic)
    let line = RacingDriver::plan_line(&t, &spec, &racing, 9.81);
    let mut d = RacingDriver::on_line(&t, &spec, racing, 9.81, line, &best.margins);
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let limits = DriveLimits { laps: 2, max_lap_time_s: 300.0 };
    let s = drive(&mut sim, &mut d, &limits, None, |_, _| {}).unwrap();
    assert_eq!(s.lap_times_s, best.lap_times_s);
    assert!(s.clean());
}

#[test]
fn higher_margins_in_one_corner_raise_the_plan_there_and_only_there() {
    let (t, spec) = (track("oval"), car());
    let racing = RacingConfig::default();
    let line = RacingDriver::plan_line(&t, &spec, &racing, 9.81);
    let uniform = racing.uniform_margins(&t);
    let mut bolder = uniform.clone();
    bolder.corners[0].lateral_fraction = 1.0;
    let a = RacingDriver::on_line(&t, &spec, racing.clone(), 9.81, line.clone(), &uniform);
    let b = RacingDriver::on_line(&t, &spec, racing.clone(), 9.81, line.clone(), &bolder);
    // the uniform margins are what RacingDriver::new plans with
    let c = RacingDriver::new(&t, &spec, racing, 9.81);
    assert_eq!(a.plan.v_mps, c.plan.v_mps);
    assert!(b.plan.lap_time_s < a.plan.lap_time_s);
    let first = &uniform.corners[0];
    let sector = griplimit::telemetry::Sector {
        name: String::new(),
        start_m: first.start_m,
        end_m: first.end_m,
    };
    for i in 0..line.s_m.len() {
        let (va, vb) = (a.plan.v_corner_mps[i], b.plan.v_corner_mps[i]);
        if sector.contains(line.track_s_m[i]) {
            assert!(vb >= va, "point {i}: {vb} below {va}");
        } else {
            assert_eq!(vb, va, "point {i} outside the corner's sector");
        }
    }
    // and the cornering limit in the corner's apex rises with the square root of the fraction
    let apex = (0..line.s_m.len())
        .filter(|&i| sector.contains(line.track_s_m[i]))
        .min_by(|&i, &j| a.plan.v_corner_mps[i].total_cmp(&a.plan.v_corner_mps[j]))
        .unwrap();
    let ratio = b.plan.v_corner_mps[apex] / a.plan.v_corner_mps[apex];
    // v² ∝ fraction with the load's rise with v² (downforce) making it a little more
    assert!(ratio >= (1.0f64 / 0.9).sqrt() - 1e-9 && ratio < 1.1, "{ratio}");
}

#[test]
fn corner_margins_survive_a_file_and_a_bad_file_names_row_and_field() {
    use griplimit::driver::CornerMargins;
    let t = track("oval");
    let dir = std::env::temp_dir().join(format!("griplimit-margins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut m = CornerMargins::uniform(&t, 0.9, 0.7, 0.2);
    m.corners[1].lateral_fraction = 0.95;
    m.corners[0].preview_s = 0.15;
    let p = dir.join("m.csv");
    m.save(&p).unwrap();
    assert_eq!(CornerMargins::load(&p, &t).unwrap(), m);
    let text = std::fs::read_to_string(&p).unwrap();
    let bad = |name: &str, body: String| {
        let q = dir.join(name);
        std::fs::write(&q, body).unwrap();
        CornerMargins::load(&q, &t).unwrap_err().to_string()
    };
    let e = bad("neg.csv", text.replacen("0.95", "-0.2", 1));
    assert!(
        e.contains("neg.csv") && e.contains("row 3 lateral_fraction") && e.contains("(0, 1.5]"),
        "{e}"
    );
    let e = bad("preview.csv", text.replacen(",0.15\n", ",-0.1\n", 1));
    assert!(
        e.contains("preview.csv") && e.contains("row 2 preview_s") && e.contains("[0, 2] s"),
        "{e}"
    );
    let e = bad("name.csv", text.replacen("turn2", "turn9", 1));
    assert!(e.contains("row 3 corner") && e.contains("expected corner turn2"), "{e}");
    let one_row: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
    let e = bad("short.csv", one_row);
    assert!(e.contains("1 rows, expected one per corner") && e.contains("(2)"), "{e}");
    let e = bad("text.csv", text.replacen("0.95", "fast", 1));
    assert!(e.contains("text.csv") && e.contains("expected a number"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn practice_from_cautious_margins_raises_them_and_laps_faster() {
    use griplimit::driver::{PracticeConfig, practise};
    let (t, spec) = (track("oval"), car());
    let racing = RacingConfig { grip_fraction: 0.8, ..RacingConfig::default() };
    let cfg = PracticeConfig::default();
    let p = practise(&t, &spec, &SimConfig::default(), &racing, &cfg, |_, _| {}).unwrap();
    let (first, best) = (&p.runs[0], p.best_run());
    assert!(first.held && best.held);
    assert!(best.objective_s() < first.objective_s() - 0.05, "{:?} against {:?}", best, first);
    // every corner's margin rose, by whole steps, and none beyond the cap
    for (b, f) in best.margins.corners.iter().zip(&first.margins.corners) {
        let steps = (b.lateral_fraction - f.lateral_fraction) / cfg.lateral_step;
        assert!(steps > 0.5 && (steps - steps.round()).abs() < 1e-6, "{b:?}");
        assert!(b.lateral_fraction <= cfg.max_fraction + 1e-12);
        assert_eq!(b.longitudinal_fraction, f.longitudinal_fraction);
    }
}

#[test]
fn on_a_generated_track_pure_pursuit_runs_wide_feedback_feedforward_does_not_and_practice_stays_clean()
 {
    use griplimit::driver::{PracticeConfig, Steering, practise};
    use griplimit::track::Track;
    use griplimit::track::generate::{GenerateOptions, generate};
    use std::sync::Arc;
    let spec = generate(&GenerateOptions { seed: 3, length_m: 3000.0, difficulty: 0.2 }).unwrap();
    let t = Arc::new(Track::build(spec, std::path::Path::new("generated")).unwrap());
    let car = car();
    let limits = DriveLimits { laps: 2, max_lap_time_s: 300.0 };
    let lap = |racing: RacingConfig| {
        let mut d = RacingDriver::new(&t, &car, racing, 9.81);
        let mut sim = Sim::new(t.clone(), &car, SimConfig::default(), StartState::at(0.0));
        drive(&mut sim, &mut d, &limits, None, |_, _| {}).unwrap()
    };
    // pure pursuit with the uniform margins leaves the road in a fast kink: it cuts inside the
    // line, on a tighter radius than the plan's
    let pursuit = RacingConfig { steering: Steering::PurePursuit, ..RacingConfig::default() };
    let s = lap(pursuit);
    assert!(!s.clean(), "{s:?}");
    // the default steering holds the line there
    let racing = RacingConfig::default();
    let s = lap(racing.clone());
    assert!(s.end == DriveEnd::LapsDone && s.clean(), "{s:?}");
    // practice raises the margins where they hold, and its kept lap is clean and reproduces
    let cfg = PracticeConfig { max_runs: 15, ..PracticeConfig::default() };
    let p = practise(&t, &car, &SimConfig::default(), &racing, &cfg, |_, _| {}).unwrap();
    let best = p.best_run();
    assert!(best.held, "{best:?}");
    assert!(best.objective_s() <= p.runs[0].objective_s());
    let mut d = p.driver(&t, &car, racing, 9.81);
    let mut sim = Sim::new(t.clone(), &car, SimConfig::default(), StartState::at(0.0));
    let s = drive(&mut sim, &mut d, &limits, None, |_, _| {}).unwrap();
    assert!(s.end == DriveEnd::LapsDone && s.clean(), "{s:?}");
    assert_eq!(s.lap_times_s, best.lap_times_s);
}

/// Distance from `p` to the closed polyline `line` (m).
fn distance_to_line(line: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = line.len();
    (0..n)
        .map(|i| {
            let (a, b) = (line[i], line[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy).max(1e-12))
                .clamp(0.0, 1.0);
            (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn both_steering_laws_lap_the_oval_clean_and_feedback_feedforward_holds_the_line_closer() {
    use griplimit::driver::Steering;
    let (t, spec) = (track("oval"), car());
    let limits = DriveLimits { laps: 2, max_lap_time_s: 120.0 };
    let mut rms_m = Vec::new();
    for steering in [Steering::PurePursuit, Steering::FeedbackFeedforward] {
        let racing = RacingConfig { steering, ..RacingConfig::default() };
        let mut d = RacingDriver::new(&t, &spec, racing, 9.81);
        let line = d.line.xy_m.clone();
        let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
        let (mut sq, mut n) = (0.0, 0);
        let s = drive(&mut sim, &mut d, &limits, None, |smp, _| {
            if smp.lap == 2 {
                sq += distance_to_line(&line, [smp.x_m, smp.y_m]).powi(2);
                n += 1;
            }
        })
        .unwrap();
        assert!(s.end == DriveEnd::LapsDone && s.clean(), "{steering:?}: {s:?}");
        rms_m.push((sq / n as f64).sqrt());
    }
    // pure pursuit cuts inside the line's corners by its look-ahead; the curvature feed-forward
    // with the lateral error's feedback follows it
    assert!(rms_m[1] < 0.6 * rms_m[0], "rms distance to the line {rms_m:?} m");
}

#[test]
fn practice_moves_the_preview_only_once_the_lateral_margins_are_fixed() {
    use griplimit::driver::{PracticeConfig, practise};
    let (t, spec) = (track("oval"), car());
    let racing = RacingConfig::default();
    let cfg = PracticeConfig::default();
    let p = practise(&t, &spec, &SimConfig::default(), &racing, &cfg, |_, _| {}).unwrap();
    let moved = |r: &griplimit::driver::PracticeRun| {
        r.margins.corners.iter().any(|c| c.preview_s != racing.preview_s)
    };
    let k = p.runs.iter().position(moved).expect("practice tried a shorter preview");
    assert!(k > 0);
    let lateral = |r: &griplimit::driver::PracticeRun| -> Vec<f64> {
        r.margins.corners.iter().map(|c| c.lateral_fraction).collect()
    };
    for r in &p.runs[k..] {
        assert_eq!(lateral(r), lateral(&p.runs[k]), "the lateral margins moved after the preview");
        for c in &r.margins.corners {
            let steps = (racing.preview_s - c.preview_s) / cfg.preview_step_s;
            assert!((steps - steps.round()).abs() < 1e-6 && c.preview_s >= 0.0, "{c:?}");
        }
    }
    // the lateral phase's fastest held run is where the preview's practice started from
    let best_before = (0..k)
        .filter(|&i| p.runs[i].held)
        .min_by(|&i, &j| p.runs[i].objective_s().total_cmp(&p.runs[j].objective_s()))
        .unwrap();
    assert_eq!(lateral(&p.runs[k]), lateral(&p.runs[best_before]));
}

#[test]
fn the_recorded_racing_lap_of_brondehach_reproduces_from_its_margins() {
    use griplimit::driver::CornerMargins;
    let (t, spec) = (track("brondehach"), car());
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/runs/racing_driver_brondehach");
    let margins = CornerMargins::load(&dir.join("margins.csv"), &t).unwrap();
    let racing = RacingConfig::default();
    let line = RacingDriver::plan_line(&t, &spec, &racing, 9.81);
    let mut d = RacingDriver::on_line(&t, &spec, racing, 9.81, line, &margins);
    let mut sim = Sim::new(t.clone(), &spec, SimConfig::default(), StartState::at(0.0));
    let limits = DriveLimits { laps: 2, max_lap_time_s: 300.0 };
    let s = drive(&mut sim, &mut d, &limits, None, |_, _| {}).unwrap();
    // the lap docs/car.md and README report (`drive --driver racing --practice 40` writes these
    // margins with `--save-margins`; after a change to the car or the driver, practise again)
    assert!(s.end == DriveEnd::LapsDone && s.clean(), "{s:?}");
    assert!((s.lap_times_s[1] - 80.80).abs() < 1e-6, "flying lap {:?}", s.lap_times_s);
}
