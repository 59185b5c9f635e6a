//! Random closed circuits for training that generalises (as Gymnasium's CarRacing draws a new
//! track per episode), deterministic per seed.
//!
//! A star-shaped polygon of `n` control points at jittered angles and radii around the origin is
//! simple by construction; each corner is replaced by a circular arc tangent to both edges (a
//! fillet), so the loop of straights and arcs closes exactly and turns by exactly 360°. The polygon
//! is scaled to the requested length; radii below the difficulty's minimum are widened, and a draw
//! whose straights would then vanish, or that fails the track validation (overlap, radius), is
//! redrawn from the next sub-seed. Grades are a smooth random profile; the start line lies in the
//! middle of the longest straight.

use super::spec::{SegmentKind, SegmentSpec, TrackSpec};
use super::{Track, wrap_angle};
use chacha20::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::TAU;
use std::path::Path;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GenerateOptions {
    pub seed: u64,
    /// Lap length, m (the result is within a few percent: widened corners add length).
    pub length_m: f64,
    /// 0 (open, fast corners) … 1 (many tight corners).
    pub difficulty: f64,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        Self { seed: 0, length_m: 3000.0, difficulty: 0.5 }
    }
}

/// Why no track came out.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    #[error("--length-m: expected 500 to 20000 m, got {0}")]
    Length(f64),
    #[error("--difficulty: expected a value in [0, 1], got {0}")]
    Difficulty(f64),
    #[error("no valid track for seed {seed} after {tries} draws; the last failed: {last}")]
    NoTrack { seed: u64, tries: usize, last: String },
}

/// Draws per seed before giving up.
const MAX_DRAWS: usize = 64;
/// Road width of generated tracks, m.
const WIDTH_M: f64 = 12.0;
/// Shortest straight left between two corners, m.
const MIN_STRAIGHT_M: f64 = 8.0;

/// Tightest corner radius at `difficulty`, m: 60 m open … 15 m tight.
pub fn min_radius_m(difficulty: f64) -> f64 {
    60.0 - 45.0 * difficulty
}

/// A valid track for `o` (the same options always give the same track).
pub fn generate(o: &GenerateOptions) -> Result<TrackSpec, GenerateError> {
    if !(500.0..=20000.0).contains(&o.length_m) {
        return Err(GenerateError::Length(o.length_m));
    }
    if !(0.0..=1.0).contains(&o.difficulty) {
        return Err(GenerateError::Difficulty(o.difficulty));
    }
    let mut last = String::new();
    for draw in 0..MAX_DRAWS {
        let mut rng = ChaCha8Rng::seed_from_u64(
            o.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(draw as u64),
        );
        let spec = match draw_spec(o, &mut rng) {
            Ok(s) => s,
            Err(e) => {
                last = e;
                continue;
            }
        };
        match Track::build(spec, Path::new("(generated)")) {
            Ok(track) => return Ok(track.spec),
            Err(e) => last = e.to_string(),
        }
    }
    Err(GenerateError::NoTrack { seed: o.seed, tries: MAX_DRAWS, last })
}

/// One draw: the polygon, its fillets, scaled; an error says why the draw is unusable.
fn draw_spec(o: &GenerateOptions, rng: &mut ChaCha8Rng) -> Result<TrackSpec, String> {
    let d = o.difficulty;
    let n = 6 + (6.0 * d).round() as usize + rng.random_range(0..3usize);
    // control points: jittered angles, radii spread wider for harder tracks
    let r_lo = 0.75 - 0.4 * d;
    let pts: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let a = TAU * (i as f64 + rng.random_range(-0.3..0.3)) / n as f64;
            let r = rng.random_range(r_lo..1.0);
            (r * a.cos(), r * a.sin())
        })
        .collect();
    let edge = |i: usize| {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        ((b.0 - a.0).hypot(b.1 - a.1), (b.1 - a.1).atan2(b.0 - a.0))
    };
    // corner i at point i turns from edge i−1 to edge i
    let mut turn = vec![0.0f64; n];
    let mut fill = vec![0.0f64; n];
    for i in 0..n {
        let (l_in, h_in) = edge((i + n - 1) % n);
        let (l_out, h_out) = edge(i);
        turn[i] = wrap_angle(h_out - h_in);
        // the share of the shorter edge the fillet may take: gentler for easy tracks
        fill[i] = rng.random_range(0.30..0.48 - 0.1 * d) * l_in.min(l_out);
    }
    let total_turn: f64 = turn.iter().sum();
    if (total_turn - TAU).abs() > 1e-6 {
        return Err(format!("the polygon turns by {:.1}°, not 360°", total_turn.to_degrees()));
    }
    // radii from the tangent lengths, then the scale to the requested length
    let radius: Vec<f64> = (0..n).map(|i| fill[i] / (turn[i].abs() / 2.0).tan()).collect();
    let unit_len: f64 =
        (0..n).map(|i| edge(i).0 - fill[i] - fill[(i + 1) % n] + radius[i] * turn[i].abs()).sum();
    let k = o.length_m / unit_len;
    let r_min = min_radius_m(d);
    let radius_m: Vec<f64> = radius.iter().map(|r| (r * k).max(r_min)).collect();
    let tangent_m: Vec<f64> = (0..n).map(|i| radius_m[i] * (turn[i].abs() / 2.0).tan()).collect();
    let straight_m: Vec<f64> =
        (0..n).map(|i| edge(i).0 * k - tangent_m[i] - tangent_m[(i + 1) % n]).collect();
    if let Some(i) = straight_m.iter().position(|&s| s < MIN_STRAIGHT_M) {
        return Err(format!(
            "straight {i} would be {:.1} m (at least {MIN_STRAIGHT_M} m)",
            straight_m[i]
        ));
    }
    // the start in the middle of the longest straight; mirrored (clockwise) for half the seeds
    let first = (0..n).max_by(|&a, &b| straight_m[a].total_cmp(&straight_m[b])).unwrap_or(0);
    let mirror = rng.random_range(0..2u32) == 1;
    let grade_amp = 1.0 + 4.0 * d;
    let mut segments = Vec::with_capacity(2 * n + 1);
    let push_straight = |segs: &mut Vec<SegmentSpec>, name: String, len: f64, g: f64| {
        segs.push(SegmentSpec {
            grade_pct: round(g, 0.1),
            ..SegmentSpec::straight(name, round(len, 0.01))
        })
    };
    let phase = rng.random_range(0.0..TAU);
    let grade = |s_frac: f64| grade_amp * (TAU * s_frac + phase).sin() * 0.8;
    let mut s_frac = 0.0;
    let half = straight_m[first] / 2.0;
    push_straight(&mut segments, "start_straight".into(), half, grade(0.0));
    for j in 0..n {
        let i = (first + 1 + j) % n;
        // corner at point i, then the straight after it (edge i)
        let corner = j + 1;
        let left = (turn[i] > 0.0) != mirror;
        s_frac += (half + radius_m[i] * turn[i].abs()) / o.length_m;
        let kind = if left { SegmentKind::Left } else { SegmentKind::Right };
        let arc_deg = round(turn[i].abs().to_degrees(), 0.001);
        segments.push(SegmentSpec {
            grade_pct: round(grade(s_frac), 0.1),
            ..SegmentSpec::curve(format!("turn{corner}"), kind, arc_deg, round(radius_m[i], 0.01))
        });
        if i == first {
            push_straight(&mut segments, "finish_straight".into(), half, grade(1.0));
        } else {
            s_frac += straight_m[i] / o.length_m;
            push_straight(&mut segments, format!("straight{corner}"), straight_m[i], grade(s_frac));
        }
    }
    let (_, h0) = edge(first);
    let heading = if mirror { -h0 } else { h0 };
    let name = format!("Generated {} (difficulty {})", o.seed, o.difficulty);
    let start_heading_deg = round(heading.to_degrees(), 0.001);
    Ok(TrackSpec {
        bump_seed: o.seed,
        ..TrackSpec::with_segments(&name, WIDTH_M, start_heading_deg, segments)
    })
}

/// `x` rounded to a multiple of `step` (generated files read cleanly).
fn round(x: f64, step: f64) -> f64 {
    ((x / step).round() * step * 1e9).round() / 1e9
}
