//! The SCR sensors of one car, computed from the simulator.
//!
//! Conventions of the stock server (`scr_server`'s `sensors.cpp`, the competition manual): sensor
//! angles are measured from the car's axis, positive clockwise (to the right); a range finder
//! returns the distance to the road edge along its ray in the track plane, at most
//! [`RANGE_M`], and all of them read −1 while the car is off the road; the 36 opponent sectors
//! span −180° … +180° clockwise from straight behind, 10° each.

use super::protocol::{RANGE_FINDERS, SensorMessage};
use crate::sim::CarView;
use crate::track::wrap_angle;

/// Range of the range finders and the opponent sensors, m.
pub const RANGE_M: f64 = 200.0;
/// Step of the range-finder march along its ray before the edge is refined by bisection, m.
const MARCH_STEP_M: f64 = 2.0;

/// Distance along the ray at `bearing_rad` (world, counter-clockwise from +x) from the car to the
/// road edge, m (at most [`RANGE_M`]).
pub fn range_to_edge(car: &CarView<'_>, bearing_rad: f64) -> f64 {
    let p0 = car.position();
    let (sb, cb) = bearing_rad.sin_cos();
    let track = car.track;
    let on_road = |d: f64, hint: f64| {
        let p = [p0[0] + cb * d, p0[1] + sb * d, p0[2]];
        let c = track.project(p, Some(hint));
        (c.track_pos.abs() <= 1.0, c.s_m)
    };
    let mut hint = car.odometer.s_m;
    let mut inside = 0.0;
    let mut d = MARCH_STEP_M;
    while d <= RANGE_M {
        let (ok, s) = on_road(d, hint);
        if !ok {
            // the edge lies between `inside` and `d`
            let (mut lo, mut hi) = (inside, d);
            for _ in 0..12 {
                let mid = 0.5 * (lo + hi);
                if on_road(mid, hint).0 { lo = mid } else { hi = mid }
            }
            return 0.5 * (lo + hi);
        }
        inside = d;
        hint = s;
        d += MARCH_STEP_M;
    }
    RANGE_M
}

/// The sensors of car `me` among `cars` (the others are its opponents), for range finders at
/// `angles_deg` and the focus sensors around `focus_deg` (both positive clockwise from the car's
/// axis); `progress_m` is each car's distance in the race (ahead of the start line), m, which
/// orders the race positions.
pub fn read(
    cars: &[CarView<'_>],
    progress_m: &[f64],
    me: usize,
    angles_deg: &[f64; RANGE_FINDERS],
    focus_deg: f64,
) -> SensorMessage {
    let car = &cars[me];
    let smp = car.sample();
    let coord = car.coord();
    let yaw = car.yaw_rad();
    let on_road = coord.track_pos.abs() <= 1.0;
    let track_m = std::array::from_fn(|i| {
        if on_road { range_to_edge(car, yaw - angles_deg[i].to_radians()) } else { -1.0 }
    });
    let mut opponents_m = [RANGE_M; 36];
    let p = car.position();
    for (j, other) in cars.iter().enumerate() {
        if j == me {
            continue;
        }
        let q = other.position();
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let dist = dx.hypot(dy);
        if dist >= RANGE_M {
            continue;
        }
        // clockwise angle from the car's axis, in [−π, π)
        let cw = -wrap_angle(dy.atan2(dx) - yaw);
        let k = (((cw + std::f64::consts::PI) / 10f64.to_radians()).floor() as usize).min(35);
        opponents_m[k] = opponents_m[k].min(dist);
    }
    let ahead = (0..cars.len()).filter(|&j| j != me && progress_m[j] > progress_m[me]);
    let (_, vb) = car.car.velocity(car.world);
    let ground = car.track.surface_point(coord.s_m, coord.lateral_m, true);
    SensorMessage {
        angle_rad: car.heading_error_rad(),
        cur_lap_time_s: car.cur_lap_time_s(),
        damage: car.car.damage,
        dist_from_start_m: car.odometer.s_m,
        dist_raced_m: car.odometer.distance_m,
        fuel_l: car.car.fuel_l,
        gear: smp.gear as i32,
        last_lap_time_s: car.odometer.laps.last().copied().unwrap_or(0.0),
        opponents_m,
        race_pos: 1 + ahead.count(),
        rpm: smp.rpm,
        speed_kmh: [vb[0] * 3.6, vb[1] * 3.6, vb[2] * 3.6],
        track_m,
        track_pos: coord.track_pos,
        wheel_spin_radps: smp.wheel_radps,
        z_m: p[2] - ground[2],
        // the stock server's five focus rays 1° apart, answered only within ±90° and on the road
        focus_m: std::array::from_fn(|k| {
            if on_road && focus_deg.abs() <= 90.0 {
                range_to_edge(car, yaw - (focus_deg + k as f64 - 2.0).to_radians())
            } else {
                -1.0
            }
        }),
        image_rgb: None,
    }
}
