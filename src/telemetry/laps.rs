//! A lap inside an episode that drives several (`env.laps`): when the odometer passed its start
//! and its end, for a flying lap's time.

use crate::sim::Sample;
use std::ops::Range;

/// One lap of an episode's samples, from odometer distance `from_m` to `from_m` + the lap length.
#[derive(Debug, Clone, PartialEq)]
pub struct LapSplit {
    /// Time between the two crossings, s (each linear between the control steps either side).
    pub lap_time_s: f64,
    /// The samples inside the lap (indices into the episode's samples).
    pub steps: Range<usize>,
    /// The largest |track_pos| of those samples.
    pub max_abs_track_pos: f64,
    /// Damage taken during the lap (the sample's damage is cumulative).
    pub damage_added: f64,
}

/// Clean: the car centre stayed within the track edges (`max_abs_track_pos` ≤ 1, where 1 is an
/// edge) and took no `damage` (TORCS's damage points): the rule every lap-time goal counts by.
pub fn is_clean(max_abs_track_pos: f64, damage: f64) -> bool {
    max_abs_track_pos <= 1.0 && damage == 0.0
}

impl LapSplit {
    /// Whether the lap was clean ([`is_clean`]).
    pub fn clean(&self) -> bool {
        is_clean(self.max_abs_track_pos, self.damage_added)
    }
}

/// The time at which the odometer (`Sample::distance_m`) first reached `distance_m`, s, linear
/// between the control steps either side, with its sample's index; `None` when it never did or
/// the first sample already had (the episode's start is not a sample).
pub fn time_at_distance(samples: &[Sample], distance_m: f64) -> Option<(f64, usize)> {
    let i = samples.iter().position(|x| x.distance_m >= distance_m)?;
    let a = samples.get(i.checked_sub(1)?)?;
    let b = &samples[i];
    let f = (distance_m - a.distance_m) / (b.distance_m - a.distance_m);
    Some((a.time_s + f * (b.time_s - a.time_s), i))
}

/// The lap of `length_m` from odometer distance `from_m`; `None` unless the samples reach its
/// end.
pub fn lap_between(samples: &[Sample], from_m: f64, length_m: f64) -> Option<LapSplit> {
    let (t0, i0) = time_at_distance(samples, from_m)?;
    let (t1, i1) = time_at_distance(samples, from_m + length_m)?;
    let inside = &samples[i0..=i1];
    Some(LapSplit {
        lap_time_s: t1 - t0,
        steps: i0..i1 + 1,
        max_abs_track_pos: inside.iter().map(|x| x.track_pos.abs()).fold(0.0, f64::max),
        damage_added: samples[i1].damage - samples[i0 - 1].damage,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(time_s: f64, distance_m: f64, track_pos: f64, damage: f64) -> Sample {
        Sample { time_s, distance_m, track_pos, damage, ..Sample::default() }
    }

    #[test]
    fn a_lap_is_timed_between_its_two_crossings() {
        // 10 m per 0.5 s step to 100 m at 5.0 s, then 20 m per step; a 100 m lap from 55 m:
        // crossed at 2.75 s (between 50 m at 2.5 s and 60 m at 3.0 s) and at 155 m, between
        // 140 m (6.0 s) and 160 m (6.5 s): 6.375 s; so 3.625 s
        let mut s: Vec<Sample> =
            (1..=10).map(|k| at(0.5 * k as f64, 10.0 * k as f64, 0.1 * k as f64, 0.0)).collect();
        for k in 1..=5 {
            s.push(at(5.0 + 0.5 * k as f64, 100.0 + 20.0 * k as f64, -0.2, 0.0));
        }
        // damage taken at 160 m, inside the lap
        for x in &mut s[12..] {
            x.damage = 3.0;
        }
        let lap = lap_between(&s, 55.0, 100.0).unwrap();
        assert!((lap.lap_time_s - 3.625).abs() < 1e-12, "{lap:?}");
        assert_eq!(lap.steps, 5..13);
        assert!((lap.max_abs_track_pos - 1.0).abs() < 1e-12, "{lap:?}");
        assert_eq!(lap.damage_added, 3.0);
        // at an edge (track_pos 1.0) the lap would be clean, but it took damage
        assert!(!lap.clean());
        assert!(LapSplit { damage_added: 0.0, ..lap.clone() }.clean());
        assert!(
            !LapSplit { damage_added: 0.0, max_abs_track_pos: 1.0 + 1e-9, ..lap.clone() }.clean()
        );
        // a lap whose end is not reached, or whose start is before the first sample, has no time
        assert_eq!(lap_between(&s, 101.0, 100.0), None);
        assert_eq!(lap_between(&s, 5.0, 100.0), None);
    }
}
