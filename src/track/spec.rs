//! The track file format (`tracks/*.toml`): a closed centreline built from TORCS-style segments.
//!
//! Units are SI throughout (metres, degrees only where the key says `_deg`, grade in percent).
//! Every key is documented in docs/tracks.md; unknown keys are errors.

use serde::Deserialize;

/// Top level of a track file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Display name.
    pub name: String,
    /// Road width (edge line to edge line), m. Segments may override it.
    pub width_m: f64,
    /// Heading of the first segment, degrees counter-clockwise from the world +x axis.
    pub start_heading_deg: f64,
    /// Sub-step length used to turn a curve with different start and end radius into arcs of
    /// constant radius (TORCS's "profil steps length"; 4 m in TORCS), m.
    pub profile_step_m: f64,
    /// Spacing of the centreline samples used for geometry queries, m.
    pub sample_step_m: f64,
    /// Spacing of the cross-section rows of the triangle mesh, m.
    pub mesh_step_m: f64,
    /// Length of a mesh chunk along the centreline (one collider and one draw call each), m.
    pub chunk_length_m: f64,
    /// Length over which banking, width and bump amplitude blend between segments, m.
    pub blend_length_m: f64,
    /// Length over which the grade blends between segments, m (clipped to half of each segment, so
    /// a large value makes the grade piecewise linear between segment midpoints).
    pub grade_blend_length_m: f64,
    /// Kerb width beyond each road edge where a segment has kerbs, m.
    pub kerb_width_m: f64,
    /// Grass run-off width beyond the kerb (or road edge), m.
    pub runoff_width_m: f64,
    /// Barrier (wall) height above the run-off edge, m.
    pub barrier_height_m: f64,
    /// Seed of the road-surface bump field (deterministic).
    pub bump_seed: u64,
    /// Road-surface materials: friction scale and rolling resistance per material.
    pub surfaces: Surfaces,
    /// The segments, in driving order.
    #[serde(rename = "segment")]
    pub segments: Vec<SegmentSpec>,
}

/// Surface properties per material; keys are `road`, `kerb`, `grass`, `barrier`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surfaces {
    pub road: SurfaceSpec,
    pub kerb: SurfaceSpec,
    pub grass: SurfaceSpec,
    pub barrier: SurfaceSpec,
}

/// One material's tire-relevant properties.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Multiplies the tire's peak friction coefficients (TORCS: road 1.1 on Brondehach).
    pub friction: f64,
    /// Rolling-resistance coefficient added to the tire's own (dimensionless, force / load).
    pub rolling_resistance: f64,
}

/// Straight or curve direction of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    Straight,
    Left,
    Right,
}

/// Where a segment has kerbs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KerbSides {
    None,
    Left,
    Right,
    Both,
    /// On the inside of the curve (none on a straight).
    Inside,
}

/// A bump field on a segment: a deterministic sum of plane waves, mostly across the road.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpSpec {
    /// Root-mean-square height of the road surface around its nominal level, m.
    pub rms_height_m: f64,
    /// Dominant wavelength along the road, m.
    pub wavelength_m: f64,
}

/// One segment: a straight of a length, or a curve of an arc with linearly varying radius.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: SegmentKind,
    /// Straights: length, m.
    pub length_m: Option<f64>,
    /// Curves: turned angle, degrees (> 0; the direction comes from `type`).
    pub arc_deg: Option<f64>,
    /// Curves: radius at the start, m.
    pub radius_start_m: Option<f64>,
    /// Curves: radius at the end, m (defaults to the start radius).
    pub radius_end_m: Option<f64>,
    /// Longitudinal grade, percent (positive uphill).
    #[serde(default)]
    pub grade_pct: f64,
    /// Banking, degrees; positive raises the left edge.
    #[serde(default)]
    pub bank_deg: f64,
    /// Road width override, m.
    pub width_m: Option<f64>,
    /// Kerbs; defaults to `inside` (kerbs on the inside of curves, none on straights).
    pub kerbs: Option<KerbSides>,
    /// Road-surface bumps on this segment; none when absent.
    pub bumps: Option<BumpSpec>,
}
