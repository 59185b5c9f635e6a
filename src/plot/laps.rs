//! Lap plots in the paper's layout: driver inputs, speed with the four wheel speeds, track position,
//! the g-g diagram and the trajectory over the track map, against distance; and laps overlaid with
//! the time difference, the signal racing drivers use.

use super::{Panel, Series, save};
use crate::telemetry::Sample;
use crate::track::Track;
use std::path::Path;

/// Road edges of `track` as two series (for maps).
fn edges(track: &Track) -> [Series; 2] {
    let side = |sign: f64| {
        let pts = (0..=track.samples.len()).step_by(4).map(|i| track.samples[i % track.samples.len()]).map(|s| (s.pos_m[0] - sign * s.half_width_m * s.heading_rad.sin(), s.pos_m[1] + sign * s.half_width_m * s.heading_rad.cos())).collect();
        Series::line("", 6, pts)
    };
    [side(1.0), side(-1.0)]
}

/// One episode: six panels against lap distance (and the g-g diagram and map).
pub fn episode(samples: &[Sample], track: &Track, wheel_radius_m: f64, path: &Path) -> std::io::Result<()> {
    let d: Vec<f64> = samples.iter().map(|s| s.distance_m).collect();
    let xy = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> { samples.iter().zip(&d).map(|(s, &x)| (x, f(s))).collect() };
    let steer = Panel::new("Steering", "distance (m)", "steer (−1 right … +1 left)").with(Series::line("", 0, xy(&|s| s.steer)));
    let pedals = Panel { y_range: Some((-1.1, 1.1)), ..Panel::new("Throttle / brake", "distance (m)", "+1 full throttle, −1 full brake") }.with(Series::line("", 1, xy(&|s| s.throttle - s.brake)));
    let mut speed = Panel::new("Speed and wheel speeds", "distance (m)", "speed (km/h)");
    for (w, name) in ["FL", "FR", "RL", "RR"].iter().enumerate() {
        speed.series.push(Series::line(format!("wheel {name}"), 2 + w, xy(&|s| s.wheel_radps[w] * wheel_radius_m * 3.6)));
    }
    speed.series.push(Series::line("vehicle", 0, xy(&|s| s.speed_mps * 3.6)));
    let tp = Panel { y_range: Some((-1.3, 1.3)), ..Panel::new("Track position", "distance (m)", "+1 left edge, −1 right edge") }.with(Series::line("", 0, xy(&|s| s.track_pos)));
    let mut gg = Panel::new("g-g diagram", "lateral acceleration (g)", "longitudinal acceleration (g)").with(Series::points("", 0, samples.iter().map(|s| (s.ay_mps2 / 9.81, s.ax_mps2 / 9.81)).collect()));
    gg.equal_aspect = true;
    let [l, r] = edges(track);
    let mut map = Panel::new("Trajectory", "x (m)", "y (m)").with(l).with(r).with(Series::line("car", 1, samples.iter().map(|s| (s.x_m, s.y_m)).collect()));
    map.equal_aspect = true;
    save(path, 1600, 1500, 3, 2, &[steer, pedals, speed, tp, gg, map])
}

/// Time at which each lap reached distance `x` (linear between samples), s from its start.
fn time_at(samples: &[Sample], x: f64) -> Option<f64> {
    let t0 = samples.first()?.time_s;
    let i = samples.partition_point(|s| s.distance_m < x);
    if i == 0 || i >= samples.len() {
        return None;
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let f = (x - a.distance_m) / (b.distance_m - a.distance_m).max(1e-9);
    Some(a.time_s + f * (b.time_s - a.time_s) - t0)
}

/// Two or more laps overlaid against distance, with the time difference to the first.
pub fn compare(laps: &[(String, Vec<Sample>)], path: &Path) -> std::io::Result<()> {
    let mut speed = Panel::new("Speed", "distance (m)", "speed (km/h)");
    let mut pedals = Panel { y_range: Some((-1.1, 1.1)), ..Panel::new("Throttle / brake", "distance (m)", "+1 full throttle, −1 full brake") };
    let mut tp = Panel { y_range: Some((-1.3, 1.3)), ..Panel::new("Track position", "distance (m)", "+1 left edge, −1 right edge") };
    let mut delta = Panel::new(format!("Time difference to {}", laps[0].0), "distance (m)", "Δt (s, + slower)");
    let (name0, ref0) = (&laps[0].0, &laps[0].1);
    let end = laps.iter().map(|(_, s)| s.last().map(|x| x.distance_m).unwrap_or(0.0)).fold(f64::MAX, f64::min);
    for (c, (name, s)) in laps.iter().enumerate() {
        let xy = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> { s.iter().map(|q| (q.distance_m, f(q))).collect() };
        speed.series.push(Series::line(name.clone(), c, xy(&|q| q.speed_mps * 3.6)));
        pedals.series.push(Series::line(name.clone(), c, xy(&|q| q.throttle - q.brake)));
        tp.series.push(Series::line(name.clone(), c, xy(&|q| q.track_pos)));
        if c > 0 {
            let pts: Vec<(f64, f64)> = (0..(end / 2.0) as usize).filter_map(|k| {
                let x = k as f64 * 2.0;
                Some((x, time_at(s, x)? - time_at(ref0, x)?))
            }).collect();
            delta.series.push(Series::line(format!("{name} − {name0}"), c, pts));
        }
    }
    save(path, 1600, 1200, 2, 2, &[speed, delta, pedals, tp])
}
