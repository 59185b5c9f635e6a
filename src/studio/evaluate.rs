//! What the editor shows for a track draft: its problems, named by segment and field, and, when it
//! builds, its length, corners, QSS lap times and the geometry the page draws.

use crate::study::manoeuvres::qss_laps;
use crate::track::{Frame, Track, TrackSpec};
use crate::vehicle::CarSpec;
use serde::Serialize;
use std::path::Path;

/// Spacing of the points the page draws, m.
const DRAW_STEP_M: f64 = 4.0;
/// Distance between the marks along the track, m.
const MARK_STEP_M: f64 = 100.0;

/// A problem of the draft: the field (`segment[3] "curve12".radius_start_m`, …) and what is wrong.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Issue {
    pub field: String,
    pub message: String,
}

/// One segment as drawn: where it runs and a point to label it at.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentMark {
    pub name: String,
    pub s_start_m: f64,
    pub s_end_m: f64,
    pub label_xy_m: [f64; 2],
}

/// The plan view and the profiles of a built track.
#[derive(Debug, Clone, Serialize)]
pub struct Geometry {
    /// Centreline, road edges, kerb outer edges and barriers, every [`DRAW_STEP_M`]: (x, y), m.
    pub centre: Vec<[f64; 2]>,
    pub left_edge: Vec<[f64; 2]>,
    pub right_edge: Vec<[f64; 2]>,
    pub left_barrier: Vec<[f64; 2]>,
    pub right_barrier: Vec<[f64; 2]>,
    /// Per drawn point, whether the left and right kerbs are there.
    pub kerb_left: Vec<bool>,
    pub kerb_right: Vec<bool>,
    /// Lap distance of each drawn point, m.
    pub s_m: Vec<f64>,
    /// Elevation of the centreline and banking at each drawn point: m, degrees.
    pub z_m: Vec<f64>,
    pub bank_deg: Vec<f64>,
    /// The start line across the road: two points, m.
    pub start_line: [[f64; 2]; 2],
    /// Marks every [`MARK_STEP_M`]: (distance, x, y).
    pub marks: Vec<[f64; 3]>,
    pub segments: Vec<SegmentMark>,
}

/// The editor's view of a draft.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The draft builds and has no issue.
    pub ok: bool,
    pub issues: Vec<Issue>,
    pub length_m: Option<f64>,
    pub corners: Option<String>,
    pub clockwise: Option<bool>,
    /// QSS lap time on the centreline and on the minimum-curvature line, s.
    pub qss_centreline_s: Option<f64>,
    pub qss_line_s: Option<f64>,
    /// The car's turning-circle radius (front axle, full lock), m.
    pub turning_radius_m: f64,
    pub geometry: Option<Geometry>,
}

/// The car's kinematic turning radius at full lock, m: wheelbase / tan(lock).
pub fn turning_radius_m(car: &CarSpec) -> f64 {
    car.body.wheelbase_m / car.steering.lock_deg.to_radians().tan()
}

/// The problems of `spec` for `car` (every radius below the car's turning circle, then the first
/// error of the track build), and the built track when it builds; `file` names it in messages.
pub fn problems(spec: &TrackSpec, car: &CarSpec, file: &Path) -> (Vec<Issue>, Option<Track>) {
    let r_turn = turning_radius_m(car);
    let mut issues = Vec::new();
    for (i, seg) in spec.segments.iter().enumerate() {
        for (key, r) in [("radius_start_m", seg.radius_start_m), ("radius_end_m", seg.radius_end_m)]
        {
            if let Some(r) = r
                && r.is_finite()
                && r > 0.0
                && r < r_turn
            {
                issues.push(Issue {
                    field: format!("segment[{i}] \"{}\".{key}", seg.name),
                    message: format!(
                        "radius {r} m is below the car's turning circle ({r_turn:.1} m at full lock)"
                    ),
                });
            }
        }
    }
    let track = match Track::build(spec.clone(), file) {
        Ok(t) => Some(t),
        Err(e) => {
            issues.push(Issue { field: e.field, message: e.message });
            None
        }
    };
    (issues, track)
}

/// Validates and measures `spec` for `car` (gravity `g`, m/s²); `file` names the draft in
/// messages. The built track comes back when it builds.
pub fn evaluate(
    spec: &TrackSpec,
    car: &CarSpec,
    g: f64,
    file: &Path,
) -> (Evaluation, Option<Track>) {
    let r_turn = turning_radius_m(car);
    let (issues, track) = problems(spec, car, file);
    let Some(track) = track else {
        return (
            Evaluation {
                ok: false,
                issues,
                length_m: None,
                corners: None,
                clockwise: None,
                qss_centreline_s: None,
                qss_line_s: None,
                turning_radius_m: r_turn,
                geometry: None,
            },
            None,
        );
    };
    let qss = qss_laps(&track, car, g);
    let eval = Evaluation {
        ok: issues.is_empty(),
        issues,
        length_m: Some(track.length_m),
        corners: Some(track.corner_sequence()),
        clockwise: Some(track.direction < 0.0),
        qss_centreline_s: Some(qss.centreline_lap.lap_time_s),
        qss_line_s: Some(qss.line_lap.lap_time_s),
        turning_radius_m: r_turn,
        geometry: Some(geometry(&track)),
    };
    (eval, Some(track))
}

fn geometry(t: &Track) -> Geometry {
    let n = (t.length_m / DRAW_STEP_M).ceil() as usize;
    let outer = t.spec.kerb_width_m + t.spec.runoff_width_m;
    let mut g = Geometry {
        centre: Vec::with_capacity(n + 1),
        left_edge: Vec::with_capacity(n + 1),
        right_edge: Vec::with_capacity(n + 1),
        left_barrier: Vec::with_capacity(n + 1),
        right_barrier: Vec::with_capacity(n + 1),
        kerb_left: Vec::with_capacity(n + 1),
        kerb_right: Vec::with_capacity(n + 1),
        s_m: Vec::with_capacity(n + 1),
        z_m: Vec::with_capacity(n + 1),
        bank_deg: Vec::with_capacity(n + 1),
        start_line: [[0.0; 2]; 2],
        marks: Vec::new(),
        segments: Vec::new(),
    };
    // the plan point `d` to the left of the centreline in frame `f`, m
    let side = |f: &Frame, d: f64| [f.pos_m[0] + f.left[0] * d, f.pos_m[1] + f.left[1] * d];
    let at = |s: f64, d: f64| side(&t.frame(s), d);
    for k in 0..=n {
        let s = (k as f64 * DRAW_STEP_M).min(t.length_m);
        let f = t.frame(s % t.length_m);
        let seg = &t.segments[t.segment_at(s % t.length_m)];
        let h = f.half_width_m;
        g.centre.push([f.pos_m[0], f.pos_m[1]]);
        g.left_edge.push(side(&f, h));
        g.right_edge.push(side(&f, -h));
        g.left_barrier.push(side(&f, h + outer));
        g.right_barrier.push(side(&f, -h - outer));
        g.kerb_left.push(seg.kerb_left);
        g.kerb_right.push(seg.kerb_right);
        g.s_m.push(s);
        g.z_m.push(f.pos_m[2]);
        g.bank_deg.push(t.blend(s % t.length_m, |seg, _| seg.bank_rad).to_degrees());
    }
    let h0 = t.frame(0.0).half_width_m;
    g.start_line = [at(0.0, h0), at(0.0, -h0)];
    let mut m = MARK_STEP_M;
    while m < t.length_m {
        let p = at(m, 0.0);
        g.marks.push([m, p[0], p[1]]);
        m += MARK_STEP_M;
    }
    for seg in &t.segments {
        let mid = seg.s_start_m + 0.5 * seg.length_m;
        g.segments.push(SegmentMark {
            name: seg.name.clone(),
            s_start_m: seg.s_start_m,
            s_end_m: seg.s_start_m + seg.length_m,
            label_xy_m: at(mid, 0.0),
        });
    }
    g
}
