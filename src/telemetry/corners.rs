//! Time lost per corner: a lap cut into one sector per corner (from the middle of the straight
//! before it to the middle of the straight after it, so each sector holds the braking zone, the
//! corner and its exit), and the lap's time in each sector against a reference lap's (the QSS
//! speed profile). The sectors tile the lap, so the losses add up to the whole lap's.

use crate::sim::Sample;
use crate::track::{SegmentKind, Track};
use serde::Serialize;

/// One corner's sector of the lap, lap distances in m (`start_m > end_m` when it spans the start
/// line).
#[derive(Debug, Clone, PartialEq)]
pub struct Sector {
    /// The names of the corner's curve segments (`first` or `first–last`).
    pub name: String,
    pub start_m: f64,
    pub end_m: f64,
}

impl Sector {
    /// Whether lap distance `s_m` (m, in [0, track length)) lies in the sector.
    pub fn contains(&self, s_m: f64) -> bool {
        if self.start_m <= self.end_m {
            (self.start_m..self.end_m).contains(&s_m)
        } else {
            s_m >= self.start_m || s_m < self.end_m
        }
    }
}

/// The time of a lap in one sector against the reference's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerLoss {
    pub corner: String,
    pub start_m: f64,
    pub end_m: f64,
    pub time_s: f64,
    pub reference_s: f64,
    /// `time_s − reference_s`: positive where the lap is slower.
    pub loss_s: f64,
}

/// The track's corners (runs of consecutive curve segments) and their sectors, which run between
/// the middles of the straights (runs of consecutive straight segments) around them; a track
/// without a straight is one sector.
pub fn corner_sectors(track: &Track) -> Vec<Sector> {
    // runs of segments of one kind (straight or curve), starting at a straight
    let segs = &track.segments;
    let straight = |k: usize| segs[k].kind == SegmentKind::Straight;
    let n = segs.len();
    let Some(s0) = (0..n).find(|&k| straight(k) && !straight((k + n - 1) % n)) else {
        return vec![Sector { name: "lap".into(), start_m: 0.0, end_m: track.length_m }];
    };
    // (straight, start along the walk from s0, length, names)
    let mut runs: Vec<(bool, f64, f64, Vec<&str>)> = Vec::new();
    let mut along = 0.0;
    for j in 0..n {
        let k = (s0 + j) % n;
        match runs.last_mut() {
            Some(r) if r.0 == straight(k) => {
                r.2 += segs[k].length_m;
                r.3.push(&segs[k].name);
            }
            _ => runs.push((straight(k), along, segs[k].length_m, vec![&segs[k].name])),
        }
        along += segs[k].length_m;
    }
    let base = segs[s0].s_start_m;
    let at = |x: f64| (base + x).rem_euclid(track.length_m);
    // the straights' middles, the first one again after the last
    let mids: Vec<f64> = runs.iter().filter(|r| r.0).map(|r| r.1 + 0.5 * r.2).collect();
    let corners: Vec<&(bool, f64, f64, Vec<&str>)> = runs.iter().filter(|r| !r.0).collect();
    corners
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let name = match c.3.as_slice() {
                [one] => one.to_string(),
                [a, .., b] => format!("{a}–{b}"),
                [] => unreachable!("a run has a segment"),
            };
            let end = mids.get(i + 1).copied().unwrap_or(mids[0] + along);
            Sector { name, start_m: at(mids[i]), end_m: at(end) }
        })
        .collect()
}

/// Time at lap distance `x` (m) on a lap given as (lap distance, time) pairs in driving order:
/// linear between the first pair at or beyond `x` and the one before it.
fn time_at(trace: &[(f64, f64)], x: f64) -> f64 {
    let i = trace.partition_point(|p| p.0 < x);
    if i == 0 {
        return trace[0].1;
    }
    if i >= trace.len() {
        return trace[trace.len() - 1].1;
    }
    let (a, b) = (trace[i - 1], trace[i]);
    if b.0 > a.0 { a.1 + (x - a.0) / (b.0 - a.0) * (b.1 - a.1) } else { b.1 }
}

/// Time in a sector of a lap given as (lap distance, time) pairs from 0 to `length_m`.
fn sector_time(trace: &[(f64, f64)], s: &Sector, length_m: f64) -> f64 {
    if s.start_m <= s.end_m {
        time_at(trace, s.end_m) - time_at(trace, s.start_m)
    } else {
        // across the start line: the end of the lap, then its beginning
        time_at(trace, length_m) - time_at(trace, s.start_m) + time_at(trace, s.end_m)
            - time_at(trace, 0.0)
    }
}

/// Where a lap's samples start: the lap distance of the lap's start point (m, from the first
/// sample's lap distance less the distance driven to it since the lap began) and the distance
/// driven from that point to the first sample (m). `lap_from_m` is the odometer reading
/// (`Sample::distance_m`) at which the lap began: 0 for an episode's first lap, where its
/// start point is the episode's, or the reading at a later lap's start (a flying lap's).
fn lap_origin(first: &Sample, lap_from_m: f64, length_m: f64) -> (f64, f64) {
    let driven = first.distance_m - lap_from_m;
    ((first.s_m - driven).rem_euclid(length_m), driven)
}

/// The lap distance (m) at which a lap given by its control steps starts (`lap_from_m` as for
/// [`corner_losses`]): the start line for a lap from the line, anywhere for an episode with a
/// random start or a flying lap after one.
pub fn lap_start_m(samples: &[Sample], lap_from_m: f64, length_m: f64) -> Option<f64> {
    samples.first().map(|f| lap_origin(f, lap_from_m, length_m).0)
}

/// The losses per corner of one lap against `reference` ((lap distance, time) pairs of the
/// reference lap from 0 to `length_m`, the time at `length_m` its lap time). `samples` are the
/// lap's control steps in driving order, from the lap's start point (the start line, or anywhere
/// on the track for an episode with a random start) to one lap of distance driven
/// (`Sample::distance_m`) after `lap_from_m`, the odometer reading at which the lap began (0
/// for an episode's first lap; a flying lap's start, [`super::laps::LapSplit`]). The lap is cut
/// where it started: the sector holding its start point gets the lap's last metres and its
/// first ones.
pub fn corner_losses(
    samples: &[Sample],
    lap_from_m: f64,
    track: &Track,
    reference: &[(f64, f64)],
) -> Vec<CornerLoss> {
    if reference.len() < 2 {
        return Vec::new();
    }
    sector_times(samples, lap_from_m, track)
        .into_iter()
        .map(|(s, time_s)| {
            let reference_s = sector_time(reference, &s, track.length_m);
            CornerLoss {
                corner: s.name,
                start_m: s.start_m,
                end_m: s.end_m,
                time_s,
                reference_s,
                loss_s: time_s - reference_s,
            }
        })
        .collect()
}

/// The time one lap (its control steps and `lap_from_m`, as for [`corner_losses`]) spent in each corner's sector,
/// s, in the order of [`corner_sectors`]; times between samples are interpolated, so they add up
/// to the lap time without the control step's rounding. Empty for fewer than two samples.
pub fn sector_times(samples: &[Sample], lap_from_m: f64, track: &Track) -> Vec<(Sector, f64)> {
    if samples.len() < 2 {
        return Vec::new();
    }
    let length_m = track.length_m;
    let (first, last) = (&samples[0], &samples[samples.len() - 1]);
    // distance driven from the start point (0) to the lap's end (length_m), and the times the lap
    // passed both, from the first and last samples at their speeds
    let (origin_m, first_driven_m) = lap_origin(first, lap_from_m, length_m);
    let driven = |s: &Sample| first_driven_m + (s.distance_m - first.distance_m);
    let t0 = first.time_s - first_driven_m / first.speed_mps.max(1.0);
    let mut lap: Vec<(f64, f64)> = Vec::with_capacity(samples.len() + 2);
    lap.push((0.0, 0.0));
    let mut far = 0.0_f64;
    for s in samples {
        // keep the distance monotone (a car that rolls back a little re-crosses nothing)
        let d = driven(s);
        if d > far {
            far = d;
            lap.push((d, s.time_s - t0));
        }
        if d >= length_m {
            break;
        }
    }
    // the lap's end: between the samples either side of it, or after the last one at its speed
    let end_s = if far >= length_m {
        time_at(&lap, length_m)
    } else {
        last.time_s - t0 + (length_m - driven(last)).max(0.0) / last.speed_mps.max(1.0)
    };
    lap.retain(|p| p.0 < length_m);
    lap.push((length_m, end_s));
    corner_sectors(track)
        .into_iter()
        .map(|s| {
            // the sector in distance driven from the lap's start point
            let from_start = Sector {
                name: String::new(),
                start_m: (s.start_m - origin_m).rem_euclid(length_m),
                end_m: (s.end_m - origin_m).rem_euclid(length_m),
            };
            let t = sector_time(&lap, &from_start, length_m);
            (s, t)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn oval() -> Track {
        Track::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tracks/oval.toml"))).unwrap()
    }

    #[test]
    fn sectors_run_from_mid_straight_to_mid_straight_and_tile_the_lap() {
        let t = oval();
        let s = corner_sectors(&t);
        assert_eq!(s.len(), 2, "{s:?}");
        assert_eq!(s[0].name, "turn1");
        // the main straight (150 m) starts at 0: its middle at 75 m; the back straight's at 75 m
        // past the end of the first turn
        assert!((s[0].start_m - 75.0).abs() < 1e-9, "{s:?}");
        assert!(
            (s[0].end_m - s[1].start_m).abs() < 1e-9 && (s[1].end_m - s[0].start_m).abs() < 1e-9
        );
        let len = |x: &Sector| (x.end_m - x.start_m).rem_euclid(t.length_m);
        assert!((len(&s[0]) + len(&s[1]) - t.length_m).abs() < 1e-6);
    }

    #[test]
    fn sectors_tile_brondehach_whose_straights_come_in_runs() {
        let t =
            Track::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tracks/brondehach.toml")))
                .unwrap();
        let s = corner_sectors(&t);
        assert!(s.len() > 10, "{s:?}");
        let covered: f64 = s.iter().map(|x| (x.end_m - x.start_m).rem_euclid(t.length_m)).sum();
        assert!((covered - t.length_m).abs() < 1e-6, "{covered} of {} m", t.length_m);
        for w in s.windows(2) {
            assert!((w[0].end_m - w[1].start_m).abs() < 1e-9, "{w:?}");
        }
    }

    #[test]
    fn losses_against_a_constant_speed_reference_are_the_hand_computed_ones() {
        let t = oval();
        // a lap at 20 m/s sampled every 0.05 s (its first sample 0.6 m past the line) against a
        // reference at 25 m/s: each sector of length d loses d/20 - d/25 = d/100 s, and the
        // losses add up to the lap's
        let samples: Vec<Sample> = (0..)
            .map(|k| k as f64 * 0.05)
            .take_while(|&time_s| 20.0 * time_s < t.length_m)
            .map(|time_s| Sample {
                time_s: time_s + 0.03,
                s_m: 20.0 * time_s + 0.6,
                distance_m: 20.0 * time_s + 0.6,
                speed_mps: 20.0,
                ..Default::default()
            })
            .collect();
        let l = corner_losses(&samples, 0.0, &t, &constant_speed_reference(&t));
        assert_eq!(l.len(), 2);
        for c in &l {
            let d = (c.end_m - c.start_m).rem_euclid(t.length_m);
            assert!((c.loss_s - d / 100.0).abs() < 1e-6, "{c:?} (sector {d} m)");
            assert!((c.reference_s - d / 25.0).abs() < 1e-6, "{c:?}");
        }
        let total: f64 = l.iter().map(|c| c.loss_s).sum();
        assert!((total - (t.length_m / 20.0 - t.length_m / 25.0)).abs() < 1e-6);
    }

    #[test]
    fn sector_times_end_the_lap_between_the_samples_either_side_of_the_line() {
        let t = oval();
        // a flying lap at 20 m/s whose samples run 1.3 m past the line at the end: its sectors add
        // up to length / 20 exactly, not to the time of the first sample past the line
        let samples: Vec<Sample> = (0..)
            .map(|k| k as f64 * 0.05)
            .map(|time_s| Sample {
                time_s,
                s_m: (20.0 * time_s + 0.4).rem_euclid(t.length_m),
                distance_m: 20.0 * time_s + 0.4,
                speed_mps: 20.0,
                ..Default::default()
            })
            .take_while(|s| s.distance_m < t.length_m + 1.3)
            .collect();
        assert!(samples.last().unwrap().distance_m > t.length_m);
        let times = sector_times(&samples, 0.0, &t);
        let total: f64 = times.iter().map(|(_, x)| x).sum();
        assert!((total - t.length_m / 20.0).abs() < 1e-9, "{total}");
        for (sector, x) in &times {
            let d = (sector.end_m - sector.start_m).rem_euclid(t.length_m);
            assert!((x - d / 20.0).abs() < 1e-9, "{sector:?}: {x}");
        }
        assert!(sector_times(&samples[..1], 0.0, &t).is_empty());
    }

    /// A reference lap at 25 m/s as (lap distance, time) pairs.
    fn constant_speed_reference(t: &Track) -> Vec<(f64, f64)> {
        (0..=100).map(|i| i as f64 * t.length_m / 100.0).map(|x| (x, x / 25.0)).collect()
    }

    #[test]
    fn a_lap_from_a_random_start_loses_the_same_per_corner_and_adds_up_to_the_lap() {
        let t = oval();
        // an episode started 180 m into the lap (in the first turn) at 20 m/s, over the start
        // line, ending 0.5 m short of where it started, sampled every 0.05 s
        let start_m = 180.0;
        let samples: Vec<Sample> = (1..)
            .map(|k| k as f64 * 0.05)
            .take_while(|&time_s| 20.0 * time_s < t.length_m - 0.5)
            .map(|time_s| Sample {
                time_s,
                s_m: (start_m + 20.0 * time_s).rem_euclid(t.length_m),
                distance_m: 20.0 * time_s,
                speed_mps: 20.0,
                ..Default::default()
            })
            .collect();
        assert_eq!(
            lap_start_m(&samples, 0.0, t.length_m).map(|x| (x - start_m).abs() < 1e-6),
            Some(true)
        );
        let l = corner_losses(&samples, 0.0, &t, &constant_speed_reference(&t));
        assert_eq!(l.len(), 2);
        for c in &l {
            let d = (c.end_m - c.start_m).rem_euclid(t.length_m);
            assert!((c.time_s - d / 20.0).abs() < 1e-6, "{c:?} (sector {d} m)");
            assert!((c.loss_s - d / 100.0).abs() < 1e-6, "{c:?} (sector {d} m)");
        }
        let total: f64 = l.iter().map(|c| c.time_s).sum();
        assert!((total - t.length_m / 20.0).abs() < 1e-6, "{total}");
    }

    #[test]
    fn a_flying_lap_after_a_short_first_lap_is_timed_from_where_it_began() {
        let t = oval();
        let l_m = t.length_m;
        // an episode from a random start 180 m into the lap at 20 m/s, sampled every 0.05 s, whose
        // first lap ends 5 m short of a full one (a finish margin): the second, flying, lap begins
        // at odometer reading l_m - 5 m, at lap distance 175 m, and runs one full lap from there
        let (start_m, margin_m) = (180.0, 5.0);
        let samples: Vec<Sample> = (1..)
            .map(|k| k as f64 * 0.05)
            .take_while(|&time_s| 20.0 * time_s < 2.0 * l_m - margin_m + 1.0)
            .map(|time_s| Sample {
                time_s,
                s_m: (start_m + 20.0 * time_s).rem_euclid(l_m),
                distance_m: 20.0 * time_s,
                speed_mps: 20.0,
                ..Default::default()
            })
            .collect();
        let from_m = l_m - margin_m;
        let split = crate::telemetry::lap_between(&samples, from_m, l_m).unwrap();
        let flying = &samples[split.steps.clone()];
        let began = lap_start_m(flying, from_m, l_m).unwrap();
        assert!((began - (start_m - margin_m)).abs() < 1e-6, "{began}");
        let l = corner_losses(flying, from_m, &t, &constant_speed_reference(&t));
        assert_eq!(l.len(), 2);
        for c in &l {
            let d = (c.end_m - c.start_m).rem_euclid(l_m);
            assert!((c.time_s - d / 20.0).abs() < 1e-6, "{c:?} (sector {d} m)");
            assert!((c.loss_s - d / 100.0).abs() < 1e-6, "{c:?} (sector {d} m)");
        }
        let total: f64 = l.iter().map(|c| c.time_s).sum();
        assert!((total - split.lap_time_s).abs() < 1e-6, "{total} against {}", split.lap_time_s);
        // the same samples read as an episode's first lap (the odometer from 0) put the lap's start
        // a lap's worth of driving before them: not where this lap began
        let wrong = lap_start_m(flying, 0.0, l_m).unwrap();
        assert!((wrong - began).abs() > 1.0, "{wrong}");
    }
}
