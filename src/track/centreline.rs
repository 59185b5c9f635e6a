//! Turning segments into a closed, sampled centreline.
//!
//! Curves follow TORCS's spiral rule (`track4.cpp`): a curve whose radius changes from `r0` to
//! `r1` is cut into `n = floor(arc·(r0+r1)/2 / profile_step) + 1` arcs of equal length, the radius
//! stepping linearly from `r0` to `r1`, the common length scaled so the arcs turn exactly `arc`.
//! This reproduces TORCS's 3919.3 m for Brondehach. The small heading and position errors left at
//! the end of the loop are distributed along it: the heading error as a uniform curvature offset,
//! then the position error as a shear proportional to arc length, so the loop closes exactly.

use super::spec::{SegmentKind, SegmentSpec, TrackSpec};
use crate::config::{Check, ConfigError};
use std::f64::consts::TAU;
use std::path::Path;

/// Largest heading error at the end of the loop that is distributed rather than rejected, rad.
pub const MAX_HEADING_CLOSURE_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Largest position error that is distributed, as a fraction of the lap length.
pub const MAX_POSITION_CLOSURE_FRACTION: f64 = 0.01;

/// An arc of constant curvature (a straight when `curvature_1pm == 0`).
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    /// Signed curvature, 1/m (positive turns left).
    pub curvature_1pm: f64,
    pub length_m: f64,
    /// Index of the segment this piece belongs to.
    pub segment: usize,
}

fn seg_field(i: usize, seg: &SegmentSpec, key: &str) -> String {
    format!("segment[{i}] \"{}\".{key}", seg.name)
}

/// Validates the segments and cuts them into constant-curvature pieces.
pub fn pieces(spec: &TrackSpec, file: &Path) -> Result<Vec<Piece>, ConfigError> {
    let ck = Check { file };
    ck.positive("width_m", spec.width_m)?;
    ck.positive("profile_step_m", spec.profile_step_m)?;
    ck.range("sample_step_m", spec.sample_step_m, 0.05, 5.0)?;
    ck.range("mesh_step_m", spec.mesh_step_m, 0.1, 20.0)?;
    ck.positive("chunk_length_m", spec.chunk_length_m)?;
    ck.non_negative("blend_length_m", spec.blend_length_m)?;
    ck.non_negative("grade_blend_length_m", spec.grade_blend_length_m)?;
    ck.non_negative("kerb_width_m", spec.kerb_width_m)?;
    ck.non_negative("runoff_width_m", spec.runoff_width_m)?;
    ck.positive("barrier_height_m", spec.barrier_height_m)?;
    if !spec.start_heading_deg.is_finite() {
        return Err(ck.fail("start_heading_deg", "expected a finite angle in degrees"));
    }
    for (name, s) in [
        ("road", spec.surfaces.road),
        ("kerb", spec.surfaces.kerb),
        ("grass", spec.surfaces.grass),
        ("barrier", spec.surfaces.barrier),
    ] {
        ck.range(&format!("surfaces.{name}.friction"), s.friction, 0.0, 5.0)?;
        ck.range(&format!("surfaces.{name}.rolling_resistance"), s.rolling_resistance, 0.0, 1.0)?;
    }
    if spec.segments.len() < 2 {
        return Err(ck.fail(
            "segment",
            format!("expected at least 2 segments, got {}", spec.segments.len()),
        ));
    }
    let mut out = Vec::new();
    for (i, seg) in spec.segments.iter().enumerate() {
        let f = |k: &str| seg_field(i, seg, k);
        ck.range(&f("grade_pct"), seg.grade_pct, -50.0, 50.0)?;
        ck.range(&f("bank_deg"), seg.bank_deg, -45.0, 45.0)?;
        if let Some(w) = seg.width_m {
            ck.positive(&f("width_m"), w)?;
        }
        if let Some(b) = seg.bumps {
            ck.range(&f("bumps.rms_height_m"), b.rms_height_m, 0.0, 0.5)?;
            ck.range(&f("bumps.wavelength_m"), b.wavelength_m, 2.0 * spec.mesh_step_m, 1000.0)
                .map_err(|e| ConfigError {
                    message: format!(
                        "{} (at least twice mesh_step_m to be resolved by the mesh)",
                        e.message
                    ),
                    ..e
                })?;
        }
        match seg.kind {
            SegmentKind::Straight => {
                let len = seg
                    .length_m
                    .ok_or_else(|| ck.fail(&f("length_m"), "a straight needs length_m (m)"))?;
                ck.positive(&f("length_m"), len)?;
                for (k, v) in [
                    ("arc_deg", seg.arc_deg),
                    ("radius_start_m", seg.radius_start_m),
                    ("radius_end_m", seg.radius_end_m),
                ] {
                    if v.is_some() {
                        return Err(
                            ck.fail(&f(k), "a straight takes only length_m, not curve keys")
                        );
                    }
                }
                out.push(Piece { curvature_1pm: 0.0, length_m: len, segment: i });
            }
            SegmentKind::Left | SegmentKind::Right => {
                if seg.length_m.is_some() {
                    return Err(ck.fail(
                        &f("length_m"),
                        "a curve is given by arc_deg and radius_start_m, not length_m",
                    ));
                }
                let arc_deg = seg.arc_deg.ok_or_else(|| {
                    ck.fail(&f("arc_deg"), "a curve needs arc_deg (degrees, > 0)")
                })?;
                ck.range(&f("arc_deg"), arc_deg, 1e-6, 360.0)?;
                let r0 = seg.radius_start_m.ok_or_else(|| {
                    ck.fail(&f("radius_start_m"), "a curve needs radius_start_m (m, > 0)")
                })?;
                ck.positive(&f("radius_start_m"), r0)?;
                let r1 = seg.radius_end_m.unwrap_or(r0);
                ck.positive(&f("radius_end_m"), r1)?;
                let sign = if seg.kind == SegmentKind::Left { 1.0 } else { -1.0 };
                let arc = arc_deg.to_radians();
                let nominal = arc * (r0 + r1) / 2.0;
                let steps = (nominal / spec.profile_step_m).floor() as usize + 1;
                if r0 == r1 || steps == 1 {
                    let r = (r0 + r1) / 2.0;
                    out.push(Piece { curvature_1pm: sign / r, length_m: arc * r, segment: i });
                } else {
                    let dr = (r1 - r0) / (steps - 1) as f64;
                    let mut len = nominal / steps as f64;
                    let turned: f64 = (0..steps).map(|k| len / (r0 + k as f64 * dr)).sum();
                    len *= arc / turned;
                    for k in 0..steps {
                        out.push(Piece {
                            curvature_1pm: sign / (r0 + k as f64 * dr),
                            length_m: len,
                            segment: i,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// Pose in the plane after following `pieces` from the origin with heading `psi0`.
fn integrate_end(pieces: &[Piece], psi0: f64, extra_curvature: f64) -> (f64, f64, f64) {
    let (mut x, mut y, mut psi) = (0.0, 0.0, psi0);
    for p in pieces {
        let (nx, ny, npsi) = advance(x, y, psi, p.curvature_1pm + extra_curvature, p.length_m);
        x = nx;
        y = ny;
        psi = npsi;
    }
    (x, y, psi)
}

/// Exact motion along an arc of curvature `k` for `u` metres.
#[inline]
pub fn advance(x: f64, y: f64, psi: f64, k: f64, u: f64) -> (f64, f64, f64) {
    let dpsi = k * u;
    if dpsi.abs() < 1e-9 {
        let (s, c) = (psi + 0.5 * dpsi).sin_cos();
        (x + u * c, y + u * s, psi + dpsi)
    } else {
        let p1 = psi + dpsi;
        (x + (p1.sin() - psi.sin()) / k, y - (p1.cos() - psi.cos()) / k, p1)
    }
}

/// The closure correction: a uniform curvature offset and the end-point error it leaves.
#[derive(Debug, Clone, Copy)]
pub struct Closure {
    pub curvature_offset_1pm: f64,
    /// Heading error removed, rad.
    pub heading_error_rad: f64,
    /// Position error (x, y) distributed as a shear, m.
    pub position_error_m: (f64, f64),
    /// +1 for a counter-clockwise loop, −1 for clockwise.
    pub direction: f64,
}

/// Checks that the pieces form a loop and computes the correction that closes it exactly.
pub fn closure(
    pieces: &[Piece],
    psi0: f64,
    spec: &TrackSpec,
    file: &Path,
) -> Result<Closure, ConfigError> {
    let length: f64 = pieces.iter().map(|p| p.length_m).sum();
    let turned: f64 = pieces.iter().map(|p| p.curvature_1pm * p.length_m).sum();
    let turns = (turned / TAU).round();
    let last = spec.segments.last().map(|s| s.name.as_str()).unwrap_or("");
    let ck = Check { file };
    if turns.abs() != 1.0 {
        return Err(ck.fail(
            "segment",
            format!("the segments turn by {:.1}° in all; a closed loop turns by ±360° (check the arcs up to the last segment \"{last}\")", turned.to_degrees()),
        ));
    }
    let heading_error = turned - turns * TAU;
    if heading_error.abs() > MAX_HEADING_CLOSURE_RAD {
        return Err(ck.fail(
            "segment",
            format!(
                "the track cannot close: after the last segment \"{last}\" the heading is off by {:.2}° (at most {:.1}° is distributed)",
                heading_error.to_degrees(),
                MAX_HEADING_CLOSURE_RAD.to_degrees()
            ),
        ));
    }
    let k_off = -heading_error / length;
    let (x, y, _) = integrate_end(pieces, psi0, k_off);
    let gap = x.hypot(y);
    if gap > MAX_POSITION_CLOSURE_FRACTION * length {
        return Err(ck.fail(
            "segment",
            format!(
                "the track cannot close: the end of the last segment \"{last}\" is {gap:.1} m from the start (at most {:.1} m, 1 % of the length, is distributed)",
                MAX_POSITION_CLOSURE_FRACTION * length
            ),
        ));
    }
    Ok(Closure {
        curvature_offset_1pm: k_off,
        heading_error_rad: heading_error,
        position_error_m: (x, y),
        direction: turns,
    })
}
