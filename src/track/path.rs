//! Closed paths on a track in the plane: the centreline or a minimum-curvature line, with their
//! curvature and grade, for the quasi-steady-state lap-time model (`vehicle::qss`) and the racing
//! driver.
//!
//! The minimum-curvature line: projected gradient descent on Σ |p_{i−1} − 2·p_i + p_{i+1}|² over the
//! lateral offsets, bounded by the road width less a margin (Braghin et al. 2008; Heilmeier et al. 2019).

use super::Track;

/// A closed path in the plane with its curvature and grade.
#[derive(Debug, Clone)]
pub struct TrackPath {
    /// Arc length along the path from its start, m.
    pub s_m: Vec<f64>,
    /// Lap distance of the matching centreline point, m.
    pub track_s_m: Vec<f64>,
    pub xy_m: Vec<[f64; 2]>,
    /// Lateral offset from the centreline, m (+ left).
    pub offset_m: Vec<f64>,
    pub curvature_1pm: Vec<f64>,
    pub slope: Vec<f64>,
    /// Vertical curvature of the road along the path, 1/m: dθ/ds of the grade angle θ, negative over
    /// a crest (which unloads the tires at v²·|κ_v|), positive in a dip.
    pub vertical_curvature_1pm: Vec<f64>,
    pub length_m: f64,
}

impl TrackPath {
    /// Length of the step from point `i` to the next one (the last closes the loop), m.
    pub fn step_m(&self, i: usize) -> f64 {
        match self.s_m.get(i + 1) {
            Some(next) => next - self.s_m[i],
            None => self.length_m - self.s_m[i],
        }
    }
}

/// The track's centreline sampled at `n` even steps, with what every path laid over it by lateral
/// offsets shares (the road's frame, width, grade and vertical curvature at each point), so that
/// paths are built from offsets alone (the line optimisations build thousands).
#[derive(Debug, Clone)]
pub struct LateralGrid {
    /// Lap distance between the points, m.
    pub ds_m: f64,
    pub centre_m: Vec<[f64; 2]>,
    /// Unit vector to the left of the centreline in the plane.
    pub left: Vec<[f64; 2]>,
    pub half_width_m: Vec<f64>,
    slope: Vec<f64>,
    vertical_curvature_1pm: Vec<f64>,
}

impl LateralGrid {
    /// The grid of `n` points (at least 8).
    pub fn new(track: &Track, n: usize) -> Self {
        let n = n.max(8);
        let ds = track.length_m / n as f64;
        let frames: Vec<_> = (0..n).map(|i| track.frame(i as f64 * ds)).collect();
        let m = track.samples.len();
        let sample = |i: usize| ((i as f64 * ds / track.ds_m).round() as usize) % m;
        Self {
            ds_m: ds,
            centre_m: frames.iter().map(|f| [f.pos_m[0], f.pos_m[1]]).collect(),
            left: frames.iter().map(|f| [-f.heading_rad.sin(), f.heading_rad.cos()]).collect(),
            half_width_m: frames.iter().map(|f| f.half_width_m).collect(),
            slope: (0..n).map(|i| track.samples[sample(i)].slope).collect(),
            // central differences of the grade angle over the track's samples
            vertical_curvature_1pm: (0..n)
                .map(|i| {
                    let j = sample(i);
                    let a = track.samples[(j + m - 1) % m].slope;
                    let b = track.samples[(j + 1) % m].slope;
                    (b.atan() - a.atan()) / (2.0 * track.ds_m)
                })
                .collect(),
        }
    }

    /// The grid of about every `step_m`.
    pub fn with_step(track: &Track, step_m: f64) -> Self {
        Self::new(track, (track.length_m / step_m).round().max(8.0) as usize)
    }

    pub fn len(&self) -> usize {
        self.centre_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centre_m.is_empty()
    }

    /// The point `offset_m` to the left of the centre at point `i`, m.
    pub fn point(&self, i: usize, offset_m: f64) -> [f64; 2] {
        let (c, l) = (self.centre_m[i], self.left[i]);
        [c[0] + offset_m * l[0], c[1] + offset_m * l[1]]
    }

    /// The path through the points `offsets_m[i]` to the left of the centre (one per point).
    pub fn path(&self, offsets_m: &[f64]) -> TrackPath {
        let n = self.len();
        assert_eq!(offsets_m.len(), n, "one offset per point of the grid");
        let xy: Vec<[f64; 2]> = (0..n).map(|i| self.point(i, offsets_m[i])).collect();
        let seg = |i: usize| {
            let (a, b) = (xy[i], xy[(i + 1) % n]);
            ((b[0] - a[0]).hypot(b[1] - a[1]), (b[1] - a[1]).atan2(b[0] - a[0]))
        };
        let mut s = vec![0.0; n];
        for i in 1..n {
            s[i] = s[i - 1] + seg(i - 1).0;
        }
        let length = s[n - 1] + seg(n - 1).0;
        let curvature: Vec<f64> = (0..n)
            .map(|i| {
                let (l0, h0) = seg((i + n - 1) % n);
                let (l1, h1) = seg(i);
                super::wrap_angle(h1 - h0) / (0.5 * (l0 + l1)).max(1e-6)
            })
            .collect();
        TrackPath {
            s_m: s,
            track_s_m: (0..n).map(|i| i as f64 * self.ds_m).collect(),
            xy_m: xy,
            offset_m: offsets_m.to_vec(),
            curvature_1pm: curvature,
            slope: self.slope.clone(),
            vertical_curvature_1pm: self.vertical_curvature_1pm.clone(),
            length_m: length,
        }
    }
}

/// The centreline sampled about every `step_m`.
pub fn centreline(track: &Track, step_m: f64) -> TrackPath {
    let grid = LateralGrid::with_step(track, step_m);
    grid.path(&vec![0.0; grid.len()])
}

/// A minimum-curvature line sampled about every `step_m`, keeping `margin_m` from the road edges.
pub fn min_curvature_line(
    track: &Track,
    step_m: f64,
    margin_m: f64,
    iterations: usize,
) -> TrackPath {
    let grid = LateralGrid::with_step(track, step_m);
    let n = grid.len();
    let nrm = &grid.left;
    let lim: Vec<f64> = grid.half_width_m.iter().map(|w| (w - margin_m).max(0.0)).collect();
    let mut d = vec![0.0f64; n];
    let p = |d: &[f64], i: usize| grid.point(i, d[i]);
    let alpha = 0.03;
    let mut e = vec![[0.0f64; 2]; n];
    for _ in 0..iterations {
        for i in 0..n {
            let (a, b, q) = (p(&d, (i + n - 1) % n), p(&d, i), p(&d, (i + 1) % n));
            e[i] = [a[0] - 2.0 * b[0] + q[0], a[1] - 2.0 * b[1] + q[1]];
        }
        for i in 0..n {
            let (em, ei, ep) = (e[(i + n - 1) % n], e[i], e[(i + 1) % n]);
            let g = [em[0] - 2.0 * ei[0] + ep[0], em[1] - 2.0 * ei[1] + ep[1]];
            let gn = g[0] * nrm[i][0] + g[1] * nrm[i][1];
            d[i] = (d[i] - alpha * gn).clamp(-lim[i], lim[i]);
        }
    }
    grid.path(&d)
}
