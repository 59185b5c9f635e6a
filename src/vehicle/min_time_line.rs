//! A line that minimises the car's QSS lap time rather than its curvature.
//!
//! The minimum-curvature line ([`crate::track::path::min_curvature_line`]) is the usual first
//! guess at a racing line; the fastest line trades some curvature for speed where it pays: a later
//! apex before a straight, a wider entry to a slow corner (Braghin et al. 2008; Heilmeier et al.
//! 2019, who find it ~1 % faster on their circuits). Here the lap time of the QSS model itself
//! ([`super::qss`], with the driver's margins) is minimised over the line's lateral offsets by
//! projected gradient descent on smooth bumps: the gradient by forward differences of the lap
//! time, one bump at a time (a raised cosine every `bump_spacing` points, `bump_half_width` points
//! wide, so the line stays as smooth as the bumps), a step of at most `max_step_m` of lateral
//! movement, grown after a step that lowers the lap time and halved after one that does not; the
//! offsets stay within the road less the margin.

use super::qss::{self, Envelope};
use crate::track::{LateralGrid, TrackPath};

/// How the line is searched (points of the grid unless the name says).
#[derive(Debug, Clone, PartialEq)]
pub struct MinTimeSearch {
    /// Descent steps.
    pub iterations: usize,
    /// Points between the bumps' centres.
    pub bump_spacing: usize,
    /// Half width of a bump.
    pub bump_half_width: usize,
    /// Lateral amplitude of a bump for the finite difference, m.
    pub probe_m: f64,
    /// Largest lateral movement of one step (its start), m.
    pub max_step_m: f64,
}

impl Default for MinTimeSearch {
    fn default() -> Self {
        Self { iterations: 60, bump_spacing: 3, bump_half_width: 5, probe_m: 0.05, max_step_m: 0.5 }
    }
}

/// The line and its lap time after the search.
#[derive(Debug, Clone)]
pub struct MinTimeLine {
    pub path: TrackPath,
    /// QSS lap time on the starting line and on the result, s.
    pub start_lap_time_s: f64,
    pub lap_time_s: f64,
    /// Descent steps that lowered the lap time.
    pub accepted_steps: usize,
}

/// Searches the line from `start_offsets_m` (one per point of `grid`, m to the left; e.g. the
/// minimum-curvature line's) keeping `margin_m` from the road edges, with the QSS speed profile
/// scaled by `lateral[i]` and `longitudinal[i]` (the driver's margins) and capped at `v_cap_mps`.
#[allow(clippy::too_many_arguments)]
pub fn min_time_line(
    grid: &LateralGrid,
    start_offsets_m: &[f64],
    margin_m: f64,
    env: &Envelope,
    v_cap_mps: f64,
    lateral: &[f64],
    longitudinal: &[f64],
    search: &MinTimeSearch,
) -> MinTimeLine {
    let n = grid.len();
    assert_eq!(start_offsets_m.len(), n, "one starting offset per point of the grid");
    let lim: Vec<f64> = grid.half_width_m.iter().map(|w| (w - margin_m).max(0.0)).collect();
    let clamp = |d: &mut [f64]| d.iter_mut().zip(&lim).for_each(|(x, l)| *x = x.clamp(-l, *l));
    let lap = |d: &[f64]| {
        qss::solve_with_margins(&grid.path(d), env, v_cap_mps, lateral, longitudinal).lap_time_s
    };
    let w = search.bump_half_width.max(1);
    let bump: Vec<f64> = (0..2 * w + 1)
        .map(|k| 0.5 * (1.0 + (std::f64::consts::PI * (k as f64 - w as f64) / w as f64).cos()))
        .collect();
    let centres: Vec<usize> = (0..n).step_by(search.bump_spacing.max(1)).collect();
    // adds `a` times the bump centred at point c to `d`
    let add_bump = |d: &mut [f64], c: usize, a: f64| {
        for (k, b) in bump.iter().enumerate() {
            let i = (c + n + k - w) % n;
            d[i] += a * b;
        }
    };
    let mut d = start_offsets_m.to_vec();
    clamp(&mut d);
    let start_lap_time_s = lap(&d);
    let mut t = start_lap_time_s;
    let mut step = search.max_step_m;
    let mut accepted_steps = 0;
    let mut probe = vec![0.0; n];
    for _ in 0..search.iterations {
        let grad: Vec<f64> = centres
            .iter()
            .map(|&c| {
                probe.copy_from_slice(&d);
                add_bump(&mut probe, c, search.probe_m);
                clamp(&mut probe);
                (lap(&probe) - t) / search.probe_m
            })
            .collect();
        let mut delta = vec![0.0; n];
        for (&c, g) in centres.iter().zip(&grad) {
            add_bump(&mut delta, c, -g);
        }
        let peak = delta.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if peak == 0.0 {
            break;
        }
        // a step that does not lower the lap time is halved until one does (or it is too small)
        loop {
            let mut next: Vec<f64> =
                d.iter().zip(&delta).map(|(x, dx)| x + dx * step / peak).collect();
            clamp(&mut next);
            let tn = lap(&next);
            if tn < t {
                d = next;
                t = tn;
                accepted_steps += 1;
                step = (step * 1.5).min(search.max_step_m);
                break;
            }
            step *= 0.5;
            if step < 1e-3 {
                break;
            }
        }
        if step < 1e-3 {
            break;
        }
    }
    MinTimeLine { path: grid.path(&d), start_lap_time_s, lap_time_s: t, accepted_steps }
}
