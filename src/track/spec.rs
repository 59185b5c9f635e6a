//! The track file format (`tracks/*.toml`): a closed centreline built from TORCS-style segments.
//!
//! Units are SI throughout (metres, degrees only where the key says `_deg`, grade in percent).
//! Every key is documented in docs/tracks.md; unknown keys are errors.

use serde::{Deserialize, Serialize};

/// Top level of a track file.
#[derive(Debug, Clone, Deserialize, Serialize)]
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
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Surfaces {
    pub road: SurfaceSpec,
    pub kerb: SurfaceSpec,
    pub grass: SurfaceSpec,
    pub barrier: SurfaceSpec,
}

impl Default for Surfaces {
    /// Road 1.1 (as Brondehach in TORCS), kerb 1.0, grass 0.6, barrier 0.3.
    fn default() -> Self {
        let s = |friction, rolling_resistance| SurfaceSpec { friction, rolling_resistance };
        Surfaces {
            road: s(1.1, 0.0),
            kerb: s(1.0, 0.005),
            grass: s(0.6, 0.05),
            barrier: s(0.3, 0.0),
        }
    }
}

/// One material's tire-relevant properties.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Multiplies the tire's peak friction coefficients (TORCS: road 1.1 on Brondehach).
    pub friction: f64,
    /// Rolling-resistance coefficient added to the tire's own (dimensionless, force / load).
    pub rolling_resistance: f64,
}

/// Straight or curve direction of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    Straight,
    Left,
    Right,
}

/// Where a segment has kerbs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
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
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BumpSpec {
    /// Root-mean-square height of the road surface around its nominal level, m.
    pub rms_height_m: f64,
    /// Dominant wavelength along the road, m.
    pub wavelength_m: f64,
}

/// One segment: a straight of a length, or a curve of an arc with linearly varying radius.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: SegmentKind,
    /// Straights: length, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Curves: turned angle, degrees (> 0; the direction comes from `type`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arc_deg: Option<f64>,
    /// Curves: radius at the start, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_start_m: Option<f64>,
    /// Curves: radius at the end, m (defaults to the start radius).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_end_m: Option<f64>,
    /// Longitudinal grade, percent (positive uphill).
    #[serde(default)]
    pub grade_pct: f64,
    /// Banking, degrees; positive raises the left edge.
    #[serde(default)]
    pub bank_deg: f64,
    /// Road width override, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// Kerbs; defaults to `inside` (kerbs on the inside of curves, none on straights).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kerbs: Option<KerbSides>,
    /// Road-surface bumps on this segment; none when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bumps: Option<BumpSpec>,
}

impl TrackSpec {
    /// A track of `segments` with the usual settings of the shipped tracks (0.5 m samples, 1 m
    /// mesh, 10 m chunks and blends, 200 m grade blend, 1 m kerbs, 6 m run-off, 1 m barriers, the
    /// default surfaces): what generated and imported tracks start from.
    pub fn with_segments(
        name: &str,
        width_m: f64,
        start_heading_deg: f64,
        segments: Vec<SegmentSpec>,
    ) -> Self {
        Self {
            name: name.to_string(),
            width_m,
            start_heading_deg,
            profile_step_m: 4.0,
            sample_step_m: 0.5,
            mesh_step_m: 1.0,
            chunk_length_m: 10.0,
            blend_length_m: 10.0,
            grade_blend_length_m: 200.0,
            kerb_width_m: 1.0,
            runoff_width_m: 6.0,
            barrier_height_m: 1.0,
            bump_seed: 1,
            surfaces: Surfaces::default(),
            segments,
        }
    }

    /// The track file's text: `header` as `#` comment lines, then the TOML of the spec.
    pub fn to_toml(&self, header: &str) -> Result<String, toml::ser::Error> {
        let mut out: String = header.lines().map(|l| format!("# {l}\n")).collect();
        out.push_str(&toml::to_string(self)?);
        Ok(out)
    }
}

impl SegmentSpec {
    /// A level straight of `length_m` with the default kerbs.
    pub fn straight(name: impl Into<String>, length_m: f64) -> Self {
        Self {
            name: name.into(),
            kind: SegmentKind::Straight,
            length_m: Some(length_m),
            arc_deg: None,
            radius_start_m: None,
            radius_end_m: None,
            grade_pct: 0.0,
            bank_deg: 0.0,
            width_m: None,
            kerbs: None,
            bumps: None,
        }
    }

    /// A level curve of constant `radius_m` turning `arc_deg` to the `kind`'s side.
    pub fn curve(name: impl Into<String>, kind: SegmentKind, arc_deg: f64, radius_m: f64) -> Self {
        Self {
            kind,
            length_m: None,
            arc_deg: Some(arc_deg),
            radius_start_m: Some(radius_m),
            ..Self::straight(name, 0.0)
        }
    }
}
