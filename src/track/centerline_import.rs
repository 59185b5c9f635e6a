//! Real circuits from centreline data: the TUMFTM racetrack-database format (one row per point,
//! `x_m, y_m, w_tr_right_m, w_tr_left_m`, about 5 m apart, the loop closed from the last point
//! back to the first), fitted to straights and constant-radius arcs.
//!
//! The road's middle is taken half-way between the two edges (the file's reference line need not
//! be the middle); its heading along the arc length is simplified by Douglas–Peucker on the
//! (s, heading) curve, so each piece between two kept points has a constant curvature: an arc, or
//! a straight where it turns by less than [`STRAIGHT_TURN_DEG`] and strays little from the arc
//! (its turn then goes to the next piece, so the heading does not drift). The heading tolerance is halved
//! until every input point lies within the position tolerance of the built centreline.

use super::spec::{SegmentKind, SegmentSpec, TrackSpec};
use super::{Track, wrap_angle};
use crate::config::ConfigError;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// A piece that turns by less than this is a straight, degrees.
pub const STRAIGHT_TURN_DEG: f64 = 0.25;
/// First heading tolerance of the fit, rad; halved until the position tolerance is met.
const FIRST_HEADING_TOLERANCE_RAD: f64 = 2.0 * PI / 180.0;
/// Halvings of the heading tolerance before the fit gives up.
const MAX_REFINEMENTS: usize = 8;

/// An imported track and how well it fits the points.
#[derive(Debug, Clone)]
pub struct CenterlineFit {
    pub spec: TrackSpec,
    /// Points read.
    pub points: usize,
    /// Largest and root-mean-square lateral distance of the input's road middle from the built
    /// centreline, m.
    pub max_deviation_m: f64,
    pub rms_deviation_m: f64,
    /// Heading tolerance of the final fit, rad.
    pub heading_tolerance_rad: f64,
}

/// Reads the racetrack-database CSV `text` (`file` names it in messages) and fits a track named
/// `name` whose centreline passes within `tolerance_m` of every point.
pub fn import_centerline(
    text: &str,
    file: &Path,
    name: &str,
    tolerance_m: f64,
) -> Result<CenterlineFit, ConfigError> {
    if !(tolerance_m > 0.0 && tolerance_m.is_finite()) {
        return Err(ConfigError::new(
            file,
            "--tolerance-m",
            format!("expected a positive distance in m, got {tolerance_m}"),
        ));
    }
    let rows = read_rows(text, file)?;
    // the middle of the road and its width
    let n = rows.len();
    let mut mid = Vec::with_capacity(n);
    let mut width = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (rows[(i + n - 1) % n], rows[(i + 1) % n]);
        let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
        let tl = tx.hypot(ty);
        if tl == 0.0 {
            return Err(ConfigError::new(
                file,
                format!("row {}", i + 1),
                "the points before and after it coincide: no direction",
            ));
        }
        let (nx, ny) = (-ty / tl, tx / tl);
        let shift = 0.5 * (rows[i][3] - rows[i][2]);
        mid.push([rows[i][0] + nx * shift, rows[i][1] + ny * shift]);
        width.push(rows[i][2] + rows[i][3]);
    }
    // each chord's length and heading (unwrapped)
    let chord = |i: usize| {
        let (a, b) = (mid[i], mid[(i + 1) % n]);
        ((b[0] - a[0]).hypot(b[1] - a[1]), (b[1] - a[1]).atan2(b[0] - a[0]))
    };
    let mut chord_len = vec![0.0f64; n];
    let mut chord_heading = vec![0.0f64; n];
    for i in 0..n {
        let (l, h) = chord(i);
        if l == 0.0 {
            return Err(ConfigError::new(
                file,
                format!("row {}", i + 1),
                "repeats the point before it",
            ));
        }
        chord_len[i] = l;
        chord_heading[i] =
            if i == 0 { h } else { chord_heading[i - 1] + wrap_angle(h - chord_heading[i - 1]) };
    }
    let turned = chord_heading[n - 1] - chord_heading[0]
        + wrap_angle(chord_heading[0] - chord_heading[n - 1]);
    let turns = (turned / TAU).round();
    if turns.abs() != 1.0 {
        return Err(ConfigError::new(
            file,
            "rows",
            format!(
                "the points turn by {:.0}° in all, not ±360°: not one closed loop",
                turned.to_degrees()
            ),
        ));
    }
    // the heading at each point: the mean of the chords' around it
    let mut psi = vec![0.0f64; n + 1];
    psi[0] =
        chord_heading[0] + 0.5 * wrap_angle(chord_heading[n - 1] - turns * TAU - chord_heading[0]);
    for i in 1..n {
        psi[i] = 0.5 * (chord_heading[i - 1] + chord_heading[i]);
    }
    psi[n] = psi[0] + turns * TAU;
    // arc length: each chord is the arc of a circle turning from one point's heading to the next
    // (a chord is shorter than its arc, and the shortfall would turn into lateral error after
    // the next corners)
    let mut s = vec![0.0f64; n + 1];
    for i in 0..n {
        let half = 0.5 * (psi[i + 1] - psi[i]);
        let arc_per_chord = if half.abs() < 1e-9 { 1.0 } else { half / half.sin() };
        s[i + 1] = s[i] + chord_len[i] * arc_per_chord;
    }
    let median_width = {
        let mut w = width.clone();
        w.sort_by(f64::total_cmp);
        (w[n / 2] * 10.0).round() / 10.0
    };

    let mut tol = FIRST_HEADING_TOLERANCE_RAD;
    // straights are allowed to stray less as the fit refines
    let mut straight_error_m = tolerance_m / 20.0;
    let mut last_err = None;
    for _ in 0..=MAX_REFINEMENTS {
        let keep = simplify(&s, &psi, tol);
        let spec = to_spec(name, &s, &psi, &width, median_width, &keep, straight_error_m);
        match Track::build(spec, file) {
            Ok(track) => {
                let (max_dev, rms_dev) = deviation(&track, &mid, &s);
                if max_dev <= tolerance_m {
                    return Ok(CenterlineFit {
                        spec: track.spec,
                        points: n,
                        max_deviation_m: max_dev,
                        rms_deviation_m: rms_dev,
                        heading_tolerance_rad: tol,
                    });
                }
                last_err = Some(format!(
                    "{max_dev:.2} m from the points at a heading tolerance of {:.3}°",
                    tol.to_degrees()
                ));
            }
            Err(e) => last_err = Some(e.to_string()),
        }
        tol *= 0.5;
        straight_error_m *= 0.5;
    }
    Err(ConfigError::new(
        file,
        "--tolerance-m",
        format!(
            "no fit of straights and arcs within {tolerance_m} m: the finest fit came {}",
            last_err.unwrap_or_default()
        ),
    ))
}

/// The rows `x_m, y_m, w_tr_right_m, w_tr_left_m`; `#` lines are comments.
fn read_rows(text: &str, file: &Path) -> Result<Vec<[f64; 4]>, ConfigError> {
    const COLUMNS: [&str; 4] = ["x_m", "y_m", "w_tr_right_m", "w_tr_left_m"];
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows: Vec<[f64; 4]> = Vec::new();
    for rec in rdr.records() {
        let rec =
            rec.map_err(|e| ConfigError::new(file, "rows", format!("unreadable CSV: {e}")))?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if rec.len() != 4 {
            return Err(ConfigError::new(
                file,
                format!("line {line}"),
                format!("expected 4 columns ({}), got {}", COLUMNS.join(", "), rec.len()),
            ));
        }
        let mut row = [0.0; 4];
        for (k, v) in rec.iter().enumerate() {
            row[k] = v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                ConfigError::new(
                    file,
                    format!("line {line}, {}", COLUMNS[k]),
                    format!("expected a number in m, got {v:?}"),
                )
            })?;
        }
        for k in 2..4 {
            if !(row[k] > 0.0 && row[k] < 100.0) {
                return Err(ConfigError::new(
                    file,
                    format!("line {line}, {}", COLUMNS[k]),
                    format!("expected a half width in (0, 100) m, got {}", row[k]),
                ));
            }
        }
        rows.push(row);
    }
    // a file that repeats the first point at the end
    if rows.len() > 1 {
        let (a, b) = (rows[0], rows[rows.len() - 1]);
        if (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-3 {
            rows.pop();
        }
    }
    if rows.len() < 10 {
        return Err(ConfigError::new(
            file,
            "rows",
            format!("expected at least 10 points of a closed loop, got {}", rows.len()),
        ));
    }
    Ok(rows)
}

/// Douglas–Peucker on the points (s, ψ): the indices kept, first and last included.
fn simplify(s: &[f64], psi: &[f64], tol: f64) -> Vec<usize> {
    let mut keep = vec![false; s.len()];
    keep[0] = true;
    keep[s.len() - 1] = true;
    let mut stack = vec![(0, s.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (mut worst, mut at) = (0.0f64, a);
        for j in a + 1..b {
            let f = (s[j] - s[a]) / (s[b] - s[a]);
            let e = (psi[j] - (psi[a] + f * (psi[b] - psi[a]))).abs();
            if e > worst {
                worst = e;
                at = j;
            }
        }
        if worst > tol {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
    (0..s.len()).filter(|&i| keep[i]).collect()
}

/// The segments between the kept points. A piece becomes a straight where it turns by less than
/// [`STRAIGHT_TURN_DEG`] and a straight in its place ends less than `straight_error_m` to the side
/// of the arc; its turn is carried into the next piece, so the heading does not drift.
fn to_spec(
    name: &str,
    s: &[f64],
    psi: &[f64],
    width: &[f64],
    track_width: f64,
    keep: &[usize],
    straight_error_m: f64,
) -> TrackSpec {
    let n = width.len();
    let mut segments = Vec::with_capacity(keep.len());
    let (mut n_str, mut n_turn) = (0, 0);
    let mut carried = 0.0;
    for w in keep.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = s[b] - s[a];
        let turn = psi[b] - psi[a] + carried;
        let straight = turn.abs().to_degrees() < STRAIGHT_TURN_DEG
            && 0.5 * len * turn.abs() < straight_error_m;
        carried = if straight { turn } else { 0.0 };
        let mean_w = (a..b).map(|i| width[i % n]).sum::<f64>() / (b - a) as f64;
        let seg_w = ((mean_w * 10.0).round() / 10.0 - track_width).abs() > 0.2;
        let width_m = seg_w.then(|| (mean_w * 10.0).round() / 10.0);
        segments.push(if straight {
            n_str += 1;
            SegmentSpec { width_m, ..SegmentSpec::straight(format!("straight{n_str}"), len) }
        } else {
            n_turn += 1;
            let kind = if turn > 0.0 { SegmentKind::Left } else { SegmentKind::Right };
            let (arc_deg, radius_m) = (turn.abs().to_degrees(), len / turn.abs());
            SegmentSpec {
                width_m,
                ..SegmentSpec::curve(format!("turn{n_turn}"), kind, arc_deg, radius_m)
            }
        });
    }
    TrackSpec::with_segments(name, track_width, psi[0].to_degrees(), segments)
}

/// Lateral distance of each point (moved so the first lies at the origin, where the built track
/// starts) from the built centreline: the largest and the root mean square, m.
fn deviation(track: &Track, mid: &[[f64; 2]], s: &[f64]) -> (f64, f64) {
    let o = mid[0];
    let (mut max, mut sq) = (0.0f64, 0.0f64);
    for (i, p) in mid.iter().enumerate() {
        let q = [p[0] - o[0], p[1] - o[1], 0.0];
        let hint = s[i] * track.length_m / s[s.len() - 1];
        let d = track.project(q, Some(hint)).lateral_m.abs();
        max = max.max(d);
        sq += d * d;
    }
    (max, (sq / mid.len() as f64).sqrt())
}
