//! The track's triangle mesh, in chunks along s.
//!
//! Each cross-section row (every `mesh_step_m`) has 17 vertices, right to left: barrier top,
//! run-off edge, run-off middle, kerb outer edge, four road points, the centreline, four road
//! points, kerb outer edge, run-off middle, run-off edge, barrier top. The strips between them
//! carry a [`Material`]; a segment without a kerb on a side has grass in the kerb strip. The bump
//! field displaces every ground vertex along the road normal. Chunks of `chunk_length_m` each hold
//! their own vertices (the boundary row is repeated), so a chunk is one collider and one draw call.

use super::Track;

/// Road-surface material of a triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Material {
    Road = 0,
    Kerb = 1,
    Grass = 2,
    Barrier = 3,
}

/// A piece of the mesh covering `[s_start_m, s_end_m]`.
#[derive(Debug, Clone)]
pub struct MeshChunk {
    pub s_start_m: f64,
    pub s_end_m: f64,
    /// World positions, m.
    pub vertices: Vec<[f32; 3]>,
    /// Track coordinates of each vertex: (s, d) in m (for texturing: edge lines, kerb stripes).
    pub track_coords: Vec<[f32; 2]>,
    pub triangles: Vec<[u32; 3]>,
    /// One material per triangle.
    pub materials: Vec<Material>,
}

impl MeshChunk {
    /// Triangles of the given materials, re-indexed, for a collider.
    pub fn submesh(
        &self,
        keep: impl Fn(Material) -> bool,
    ) -> (Vec<[f32; 3]>, Vec<[u32; 3]>, Vec<Material>) {
        let mut map = vec![u32::MAX; self.vertices.len()];
        let (mut v, mut t, mut m) = (Vec::new(), Vec::new(), Vec::new());
        for (tri, &mat) in self.triangles.iter().zip(&self.materials) {
            if !keep(mat) {
                continue;
            }
            let mut out = [0u32; 3];
            for k in 0..3 {
                let vi = tri[k] as usize;
                if map[vi] == u32::MAX {
                    map[vi] = v.len() as u32;
                    v.push(self.vertices[vi]);
                }
                out[k] = map[vi];
            }
            t.push(out);
            m.push(mat);
        }
        (v, t, m)
    }
}

/// Lateral layout of one row: offsets (m, + left) and whether the vertex is a barrier top.
fn row_layout(hw: f64, kerb: f64, runoff: f64) -> [(f64, bool); 17] {
    let e = hw + kerb;
    let g = e + runoff;
    let mut out = [(0.0, false); 17];
    let right = [(-g, true), (-g, false), (-(e + 0.5 * runoff), false), (-e, false)];
    for (k, v) in right.iter().enumerate() {
        out[k] = *v;
    }
    for k in 0..9 {
        out[4 + k] = (-hw + hw * k as f64 / 4.0, false);
    }
    for k in 0..4 {
        let (d, top) = right[3 - k];
        out[13 + k] = (-d, top);
    }
    out
}

impl Track {
    /// Builds the mesh chunks (road, kerbs, grass, barriers; bumps included).
    pub fn mesh_chunks(&self) -> Vec<MeshChunk> {
        let rows = (self.length_m / self.spec.mesh_step_m).round().max(4.0) as usize;
        let step = self.length_m / rows as f64;
        let per_chunk = ((self.spec.chunk_length_m / step).round() as usize).max(1);
        let kerb = self.spec.kerb_width_m;
        let runoff = self.spec.runoff_width_m;
        let hb = self.spec.barrier_height_m;

        // Vertices of every row (row `rows` repeats row 0 so the loop closes).
        let row_vertices = |r: usize| -> ([[f32; 3]; 17], [[f32; 2]; 17]) {
            let s = (r % rows) as f64 * step;
            let f = self.frame(s);
            let lay = row_layout(f.half_width_m, kerb, runoff);
            let mut v = [[0f32; 3]; 17];
            let mut tc = [[0f32; 2]; 17];
            for (k, &(d, top)) in lay.iter().enumerate() {
                let h = self.bump_height(s, d);
                let mut p = [0.0; 3];
                for a in 0..3 {
                    p[a] = f.pos_m[a] + d * f.left[a] + h * f.up[a];
                }
                if top {
                    p[2] += hb;
                }
                v[k] = [p[0] as f32, p[1] as f32, p[2] as f32];
                tc[k] = [(r as f64 * step) as f32, d as f32];
            }
            (v, tc)
        };
        // Material of strip k (between vertex k and k+1) in the interval starting at row r.
        let strip_material = |r: usize, k: usize| -> Material {
            let s = (r as f64 + 0.5) * step;
            let seg = &self.segments[self.segment_at(s)];
            match k {
                0 | 15 => Material::Barrier,
                1 | 2 | 13 | 14 => Material::Grass,
                3 => {
                    if seg.kerb_right {
                        Material::Kerb
                    } else {
                        Material::Grass
                    }
                }
                12 => {
                    if seg.kerb_left {
                        Material::Kerb
                    } else {
                        Material::Grass
                    }
                }
                _ => Material::Road,
            }
        };

        let mut chunks = Vec::new();
        let mut r0 = 0;
        while r0 < rows {
            let r1 = (r0 + per_chunk).min(rows);
            let mut c = MeshChunk {
                s_start_m: r0 as f64 * step,
                s_end_m: r1 as f64 * step,
                vertices: Vec::with_capacity((r1 - r0 + 1) * 17),
                track_coords: Vec::with_capacity((r1 - r0 + 1) * 17),
                triangles: Vec::new(),
                materials: Vec::new(),
            };
            for r in r0..=r1 {
                let (v, tc) = row_vertices(r);
                c.vertices.extend_from_slice(&v);
                c.track_coords.extend_from_slice(&tc);
            }
            for (ri, r) in (r0..r1).enumerate() {
                let a = (ri * 17) as u32;
                let b = a + 17;
                for k in 0..16u32 {
                    let m = strip_material(r, k as usize);
                    // counter-clockwise seen from above (normals up) for ground strips
                    c.triangles.push([a + k, b + k, b + k + 1]);
                    c.triangles.push([a + k, b + k + 1, a + k + 1]);
                    c.materials.push(m);
                    c.materials.push(m);
                }
            }
            chunks.push(c);
            r0 = r1;
        }
        chunks
    }
}
