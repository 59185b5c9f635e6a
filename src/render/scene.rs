//! What the camera sees, as triangles in draw chunks: the track mesh (road, kerbs, grass,
//! barriers), a strip of terrain beyond the barriers, and roadside objects (trees, advertising
//! boards, 150/100/50 m distance markers before the corners) that make speed and yaw rate visible
//! as optical flow. Objects are placed deterministically from the track's `bump_seed`.

use crate::track::{Material, SegmentKind, Track};
use bytemuck::{Pod, Zeroable};
use chacha20::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Material code of roadside objects (coloured by their vertex colour).
pub const OBJECT: f32 = 4.0;

/// One vertex: world position (m), track coordinates (s, d, half width in m; material code), colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct Vertex {
    pub pos: [f32; 3],
    pub track: [f32; 4],
    pub color: [f32; 3],
}

/// A range of the vertex buffer drawn with one call, with its bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawRange {
    pub first: u32,
    pub count: u32,
    pub center: [f32; 3],
    pub radius: f32,
}

/// A chunk of the scene along s, at two levels of detail: small pieces near the camera (llvmpipe
/// clips a draw with vertices behind the camera slowly, at a cost growing with the draw's size,
/// so the pieces around the camera must be small), a few coarse ranges farther away. The levels'
/// ranges are indices into [`Scene::near`] and [`Scene::far`], where the chunks' ranges lie back
/// to back in chunk order (culling walks them in memory order).
#[derive(Debug, Clone, PartialEq)]
pub struct DrawChunk {
    /// Centre of the chunk's road and the distance from it to the chunk's ends, for the choice of
    /// the level of detail, m.
    pub road_center: [f32; 3],
    pub road_half_length: f32,
    /// Near level: per row (every `NEAR_STEP_M`, bumps included) the road with its kerbs, the left
    /// side, the right side; then the terrain beyond each barrier (at the far level's rows: it has
    /// no bumps and the barriers hide most of it); then each object.
    pub near: std::ops::Range<u32>,
    /// Far level (rows every `COARSE_STEP_M`, fewer strips, no bumps): the road, the left side and
    /// the right side (each with its terrain), the objects.
    pub far: std::ops::Range<u32>,
}

fn bounds(first: u32, verts: &[Vertex]) -> DrawRange {
    let mut lo = [f32::MAX; 3];
    let mut hi = [f32::MIN; 3];
    for v in verts {
        for a in 0..3 {
            lo[a] = lo[a].min(v.pos[a]);
            hi[a] = hi[a].max(v.pos[a]);
        }
    }
    let center = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0];
    let radius = verts
        .iter()
        .map(|v| {
            ((v.pos[0] - center[0]).powi(2)
                + (v.pos[1] - center[1]).powi(2)
                + (v.pos[2] - center[2]).powi(2))
            .sqrt()
        })
        .fold(0.0, f32::max);
    DrawRange { first, count: verts.len() as u32, center, radius }
}

/// The whole scene: non-indexed triangles (each vertex carries its triangle's material).
#[derive(Debug, Clone)]
pub struct Scene {
    pub vertices: Vec<Vertex>,
    pub chunks: Vec<DrawChunk>,
    /// The near-level draw ranges of every chunk.
    pub near: Vec<DrawRange>,
    /// The far-level draw ranges of every chunk.
    pub far: Vec<DrawRange>,
}

/// Row spacing of the near level of detail, m.
pub const NEAR_STEP_M: f64 = 2.0;
/// Row spacing of the coarse level of detail in bends, m (on straights: one row per chunk).
pub const COARSE_STEP_M: f64 = 5.0;

/// Width of the terrain strip beyond the barriers, m.
pub const TERRAIN_WIDTH_M: f64 = 30.0;

struct Builder<'a> {
    track: &'a Track,
    out: Vec<Vertex>,
    layer: u32,
}

impl Builder<'_> {
    fn tri(
        &mut self,
        p: [[f64; 3]; 3],
        track: [[f64; 2]; 3],
        hw: f64,
        material: f32,
        color: [f32; 3],
    ) {
        for k in 0..3 {
            self.out.push(Vertex {
                pos: [p[k][0] as f32, p[k][1] as f32, p[k][2] as f32],
                track: [track[k][0] as f32, track[k][1] as f32, hw as f32, material],
                color,
            });
        }
    }

    /// An object quad a-b-c-d (counter-clockwise seen from its front).
    fn quad(&mut self, a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], color: [f32; 3]) {
        let z = [[0.0; 2]; 3];
        self.tri([a, b, c], z, 0.0, OBJECT, color);
        self.tri([a, c, d], z, 0.0, OBJECT, color);
    }

    /// A point at (s, d) on the ground of the track (no bumps), raised by `up_m` along world z.
    fn at(&self, s: f64, d: f64, up_m: f64) -> [f64; 3] {
        let mut p = self.track.surface_point(s, d, false);
        p[2] += up_m;
        p
    }

    /// A vertical board facing the road at lap distance `s`, its centre `d` to the side.
    #[allow(clippy::too_many_arguments)] // a board's place, size and colour, each a number of the track frame
    fn board(
        &mut self,
        s: f64,
        d: f64,
        width: f64,
        z0: f64,
        z1: f64,
        color: [f32; 3],
        toward_road: f64,
    ) {
        let f = self.track.frame(s);
        let t = [f.tangent[0], f.tangent[1], 0.0];
        let base = self.at(s, d, 0.0);
        let half = 0.5 * width;
        // order the corners so the front faces the road
        let (l, r) = if toward_road > 0.0 { (-half, half) } else { (half, -half) };
        // layers drawn later sit 2 cm closer to the road, so bars show on their board
        let lift = 0.02 * self.layer as f64;
        self.layer += 1;
        let q = |u: f64, z: f64| {
            [
                base[0] + u * t[0] + lift * toward_road * f.left[0],
                base[1] + u * t[1] + lift * toward_road * f.left[1],
                base[2] + z,
            ]
        };
        self.quad(q(l, z0), q(r, z0), q(r, z1), q(l, z1), color);
    }
}

impl Scene {
    /// Builds the scene of `track`.
    pub fn build(track: &Track) -> Self {
        let spec = &track.spec;
        let mut rng = ChaCha8Rng::seed_from_u64(spec.bump_seed ^ 0x005E_ED0B_1EC7_u64);
        let mut b = Builder { track, out: Vec::new(), layer: 0 };
        let mut chunks = Vec::new();
        let mut coarse: Vec<Vertex> = Vec::new();
        let mut near_ranges: Vec<DrawRange> = Vec::new();
        let mut far_ranges: Vec<DrawRange> = Vec::new();
        let edge = |hw: f64| hw + spec.kerb_width_m + spec.runoff_width_m;

        // corner starts, for the distance markers: (s, outside side sign)
        let mut corners = Vec::new();
        for (i, seg) in track.segments.iter().enumerate() {
            let prev = &track.segments[(i + track.segments.len() - 1) % track.segments.len()];
            if seg.kind != SegmentKind::Straight && prev.kind == SegmentKind::Straight {
                let outside = if seg.kind == SegmentKind::Left { -1.0 } else { 1.0 };
                corners.push((seg.s_start_m, outside));
            }
        }

        for chunk in track.mesh_chunks() {
            let near_start = near_ranges.len() as u32;
            let pieces = &mut near_ranges;
            // the near level: rows every `NEAR_STEP_M` with the bumps, a piece per row and group
            // (road with kerbs, left side, right side)
            for row in ground(track, &chunk, NEAR_STEP_M, 4, true) {
                for group in row {
                    let start = b.out.len() as u32;
                    b.out.extend_from_slice(&group);
                    pieces.push(bounds(start, &b.out[start as usize..]));
                }
            }
            // the terrain beyond the barriers has no bumps and is mostly hidden by them: the near
            // level takes the far level's rows for it, one piece per side
            let coarse_step = coarse_step_m(track, &chunk);
            let terrain_sides = terrain(track, &chunk, coarse_step);
            for side in &terrain_sides {
                let start = b.out.len() as u32;
                b.out.extend_from_slice(side);
                pieces.push(bounds(start, &b.out[start as usize..]));
            }
            let objects_start = b.out.len();
            // trees: one every ~12 m on a random side
            let mut s = chunk.s_start_m + rng.random_range(0.0..12.0);
            while s < chunk.s_end_m {
                let start = b.out.len() as u32;
                let side: f64 = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                let d = side
                    * (edge(track.frame(s).half_width_m)
                        + rng.random_range(4.0..TERRAIN_WIDTH_M - 2.0));
                let h = rng.random_range(6.0..13.0);
                let r = rng.random_range(1.5..3.0);
                let green = rng.random_range(0.25..0.45) as f32;
                let base = b.at(s, d, -0.2);
                let top = [base[0], base[1], base[2] + h];
                // crown: a three-sided pyramid; trunk: two crossed quads
                let ring: Vec<[f64; 3]> = (0..3)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 3.0 + 0.3;
                        [base[0] + r * a.cos(), base[1] + r * a.sin(), base[2] + 0.3 * h]
                    })
                    .collect();
                for k in 0..3 {
                    let (p, q) = (ring[k], ring[(k + 1) % 3]);
                    let shade = [1.0f32, 0.8, 0.65][k];
                    b.tri(
                        [p, q, top],
                        [[0.0; 2]; 3],
                        0.0,
                        OBJECT,
                        [0.08 * shade, green * shade, 0.08 * shade],
                    );
                }
                let trunk = 0.25;
                for a in [0.3f64, 0.3 + std::f64::consts::FRAC_PI_2] {
                    let (c, sn) = (trunk * a.cos(), trunk * a.sin());
                    let p0 = [base[0] - c, base[1] - sn, base[2]];
                    let p1 = [base[0] + c, base[1] + sn, base[2]];
                    b.quad(
                        p0,
                        p1,
                        [p1[0], p1[1], p1[2] + 0.3 * h],
                        [p0[0], p0[1], p0[2] + 0.3 * h],
                        [0.35, 0.22, 0.10],
                    );
                }
                pieces.push(bounds(start, &b.out[start as usize..]));
                s += rng.random_range(8.0..16.0);
            }
            // advertising boards every 120 m, alternating sides
            let k0 = (chunk.s_start_m / 120.0).ceil() as i64;
            let mut k = k0;
            while (k as f64) * 120.0 < chunk.s_end_m {
                let s = k as f64 * 120.0;
                let start = b.out.len() as u32;
                let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                let d = side * (edge(track.frame(s).half_width_m) + 1.5);
                b.layer = 0;
                b.board(s, d, 6.0, 0.3, 2.3, [0.95, 0.95, 0.95], -side);
                b.board(s, d, 6.0, 1.0, 1.6, [0.10, 0.25, 0.70], -side);
                pieces.push(bounds(start, &b.out[start as usize..]));
                k += 1;
            }
            // distance markers before corners, on the outside
            for &(sc, outside) in &corners {
                for (dist, bars) in [(150.0, 3), (100.0, 2), (50.0, 1)] {
                    let s = (sc - dist).rem_euclid(track.length_m);
                    if s < chunk.s_start_m || s >= chunk.s_end_m {
                        continue;
                    }
                    let d = outside * (edge(track.frame(s).half_width_m) + 0.5);
                    let start = b.out.len() as u32;
                    b.layer = 0;
                    b.board(s, d, 1.2, 1.0, 2.5, [0.97, 0.97, 0.97], -outside);
                    for j in 0..bars {
                        let z = 1.2 + 0.4 * j as f64;
                        b.board(s, d, 0.9, z, z + 0.25, [0.05, 0.05, 0.05], -outside);
                    }
                    pieces.push(bounds(start, &b.out[start as usize..]));
                }
            }
            // the far level, kept in its own list (appended after all near vertices)
            let near = near_start..near_ranges.len() as u32;
            let far_start = far_ranges.len() as u32;
            let far = &mut far_ranges;
            let rows = ground(track, &chunk, coarse_step, 1, false);
            for g in 0..3 {
                let start = coarse.len();
                for row in &rows {
                    coarse.extend_from_slice(&row[g]);
                }
                if g > 0 {
                    coarse.extend_from_slice(&terrain_sides[g - 1]);
                }
                far.push(bounds(start as u32, &coarse[start..]));
            }
            let start = coarse.len();
            coarse.extend_from_slice(&b.out[objects_start..]);
            if coarse.len() > start {
                far.push(bounds(start as u32, &coarse[start..]));
            }
            let mid = track.frame(0.5 * (chunk.s_start_m + chunk.s_end_m)).pos_m;
            let road_center = [mid[0] as f32, mid[1] as f32, mid[2] as f32];
            let road_half_length = (0.5 * (chunk.s_end_m - chunk.s_start_m)) as f32;
            let far = far_start..far_ranges.len() as u32;
            chunks.push(DrawChunk { road_center, road_half_length, near, far });
        }
        let offset = b.out.len() as u32;
        for r in &mut far_ranges {
            r.first += offset;
        }
        let mut vertices = b.out;
        vertices.extend_from_slice(&coarse);
        Scene { vertices, chunks, near: near_ranges, far: far_ranges }
    }
}

/// Rows of a chunk every `step_m` (or fewer, equal ones): (s0, s1, half width at s0, at s1).
fn rows(track: &Track, chunk: &crate::track::MeshChunk, step_m: f64) -> Vec<(f64, f64, f64, f64)> {
    let len = chunk.s_end_m - chunk.s_start_m;
    let n = (len / step_m).ceil().max(1.0) as usize;
    (0..n)
        .map(|r| {
            let s0 = chunk.s_start_m + len * r as f64 / n as f64;
            let s1 = chunk.s_start_m + len * (r + 1) as f64 / n as f64;
            (s0, s1, track.frame(s0).half_width_m, track.frame(s1).half_width_m)
        })
        .collect()
}

/// Two triangles of a strip of a row from lateral offsets `d0` to `d1` (m, at s0 and at s1),
/// raised by `z0` and `z1` (m), with the bump field where `bumps`: corners (s0, d0[0]) (s0, d1[0])
/// at s0 and (s1, d0[1]) (s1, d1[1]) at s1.
#[allow(clippy::too_many_arguments)]
fn strip(
    out: &mut Vec<Vertex>,
    track: &Track,
    row: (f64, f64, f64, f64),
    d0: [f64; 2],
    d1: [f64; 2],
    z0: [f64; 2],
    z1: [f64; 2],
    mat: f32,
    bumps: bool,
) {
    let (s0, s1, hw0, hw1) = row;
    let v = |s: f64, d: f64, z: f64, hw: f64| {
        let mut p = track.surface_point(s, d, bumps);
        p[2] += z;
        Vertex {
            pos: [p[0] as f32, p[1] as f32, p[2] as f32],
            track: [s as f32, d as f32, hw as f32, mat],
            color: [0.0; 3],
        }
    };
    let a0 = v(s0, d0[0], z0[0], hw0);
    let a1 = v(s0, d1[0], z1[0], hw0);
    let b0 = v(s1, d0[1], z0[1], hw1);
    let b1 = v(s1, d1[1], z1[1], hw1);
    out.extend_from_slice(&[a0, b0, b1, a0, b1, a1]);
}

/// The ground of one chunk as rows of three groups of triangles (road with its kerbs, the left
/// side, the right side), each side with its grass and barrier. Rows every `step_m`, the road in
/// `road_strips` strips, the bump field optional. A side without a kerb has its grass from the
/// road edge to the barrier in one strip.
fn ground(
    track: &Track,
    chunk: &crate::track::MeshChunk,
    step_m: f64,
    road_strips: usize,
    bumps: bool,
) -> Vec<[Vec<Vertex>; 3]> {
    let spec = &track.spec;
    let g = Material::Grass as u8 as f32;
    let kerb_mat = Material::Kerb as u8 as f32;
    let barrier = Material::Barrier as u8 as f32;
    let hb = spec.barrier_height_m;
    rows(track, chunk, step_m)
        .into_iter()
        .map(|row| {
            let (s0, s1, hw0, hw1) = row;
            let seg = &track.segments[track.segment_at(0.5 * (s0 + s1))];
            let k = [hw0 + spec.kerb_width_m, hw1 + spec.kerb_width_m];
            let e = [k[0] + spec.runoff_width_m, k[1] + spec.runoff_width_m];
            let mut road = Vec::new();
            for j in 0..road_strips {
                let f0 = -1.0 + 2.0 * j as f64 / road_strips as f64;
                let f1 = -1.0 + 2.0 * (j + 1) as f64 / road_strips as f64;
                strip(
                    &mut road,
                    track,
                    row,
                    [f0 * hw0, f0 * hw1],
                    [f1 * hw0, f1 * hw1],
                    [0.0; 2],
                    [0.0; 2],
                    Material::Road as u8 as f32,
                    bumps,
                );
            }
            let kerb = [seg.kerb_left, seg.kerb_right];
            if kerb[1] {
                strip(
                    &mut road,
                    track,
                    row,
                    [-k[0], -k[1]],
                    [-hw0, -hw1],
                    [0.0; 2],
                    [0.0; 2],
                    kerb_mat,
                    bumps,
                );
            }
            if kerb[0] {
                strip(&mut road, track, row, [hw0, hw1], k, [0.0; 2], [0.0; 2], kerb_mat, bumps);
            }
            let mut sides = [Vec::new(), Vec::new()];
            for (i, sign) in [(0usize, 1.0f64), (1, -1.0)] {
                let m = |a: [f64; 2]| [sign * a[0], sign * a[1]];
                let grass_from = if kerb[i] { k } else { [hw0, hw1] };
                strip(&mut sides[i], track, row, m(grass_from), m(e), [0.0; 2], [0.0; 2], g, bumps);
                strip(&mut sides[i], track, row, m(e), m(e), [0.0; 2], [hb; 2], barrier, bumps);
            }
            let [left, right] = sides;
            [road, left, right]
        })
        .collect()
}

/// The terrain strips beyond the barriers of one chunk (left, right): `TERRAIN_WIDTH_M` wide,
/// 0.2 m below the track's plane, no bumps, rows every `step_m`.
fn terrain(track: &Track, chunk: &crate::track::MeshChunk, step_m: f64) -> [Vec<Vertex>; 2] {
    let spec = &track.spec;
    let g = Material::Grass as u8 as f32;
    let mut sides = [Vec::new(), Vec::new()];
    for row in rows(track, chunk, step_m) {
        let (_, _, hw0, hw1) = row;
        let e = [
            hw0 + spec.kerb_width_m + spec.runoff_width_m,
            hw1 + spec.kerb_width_m + spec.runoff_width_m,
        ];
        let t = [e[0] + TERRAIN_WIDTH_M, e[1] + TERRAIN_WIDTH_M];
        for (i, sign) in [(0usize, 1.0f64), (1, -1.0)] {
            let m = |a: [f64; 2]| [sign * a[0], sign * a[1]];
            strip(&mut sides[i], track, row, m(e), m(t), [-0.2; 2], [-0.2; 2], g, false);
        }
    }
    sides
}

/// Row spacing of the far level (and of the terrain at both levels): one row per chunk on
/// straights (nothing to follow), `COARSE_STEP_M` in bends, m.
fn coarse_step_m(track: &Track, chunk: &crate::track::MeshChunk) -> f64 {
    let straight = [chunk.s_start_m, 0.5 * (chunk.s_start_m + chunk.s_end_m), chunk.s_end_m - 1e-6]
        .iter()
        .all(|&s| {
            track.segments[track.segment_at(s.rem_euclid(track.length_m))].kind
                == SegmentKind::Straight
        });
    if straight { chunk.s_end_m - chunk.s_start_m } else { COARSE_STEP_M }
}
