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
    let mut rec = Recorder::create(&dir.join("lap")).unwrap();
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
