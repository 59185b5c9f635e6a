//! Lap plots in the paper's layout: driver inputs, speed with the four wheel speeds, track position,
//! the g-g diagram and the trajectory over the track map, against distance; and laps overlaid with
//! the time difference, the signal racing drivers use.

use super::{Panel, Series, save};
use crate::config::ConfigError;
use crate::sim::Sample;
use crate::telemetry::read_rows;
use crate::track::Track;
use serde::Deserialize;
use std::path::Path;

/// Road edges of `track` as two series (for maps).
fn edges(track: &Track) -> [Series; 2] {
    let side = |sign: f64| {
        let pts = (0..=track.samples.len())
            .step_by(4)
            .map(|i| track.samples[i % track.samples.len()])
            .map(|s| {
                (
                    s.pos_m[0] - sign * s.half_width_m * s.heading_rad.sin(),
                    s.pos_m[1] + sign * s.half_width_m * s.heading_rad.cos(),
                )
            })
            .collect();
        Series::line("", 6, pts)
    };
    [side(1.0), side(-1.0)]
}

/// One episode: six panels against lap distance (and the g-g diagram and map).
pub fn episode(
    samples: &[Sample],
    track: &Track,
    wheel_radius_m: f64,
    path: &Path,
) -> std::io::Result<()> {
    let d: Vec<f64> = samples.iter().map(|s| s.distance_m).collect();
    let xy = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().zip(&d).map(|(s, &x)| (x, f(s))).collect()
    };
    let steer = Panel::new("Steering", "distance (m)", "steer (−1 right … +1 left)")
        .with(Series::line("", 0, xy(&|s| s.steer)));
    let pedals = Panel {
        y_range: Some((-1.1, 1.1)),
        ..Panel::new("Throttle / brake", "distance (m)", "+1 full throttle, −1 full brake")
    }
    .with(Series::line("", 1, xy(&|s| s.throttle - s.brake)));
    let mut speed = Panel::new("Speed and wheel speeds", "distance (m)", "speed (km/h)");
    for (w, name) in ["FL", "FR", "RL", "RR"].iter().enumerate() {
        speed.series.push(Series::line(
            format!("wheel {name}"),
            2 + w,
            xy(&|s| s.wheel_radps[w] * wheel_radius_m * 3.6),
        ));
    }
    speed.series.push(Series::line("vehicle", 0, xy(&|s| s.speed_mps * 3.6)));
    let tp = Panel {
        y_range: Some((-1.3, 1.3)),
        ..Panel::new("Track position", "distance (m)", "+1 left edge, −1 right edge")
    }
    .with(Series::line("", 0, xy(&|s| s.track_pos)));
    let mut gg =
        Panel::new("g-g diagram", "lateral acceleration (g)", "longitudinal acceleration (g)")
            .with(Series::points(
                "",
                0,
                samples.iter().map(|s| (s.ay_mps2 / 9.81, s.ax_mps2 / 9.81)).collect(),
            ));
    gg.equal_aspect = true;
    let [l, r] = edges(track);
    let mut map = Panel::new("Trajectory", "x (m)", "y (m)").with(l).with(r).with(Series::line(
        "car",
        1,
        samples.iter().map(|s| (s.x_m, s.y_m)).collect(),
    ));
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

/// A reference lap drawn beside driven ones (the QSS speed profile): speed against lap distance
/// (km/h) and its g-g points (lateral, longitudinal, g).
pub struct ReferenceLap {
    pub name: String,
    pub speed_kmh: Vec<(f64, f64)>,
    pub gg_g: Vec<(f64, f64)>,
    /// The lap's length along the centreline, m: the profile repeats with it.
    pub track_length_m: f64,
}

impl ReferenceLap {
    /// The speed profile against the distance axis of a drive that began at lap distance
    /// `start_s_m` and ran `end_m` metres: lap distance s is drawn at (s − start) mod L + k·L for
    /// each lap k the drive covers (a standing and a flying lap show the profile twice).
    pub fn speed_along(&self, start_s_m: f64, end_m: f64) -> Vec<(f64, f64)> {
        let l = self.track_length_m;
        let laps = (end_m / l).ceil().max(1.0) as usize;
        let mut pts: Vec<(f64, f64)> = (0..laps)
            .flat_map(|k| {
                self.speed_kmh
                    .iter()
                    .map(move |&(s, v)| ((s - start_s_m).rem_euclid(l) + k as f64 * l, v))
            })
            .filter(|&(x, _)| x <= end_m)
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts
    }
}

/// Laps overlaid: speed, time difference to the first, throttle/brake, track position against
/// distance, and the g-g diagram; with `reference`, its speed profile and g-g points too.
pub fn compare(
    laps: &[(String, Vec<Sample>)],
    reference: Option<&ReferenceLap>,
    path: &Path,
) -> std::io::Result<()> {
    let mut speed = Panel::new("Speed", "distance (m)", "speed (km/h)");
    let mut pedals = Panel {
        y_range: Some((-1.1, 1.1)),
        ..Panel::new("Throttle / brake", "distance (m)", "+1 full throttle, −1 full brake")
    };
    let mut tp = Panel {
        y_range: Some((-1.3, 1.3)),
        ..Panel::new("Track position", "distance (m)", "+1 left edge, −1 right edge")
    };
    let mut delta =
        Panel::new(format!("Time difference to {}", laps[0].0), "distance (m)", "Δt (s, + slower)");
    let mut gg =
        Panel::new("g-g diagram", "lateral acceleration (g)", "longitudinal acceleration (g)");
    gg.equal_aspect = true;
    let (name0, ref0) = (&laps[0].0, &laps[0].1);
    let end = laps
        .iter()
        .map(|(_, s)| s.last().map(|x| x.distance_m).unwrap_or(0.0))
        .fold(f64::MAX, f64::min);
    for (c, (name, s)) in laps.iter().enumerate() {
        let xy = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
            s.iter().map(|q| (q.distance_m, f(q))).collect()
        };
        speed.series.push(Series::line(name.clone(), c, xy(&|q| q.speed_mps * 3.6)));
        pedals.series.push(Series::line(name.clone(), c, xy(&|q| q.throttle - q.brake)));
        tp.series.push(Series::line(name.clone(), c, xy(&|q| q.track_pos)));
        gg.series.push(Series::points(
            name.clone(),
            c,
            s.iter().map(|q| (q.ay_mps2 / 9.81, q.ax_mps2 / 9.81)).collect(),
        ));
        if c > 0 {
            let pts: Vec<(f64, f64)> = (0..(end / 2.0) as usize)
                .filter_map(|k| {
                    let x = k as f64 * 2.0;
                    Some((x, time_at(s, x)? - time_at(ref0, x)?))
                })
                .collect();
            delta.series.push(Series::line(format!("{name} − {name0}"), c, pts));
        }
    }
    if let Some(r) = reference {
        let c = laps.len();
        let start_s_m = ref0.first().map(|q| q.s_m).unwrap_or(0.0);
        let longest = laps
            .iter()
            .map(|(_, s)| s.last().map(|x| x.distance_m).unwrap_or(0.0))
            .fold(0.0, f64::max);
        speed.series.push(Series::line(r.name.clone(), c, r.speed_along(start_s_m, longest)));
        gg.series.push(Series::points(r.name.clone(), c, r.gg_g.clone()));
    }
    save(path, 1600, 1800, 3, 2, &[speed, delta, pedals, tp, gg])
}

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Data(#[from] ConfigError),
    #[error("cannot write the plot: {0}")]
    Write(#[from] std::io::Error),
}

/// The columns of a run's `progress.csv` that the learning plot draws (the csv crate matches them
/// by name; the others are skipped).
#[derive(Debug, Clone, Copy, Deserialize)]
struct LearningRow {
    global_step: f64,
    test_distance_m: f64,
    test_lap_time_s: f64,
    /// Wall time of the update's test episode, s: 0 when none ran.
    test_s: f64,
    mean_return: f64,
    mean_distance_m: f64,
    policy_loss: f64,
    value_loss: f64,
    entropy: f64,
    approx_kl: f64,
    clip_frac: f64,
    explained_variance: f64,
    steps_per_s: f64,
    /// Absent from files begun by older builds: NaN, not drawn.
    #[serde(default = "f64_nan")]
    action_out_of_bound_share: f64,
}

fn f64_nan() -> f64 {
    f64::NAN
}

/// The learning plot of a run folder (its `progress.csv`): distance reached by the test episodes
/// against training steps (the paper's top graph), test lap time, returns, losses, steps per second.
pub fn learning(run_dir: &Path, path: &Path) -> Result<(), PlotError> {
    let file = run_dir.join("progress.csv");
    let rows: Vec<LearningRow> = read_rows(&file)?;
    if rows.is_empty() {
        return Err(ConfigError::new(&file, "", "no data rows yet").into());
    }
    let xy = |f: fn(&LearningRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.global_step, f(r))).filter(|p| p.1.is_finite()).collect()
    };
    // every row repeats the latest test's result: mark a lap once, on the update whose test ran
    let laps: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.test_lap_time_s.is_finite() && r.test_s > 1e-4)
        .map(|r| (r.global_step, r.test_lap_time_s))
        .collect();
    let mut panels = vec![
        Panel::new("Distance reached by the test episode", "training steps", "distance (m)")
            .with(Series::line("", 0, xy(|r| r.test_distance_m))),
        Panel::new("Lap time of the test episode", "training steps", "lap time (s)")
            .with(Series::points("", 1, laps)),
        Panel::new("Training episodes", "training steps", "return / distance (m)")
            .with(Series::line("mean return", 0, xy(|r| r.mean_return)))
            .with(Series::line("mean distance (m)", 2, xy(|r| r.mean_distance_m))),
        Panel::new("Losses", "training steps", "value")
            .with(Series::line("policy", 0, xy(|r| r.policy_loss)))
            .with(Series::line("value", 1, xy(|r| r.value_loss)))
            .with(Series::line("entropy", 2, xy(|r| r.entropy))),
        Panel::new("Diagnostics", "training steps", "value")
            .with(Series::line("approx KL ×100", 3, xy(|r| 100.0 * r.approx_kl)))
            .with(Series::line("clip fraction", 4, xy(|r| r.clip_frac)))
            .with(Series::line("explained variance", 5, xy(|r| r.explained_variance)))
            .with(Series::line(
                "raw actions beyond the bound (share)",
                6,
                xy(|r| r.action_out_of_bound_share),
            )),
        Panel::new("Speed", "training steps", "steps per second").with(Series::line(
            "",
            0,
            xy(|r| r.steps_per_s),
        )),
    ];
    // where the training episodes ended, from `episodes.csv` (runs of builds before it have none;
    // it is empty until an episode has ended)
    let episodes = run_dir.join("episodes.csv");
    if std::fs::metadata(&episodes).is_ok_and(|m| m.len() > 0) {
        let ends: Vec<EndRow> = read_rows(&episodes)?;
        let at = |keep: fn(&str) -> bool| -> Vec<(f64, f64)> {
            ends.iter().filter(|e| keep(&e.end)).map(|e| (e.global_step, e.end_s_m)).collect()
        };
        let failed = |e: &str| !matches!(e, "finished" | "truncated" | "low_progress");
        panels.push(
            Panel::new("Where the training episodes ended", "training steps", "lap distance (m)")
                .with(Series::points(
                    "off the road, turned back, damaged, backwards",
                    1,
                    at(failed),
                ))
                .with(Series::points("low progress", 3, at(|e| e == "low_progress"))),
        );
        save(path, 1600, 2000, 4, 2, &panels)?;
    } else {
        save(path, 1600, 1500, 3, 2, &panels)?;
    }
    Ok(())
}

/// The columns of a run's `episodes.csv` that its learning plot draws.
#[derive(Debug, Clone, Deserialize)]
struct EndRow {
    global_step: f64,
    end_s_m: f64,
    end: String,
}

/// The columns of an imitation run's `imitation.csv` that its plot draws.
#[derive(Debug, Clone, Deserialize)]
struct RoundPlotRow {
    round: f64,
    expert_share: f64,
    mean_distance_m: f64,
    loss_new: f64,
    loss: f64,
    test_distance_m: f64,
    test_lap_time_s: Option<f64>,
}

/// The plot of an imitation run folder (its `imitation.csv`), by round: the test episode's distance
/// and lap time, the error against the expert (on the new data before the fit, and after
/// it), and the share of steps the expert drove with the round's episodes' mean distance.
pub fn imitation(run_dir: &Path, path: &Path) -> Result<(), PlotError> {
    let file = run_dir.join("imitation.csv");
    let rows: Vec<RoundPlotRow> = read_rows(&file)?;
    if rows.is_empty() {
        return Err(ConfigError::new(&file, "", "no data rows yet").into());
    }
    let xy = |f: fn(&RoundPlotRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (r.round, f(r))).filter(|p| p.1.is_finite()).collect()
    };
    let laps = rows.iter().filter_map(|r| r.test_lap_time_s.map(|t| (r.round, t))).collect();
    let panels = [
        Panel::new("Distance reached by the test episode", "round", "distance (m)")
            .with(Series::line("", 0, xy(|r| r.test_distance_m))),
        Panel::new("Lap time of the test episode", "round", "lap time (s)")
            .with(Series::points("", 1, laps)),
        Panel::new("Error against the expert", "round", "squared error / labels' variance")
            .with(Series::line("on the round's new data, before the fit", 0, xy(|r| r.loss_new)))
            .with(Series::line("after the fit (last epoch)", 1, xy(|r| r.loss))),
        Panel::new("Collection", "round", "share / distance (km)")
            .with(Series::line("expert's share of the steps", 2, xy(|r| r.expert_share)))
            .with(Series::line("episodes' mean distance (km)", 3, xy(|r| r.mean_distance_m / 1e3))),
    ];
    save(path, 1600, 1000, 2, 2, &panels)?;
    Ok(())
}
