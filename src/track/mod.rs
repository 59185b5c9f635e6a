//! Tracks: a closed centreline from TORCS-style segments, its geometry queries, and the triangle
//! mesh (road, kerbs, grass, barriers, with the bumps in it) shared by physics and renderer.
//!
//! World frame: x east, y north, z up (m). The centreline is parameterised by arc length `s`
//! (m, in the plane), the lateral offset `d` is positive to the left of the driving direction.

pub mod bumps;
pub mod centerline_import;
pub mod centreline;
pub mod colliders;
pub mod generate;
pub mod mesh;
pub mod path;
pub mod spec;
pub mod torcs;

use crate::config::{Check, ConfigError, load_toml, parse_toml};
pub use colliders::{GROUP_BARRIER, GROUP_CAR, GROUP_GROUND, TrackColliders};
pub use mesh::{Material, MeshChunk};
pub use path::{LateralGrid, TrackPath};
pub use spec::{KerbSides, SegmentKind, SurfaceSpec, TrackSpec};
use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

/// A sample of the centreline, every `ds_m` along it.
#[derive(Debug, Clone, Copy)]
pub struct CentrelineSample {
    pub s_m: f64,
    pub pos_m: [f64; 3],
    /// Heading of the tangent in the plane, rad, counter-clockwise from +x (unwrapped).
    pub heading_rad: f64,
    /// Signed plan curvature, 1/m (positive turns left).
    pub curvature_1pm: f64,
    /// dz/ds (grade as a ratio).
    pub slope: f64,
    /// Banking, rad (positive raises the left edge).
    pub bank_rad: f64,
    pub half_width_m: f64,
    pub segment: u32,
}

/// Per-segment facts after building.
#[derive(Debug, Clone)]
pub struct SegmentInfo {
    pub name: String,
    pub kind: SegmentKind,
    pub s_start_m: f64,
    pub length_m: f64,
    pub kerb_left: bool,
    pub kerb_right: bool,
    pub bumps: bumps::SegmentBumps,
    pub grade: f64,
    pub bank_rad: f64,
    pub half_width_m: f64,
}

/// Where a world point lies relative to the track.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackCoord {
    /// Distance along the centreline from the start line, m, in [0, length).
    pub s_m: f64,
    /// Lateral offset from the centreline, m, positive left.
    pub lateral_m: f64,
    /// Offset / half-width: ±1 at the road edges (+1 left), 0 on the centreline (TORCS `trackPos`).
    pub track_pos: f64,
    /// Track heading at `s_m`, rad (wrapped to (−π, π]).
    pub heading_rad: f64,
}

/// A local frame of the road at some s.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub pos_m: [f64; 3],
    /// Unit tangent (driving direction, follows the grade).
    pub tangent: [f64; 3],
    /// Unit lateral vector to the left (follows the banking).
    pub left: [f64; 3],
    /// Unit road normal.
    pub up: [f64; 3],
    pub heading_rad: f64,
    pub half_width_m: f64,
}

/// A built track.
#[derive(Debug, Clone)]
pub struct Track {
    pub name: String,
    /// The file it came from (for messages).
    pub file: PathBuf,
    pub length_m: f64,
    /// +1 counter-clockwise, −1 clockwise.
    pub direction: f64,
    pub segments: Vec<SegmentInfo>,
    pub samples: Vec<CentrelineSample>,
    /// Spacing of `samples`, m.
    pub ds_m: f64,
    pub spec: TrackSpec,
    /// The closure correction that was applied: heading (rad) and position (m) errors.
    pub closure_heading_error_rad: f64,
    pub closure_position_error_m: f64,
}

/// How far (m) around the hint `project` searches.
pub const PROJECT_WINDOW_M: f64 = 40.0;

/// Index of the sample nearest to lap distance `s_m` (any lap: wrapped) among `n` samples `ds_m`
/// apart from the start line: how profiles kept per centreline sample are read.
#[inline]
pub fn nearest_sample_index(s_m: f64, ds_m: f64, n: usize) -> usize {
    ((s_m / ds_m).round() as isize).rem_euclid(n as isize) as usize
}

#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let mut x = (a + PI).rem_euclid(TAU) - PI;
    if x <= -PI {
        x += TAU;
    }
    x
}

impl Track {
    /// Loads and builds a track file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let spec: TrackSpec = load_toml(path)?;
        Self::build(spec, path)
    }

    /// Parses track TOML text (`file` is only used in messages).
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        Self::build(parse_toml(text, file)?, file)
    }

    /// Builds the centreline, closes it and checks it for self-overlap.
    pub fn build(spec: TrackSpec, file: &Path) -> Result<Self, ConfigError> {
        let ck = Check { file };
        let pieces = centreline::pieces(&spec, file)?;
        let psi0 = spec.start_heading_deg.to_radians();
        let closure = centreline::closure(&pieces, psi0, &spec, file)?;
        let length: f64 = pieces.iter().map(|p| p.length_m).sum();

        // Segment table.
        let mut segments = Vec::with_capacity(spec.segments.len());
        let mut s0 = 0.0;
        for (i, seg) in spec.segments.iter().enumerate() {
            let len: f64 = pieces.iter().filter(|p| p.segment == i).map(|p| p.length_m).sum();
            let kerbs = seg.kerbs.unwrap_or(KerbSides::Inside);
            let (kl, kr) = match kerbs {
                KerbSides::None => (false, false),
                KerbSides::Left => (true, false),
                KerbSides::Right => (false, true),
                KerbSides::Both => (true, true),
                KerbSides::Inside => {
                    (seg.kind == SegmentKind::Left, seg.kind == SegmentKind::Right)
                }
            };
            let bumps = seg
                .bumps
                .map(|b| {
                    bumps::SegmentBumps::new(spec.bump_seed, i, b.rms_height_m, b.wavelength_m)
                })
                .unwrap_or_default();
            segments.push(SegmentInfo {
                name: seg.name.clone(),
                kind: seg.kind,
                s_start_m: s0,
                length_m: len,
                kerb_left: kl,
                kerb_right: kr,
                bumps,
                grade: seg.grade_pct / 100.0,
                bank_rad: seg.bank_deg.to_radians(),
                half_width_m: seg.width_m.unwrap_or(spec.width_m) / 2.0,
            });
            s0 += len;
        }

        // Plan positions at equally spaced samples, with the closure correction.
        let n = (length / spec.sample_step_m).round().max(8.0) as usize;
        let ds = length / n as f64;
        let mut samples = Vec::with_capacity(n);
        let (mut x, mut y, mut psi) = (0.0f64, 0.0f64, psi0);
        let mut piece = 0usize;
        let mut u_in_piece = 0.0f64; // distance already travelled inside `piece`
        let mut s_piece_start = 0.0f64;
        for i in 0..n {
            let s = i as f64 * ds;
            // advance (x, y, psi) to s
            loop {
                let p = pieces[piece];
                let end = s_piece_start + p.length_m;
                let k = p.curvature_1pm + closure.curvature_offset_1pm;
                if s <= end || piece + 1 == pieces.len() {
                    let du = s - s_piece_start - u_in_piece;
                    (x, y, psi) = centreline::advance(x, y, psi, k, du);
                    u_in_piece += du;
                    break;
                }
                let du = p.length_m - u_in_piece;
                (x, y, psi) = centreline::advance(x, y, psi, k, du);
                s_piece_start = end;
                u_in_piece = 0.0;
                piece += 1;
            }
            let p = pieces[piece];
            let f = s / length;
            samples.push(CentrelineSample {
                s_m: s,
                pos_m: [
                    x - closure.position_error_m.0 * f,
                    y - closure.position_error_m.1 * f,
                    0.0,
                ],
                heading_rad: psi,
                curvature_1pm: p.curvature_1pm + closure.curvature_offset_1pm,
                slope: 0.0,
                bank_rad: 0.0,
                half_width_m: 0.0,
                segment: p.segment as u32,
            });
        }

        let mut track = Track {
            name: spec.name.clone(),
            file: file.to_path_buf(),
            length_m: length,
            direction: closure.direction,
            segments,
            samples,
            ds_m: ds,
            spec,
            closure_heading_error_rad: closure.heading_error_rad,
            closure_position_error_m: closure.position_error_m.0.hypot(closure.position_error_m.1),
        };

        // Blended grade, banking and width; elevation by integrating the grade, closed linearly.
        for i in 0..n {
            let s = track.samples[i].s_m;
            track.samples[i].slope =
                track.blend_over(s, track.spec.grade_blend_length_m, |seg, _| seg.grade);
            track.samples[i].bank_rad = track.blend(s, |seg, _| seg.bank_rad);
            track.samples[i].half_width_m = track.blend(s, |seg, _| seg.half_width_m);
        }
        let mut z = vec![0.0f64; n + 1];
        for i in 0..n {
            let a = track.samples[i].slope;
            let b = track.samples[(i + 1) % n].slope;
            z[i + 1] = z[i] + 0.5 * (a + b) * ds;
        }
        let dz = z[n];
        for i in 0..n {
            track.samples[i].pos_m[2] = z[i] - dz * (i as f64 / n as f64);
            track.samples[i].slope -= dz / length;
        }

        // Curvature tighter than the half width folds the inner edge onto itself.
        for smp in &track.samples {
            let reach = smp.half_width_m + track.spec.kerb_width_m;
            if smp.curvature_1pm.abs() * reach >= 1.0 {
                let seg = &track.segments[smp.segment as usize];
                return Err(ck.fail(
                    &format!("segment[{}] \"{}\"", smp.segment, seg.name),
                    format!(
                        "radius {:.1} m is smaller than the half width plus kerb ({reach:.1} m): the road would overlap itself",
                        1.0 / smp.curvature_1pm.abs()
                    ),
                ));
            }
        }
        track.check_overlap(file)?;
        Ok(track)
    }

    /// Checks that no part of the road comes near another part (plan view). Parts closer in arc
    /// length than a half circle around the road width are neighbours, not overlaps.
    fn check_overlap(&self, file: &Path) -> Result<(), ConfigError> {
        let step = ((2.0 / self.ds_m).round() as usize).max(1);
        let idx: Vec<usize> = (0..self.samples.len()).step_by(step).collect();
        let outer = self.spec.kerb_width_m + self.spec.runoff_width_m;
        for (a, &i) in idx.iter().enumerate() {
            let si = &self.samples[i];
            for &j in &idx[a + 1..] {
                let sj = &self.samples[j];
                let gap_s = (sj.s_m - si.s_m).abs();
                let arc = gap_s.min(self.length_m - gap_s);
                let w = si.half_width_m + sj.half_width_m;
                if arc <= PI * (w + 2.0 * outer) {
                    continue;
                }
                let d = (si.pos_m[0] - sj.pos_m[0]).hypot(si.pos_m[1] - sj.pos_m[1]);
                // the barrier of one part must not stand on the road of another
                let limit = w.max(si.half_width_m + outer).max(sj.half_width_m + outer);
                if d < limit {
                    let (na, nb) = (
                        &self.segments[si.segment as usize].name,
                        &self.segments[sj.segment as usize].name,
                    );
                    return Err(Check { file }.fail(
                        &format!("segment[{}] \"{na}\"", si.segment),
                        format!(
                            "the track overlaps itself: at s = {:.0} m it passes {d:.1} m from segment \"{nb}\" at s = {:.0} m (needs at least {limit:.1} m including kerb and run-off)",
                            si.s_m, sj.s_m
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Segment index containing `s` (wrapped).
    pub fn segment_at(&self, s: f64) -> usize {
        let s = s.rem_euclid(self.length_m);
        match self.segments.binary_search_by(|seg| seg.s_start_m.partial_cmp(&s).unwrap()) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        }
    }

    /// Blends a per-segment quantity `f(segment, u)` (u = metres past that segment's start) across
    /// segment boundaries with linear ramps of `blend_length_m` (shortened on short segments).
    pub fn blend(&self, s: f64, f: impl Fn(&SegmentInfo, f64) -> f64) -> f64 {
        self.blend_over(s, self.spec.blend_length_m, f)
    }

    /// [`Track::blend`] with an explicit blend length, m.
    pub fn blend_over(
        &self,
        s: f64,
        blend_length_m: f64,
        f: impl Fn(&SegmentInfo, f64) -> f64,
    ) -> f64 {
        let s = s.rem_euclid(self.length_m);
        let n = self.segments.len();
        let i = self.segment_at(s);
        let seg = &self.segments[i];
        let u = s - seg.s_start_m;
        let v = f(seg, u);
        let half = |a: &SegmentInfo, b: &SegmentInfo| {
            (0.5 * blend_length_m).min(0.5 * a.length_m).min(0.5 * b.length_m)
        };
        let prev = &self.segments[(i + n - 1) % n];
        let next = &self.segments[(i + 1) % n];
        let b0 = half(prev, seg);
        if b0 > 0.0 && u < b0 {
            let w = 0.5 + 0.5 * u / b0;
            let u_prev = (s - prev.s_start_m).rem_euclid(self.length_m);
            return w * v + (1.0 - w) * f(prev, u_prev);
        }
        let b1 = half(seg, next);
        let left = seg.length_m - u;
        if b1 > 0.0 && left < b1 {
            let w = 0.5 + 0.5 * left / b1;
            let u_next = u - seg.length_m;
            return w * v + (1.0 - w) * f(next, u_next);
        }
        v
    }

    /// Road-surface bump height at (s, d), m, along the road normal.
    pub fn bump_height(&self, s: f64, d: f64) -> f64 {
        self.blend(
            s,
            |seg, u| {
                if seg.bumps.waves.is_empty() { 0.0 } else { seg.bumps.height(u, d) }
            },
        )
    }

    /// Index of the sample at or before `s` and the fraction towards the next one.
    #[inline]
    fn locate(&self, s: f64) -> (usize, usize, f64) {
        let n = self.samples.len();
        let x = s.rem_euclid(self.length_m) / self.ds_m;
        let i = (x.floor() as usize).min(n - 1);
        (i, (i + 1) % n, x - i as f64)
    }

    /// The road frame at arc length `s` (interpolated between samples).
    pub fn frame(&self, s: f64) -> Frame {
        let (i, j, t) = self.locate(s);
        let (a, b) = (&self.samples[i], &self.samples[j]);
        let lerp = |p: f64, q: f64| p + (q - p) * t;
        // (the last interval wraps back to sample 0)
        let pos = [
            lerp(a.pos_m[0], b.pos_m[0]),
            lerp(a.pos_m[1], b.pos_m[1]),
            lerp(a.pos_m[2], b.pos_m[2]),
        ];
        let dpsi = wrap_angle(b.heading_rad - a.heading_rad);
        let psi = a.heading_rad + dpsi * t;
        let slope = lerp(a.slope, b.slope);
        let bank = lerp(a.bank_rad, b.bank_rad);
        let (sp, cp) = psi.sin_cos();
        let g = slope.atan();
        let (sg, cg) = g.sin_cos();
        let tangent = [cp * cg, sp * cg, sg];
        let (sb, cb) = bank.sin_cos();
        let left = [-sp * cb, cp * cb, sb];
        let up = cross(tangent, left);
        Frame {
            pos_m: pos,
            tangent,
            left,
            up: normalize(up),
            heading_rad: wrap_angle(psi),
            half_width_m: lerp(a.half_width_m, b.half_width_m),
        }
    }

    /// World position of the road surface at (s, d); with `bumps` the bump field is added.
    pub fn surface_point(&self, s: f64, d: f64, bumps: bool) -> [f64; 3] {
        let f = self.frame(s);
        let h = if bumps { self.bump_height(s, d) } else { 0.0 };
        [
            f.pos_m[0] + d * f.left[0] + h * f.up[0],
            f.pos_m[1] + d * f.left[1] + h * f.up[1],
            f.pos_m[2] + d * f.left[2] + h * f.up[2],
        ]
    }

    /// Projects a world point onto the centreline. With `hint_s` (the previous s of the same
    /// object) only ±[`PROJECT_WINDOW_M`] around it is searched, which keeps the answer right where
    /// two parts of the track pass close to each other; without it the whole track is searched.
    pub fn project(&self, p: [f64; 3], hint_s: Option<f64>) -> TrackCoord {
        let n = self.samples.len();
        let d2 = |i: usize| {
            let q = self.samples[i].pos_m;
            let (dx, dy, dz) = (p[0] - q[0], p[1] - q[1], p[2] - q[2]);
            dx * dx + dy * dy + dz * dz
        };
        let best = match hint_s {
            Some(h) => {
                let (c, _, _) = self.locate(h);
                let w = (PROJECT_WINDOW_M / self.ds_m).ceil() as isize;
                let mut best = (f64::INFINITY, c);
                for o in -w..=w {
                    let i = (c as isize + o).rem_euclid(n as isize) as usize;
                    let v = d2(i);
                    if v < best.0 {
                        best = (v, i);
                    }
                }
                best.1
            }
            None => {
                let stride = 8usize;
                let mut best = (f64::INFINITY, 0usize);
                for i in (0..n).step_by(stride) {
                    let v = d2(i);
                    if v < best.0 {
                        best = (v, i);
                    }
                }
                let mut fine = best;
                for o in -(stride as isize)..=(stride as isize) {
                    let i = (best.1 as isize + o).rem_euclid(n as isize) as usize;
                    let v = d2(i);
                    if v < fine.0 {
                        fine = (v, i);
                    }
                }
                fine.1
            }
        };
        // Refine on the two polyline pieces around the best sample (plan view).
        let mut out = (f64::INFINITY, 0.0f64);
        for (a, b) in [((best + n - 1) % n, best), (best, (best + 1) % n)] {
            let (pa, pb) = (self.samples[a].pos_m, self.samples[b].pos_m);
            let (ex, ey) = (pb[0] - pa[0], pb[1] - pa[1]);
            let len2 = ex * ex + ey * ey;
            let t = (((p[0] - pa[0]) * ex + (p[1] - pa[1]) * ey) / len2).clamp(0.0, 1.0);
            let (qx, qy) = (pa[0] + t * ex - p[0], pa[1] + t * ey - p[1]);
            let dist = qx * qx + qy * qy;
            if dist < out.0 {
                out = (dist, self.samples[a].s_m + t * self.ds_m);
            }
        }
        // Newton steps on the interpolated frame, so `project` inverts `surface_point` exactly.
        let mut s = out.1.rem_euclid(self.length_m);
        for _ in 0..2 {
            let f = self.frame(s);
            let (sp, cp) = f.heading_rad.sin_cos();
            let (ex, ey) = (p[0] - f.pos_m[0], p[1] - f.pos_m[1]);
            let along = ex * cp + ey * sp;
            let lat = -ex * sp + ey * cp;
            let (i, _, _) = self.locate(s);
            let k = self.samples[i].curvature_1pm;
            s = (s + along / (1.0 - k * lat).max(0.1)).rem_euclid(self.length_m);
        }
        let f = self.frame(s);
        let (sp, cp) = f.heading_rad.sin_cos();
        let lat_plan = (p[0] - f.pos_m[0]) * -sp + (p[1] - f.pos_m[1]) * cp;
        let (_, j, _) = self.locate(s);
        let bank = self.samples[j].bank_rad;
        let lateral = lat_plan / bank.cos();
        TrackCoord {
            s_m: s,
            lateral_m: lateral,
            track_pos: lateral / f.half_width_m,
            heading_rad: f.heading_rad,
        }
    }

    /// Signed distance from `s_from` to `s_to` along the loop, m, in (−L/2, L/2].
    pub fn delta_s(&self, s_from: f64, s_to: f64) -> f64 {
        let l = self.length_m;
        let mut d = (s_to - s_from).rem_euclid(l);
        if d > l / 2.0 {
            d -= l;
        }
        d
    }

    /// Surface properties of a material.
    pub fn surface(&self, m: Material) -> SurfaceSpec {
        match m {
            Material::Road => self.spec.surfaces.road,
            Material::Kerb => self.spec.surfaces.kerb,
            Material::Grass => self.spec.surfaces.grass,
            Material::Barrier => self.spec.surfaces.barrier,
        }
    }

    /// The corner sequence: maximal runs of same-direction curves, as a string of `L`/`R`.
    pub fn corner_sequence(&self) -> String {
        let mut out = String::new();
        let mut last = SegmentKind::Straight;
        for seg in &self.segments {
            if seg.kind != last && seg.kind != SegmentKind::Straight {
                out.push(if seg.kind == SegmentKind::Left { 'L' } else { 'R' });
            }
            last = seg.kind;
        }
        out
    }

    /// Summary figures of the track (for `griplimit track`).
    pub fn facts(&self) -> TrackFacts {
        let chunks = self.mesh_chunks();
        let (min_z_m, max_z_m) = self
            .samples
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), s| (a.min(s.pos_m[2]), b.max(s.pos_m[2])));
        let max_curvature_1pm =
            self.samples.iter().map(|s| s.curvature_1pm.abs()).fold(0.0, f64::max);
        TrackFacts {
            min_radius_m: 1.0 / max_curvature_1pm,
            min_z_m,
            max_z_m,
            mesh_chunks: chunks.len(),
            mesh_triangles: chunks.iter().map(|c| c.triangles.len()).sum(),
        }
    }
}

/// Summary figures of a track: [`Track::facts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackFacts {
    /// Tightest centreline radius, m (infinite on a track without curves).
    pub min_radius_m: f64,
    /// Lowest and highest centreline point, m.
    pub min_z_m: f64,
    pub max_z_m: f64,
    pub mesh_chunks: usize,
    pub mesh_triangles: usize,
}

#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline]
pub fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}
