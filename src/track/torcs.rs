//! TORCS's track XML (version 4, the format of trackgen and the Speed Dreams editor), read into
//! our format and written from it.
//!
//! Mapped: the main track's width, profile step, surfaces and its sides (run-off), borders (kerbs)
//! and barriers; every segment of `Main Track/Track Segments` (`str` with `lg`, `lft`/`rgt` with
//! `arc`, `radius`, `end radius`) with its elevation (`z start`/`z end`, their left/right forms, or
//! `grade`) as a grade, its banking, and per-segment border widths as kerbs. Units follow TORCS's
//! `unit` attribute (m, ft, km, cm, mm, deg, rad, %); without one a value is SI (m, rad, a
//! fraction). What our format cannot hold (pits, graphics, cameras, per-segment sides and
//! surfaces, spline profiles, differing start and end banking, surface friction tables) is listed
//! in the report, never dropped silently.
//!
//! Segment names and attributes: TORCS `src/libs/tgf`'s `track.h` (`TRK_ATT_*`) and `track4.cpp`.

use super::spec::{KerbSides, SegmentKind, SegmentSpec, TrackSpec};
use crate::config::ConfigError;
use std::fmt::Write as _;
use std::path::Path;

/// A converted track and what could not be converted.
#[derive(Debug, Clone)]
pub struct TorcsImport {
    pub spec: TrackSpec,
    /// One line per thing of the file our format does not hold (or holds approximately).
    pub report: Vec<String>,
}

/// Reads TORCS track XML `text` (`file` names it in messages).
pub fn import_torcs(text: &str, file: &Path) -> Result<TorcsImport, ConfigError> {
    let err = |field: &str, msg: String| ConfigError::new(file, field, msg);
    // TORCS files name their DTD (params.dtd); it declares nothing the reader needs
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    let doc = roxmltree::Document::parse_with_options(text, options)
        .map_err(|e| err("xml", format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "params" {
        return Err(err(
            "xml",
            format!("expected a TORCS <params> document, got <{}>", root.tag_name().name()),
        ));
    }
    let mut report = Vec::new();
    let header = section(root, "Header");
    let name = header
        .and_then(|h| attstr(h, "name"))
        .or_else(|| root.attribute("name").map(str::to_string))
        .unwrap_or_else(|| "Imported".into());
    if let Some(v) = header.and_then(|h| attnum(h, "version"))
        && v.value != 4.0
    {
        report.push(format!("Header/version is {}: read as version 4", v.value));
    }
    for s in sections(root) {
        let n = s.attribute("name").unwrap_or("");
        if n != "Header" && n != "Main Track" {
            report.push(format!("section \"{n}\" ignored (not part of the drivable track)"));
        }
    }
    let main = section(root, "Main Track")
        .ok_or_else(|| err("Main Track", "no section \"Main Track\"".into()))?;
    let width_m = length_of(main, "width", file, "Main Track")?
        .ok_or_else(|| err("Main Track/width", "expected the road width".into()))?;
    let profile_step_m = length_of(main, "profil steps length", file, "Main Track")?.unwrap_or(4.0);
    if let Some(sf) = attstr(main, "surface") {
        report.push(format!(
            "Main Track/surface \"{sf}\" → road, friction 1.1 (TORCS's surface table is not part of the track file)"
        ));
    }
    // sides → run-off, borders → kerbs, barriers → barrier height
    let mut runoff = Vec::new();
    let mut kerb_w = Vec::new();
    let mut barrier_h = Vec::new();
    for side in ["Left", "Right"] {
        let at = format!("Main Track/{side} Side");
        if let Some(s) = section(main, &format!("{side} Side")) {
            if let Some(w) = length_of(s, "width", file, &at)? {
                runoff.push(w);
            }
            if let Some(sf) = attstr(s, "surface")
                && !sf.contains("grass")
            {
                report.push(format!("{at}/surface \"{sf}\" → grass (friction 0.6)"));
            }
        }
        let at = format!("Main Track/{side} Border");
        if let Some(s) = section(main, &format!("{side} Border")) {
            if let Some(w) = length_of(s, "width", file, &at)? {
                kerb_w.push(w);
            }
            if let Some(st) = attstr(s, "style")
                && st != "curb"
            {
                report.push(format!("{at}/style \"{st}\" → a kerb (our borders are kerbs)"));
            }
        }
        let at = format!("Main Track/{side} Barrier");
        if let Some(s) = section(main, &format!("{side} Barrier"))
            && let Some(h) = length_of(s, "height", file, &at)?
        {
            barrier_h.push(h);
        }
    }
    let mean_or = |v: &[f64], d: f64, what: &str, report: &mut Vec<String>| {
        if v.is_empty() {
            return d;
        }
        let m = v.iter().sum::<f64>() / v.len() as f64;
        if v.iter().any(|x| (x - m).abs() > 1e-6) {
            report.push(format!("left and right {what} differ ({v:?} m): both {m} m"));
        }
        m
    };
    let runoff_width_m = mean_or(&runoff, 6.0, "side widths", &mut report);
    let kerb_width_m = mean_or(&kerb_w, 1.0, "border widths", &mut report);
    let barrier_height_m = mean_or(&barrier_h, 1.0, "barrier heights", &mut report);

    let list = section(main, "Track Segments")
        .or_else(|| section(main, "segments"))
        .ok_or_else(|| err("Main Track/Track Segments", "no segment list".into()))?;
    let mut segments = Vec::new();
    let mut z_end = 0.0f64;
    for seg in sections(list) {
        let sname = seg.attribute("name").unwrap_or("").to_string();
        let at = format!("Track Segments/{sname}");
        let kind_s = attstr(seg, "type")
            .ok_or_else(|| err(&format!("{at}/type"), "expected str, lft or rgt".into()))?;
        let kind = match kind_s.as_str() {
            "str" => SegmentKind::Straight,
            "lft" => SegmentKind::Left,
            "rgt" => SegmentKind::Right,
            other => {
                return Err(err(
                    &format!("{at}/type"),
                    format!("expected str, lft or rgt, got \"{other}\""),
                ));
            }
        };
        let mut spec =
            SegmentSpec { kind, length_m: None, ..SegmentSpec::straight(sname.clone(), 0.0) };
        let length;
        if kind == SegmentKind::Straight {
            length = length_of(seg, "lg", file, &at)?
                .ok_or_else(|| err(&format!("{at}/lg"), "a straight needs its length".into()))?;
            spec.length_m = Some(length);
        } else {
            let arc = angle_of(seg, "arc", file, &at)?
                .ok_or_else(|| err(&format!("{at}/arc"), "a curve needs its arc".into()))?;
            let r0 = length_of(seg, "radius", file, &at)?
                .ok_or_else(|| err(&format!("{at}/radius"), "a curve needs its radius".into()))?;
            let r1 = length_of(seg, "end radius", file, &at)?;
            spec.arc_deg = Some(arc);
            spec.radius_start_m = Some(r0);
            spec.radius_end_m = r1.filter(|r| (r - r0).abs() > 1e-9);
            length = arc.to_radians() * 0.5 * (r0 + r1.unwrap_or(r0));
        }
        // elevation as TORCS's track4.cpp reads it: a z given, else the grade, else level
        let mean2 = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(0.5 * (a + b)),
            _ => None,
        };
        let zs = length_of(seg, "z start", file, &at)?
            .or(mean2(
                length_of(seg, "z start left", file, &at)?,
                length_of(seg, "z start right", file, &at)?,
            ))
            .unwrap_or(z_end);
        let ze = match length_of(seg, "z end", file, &at)?.or(mean2(
            length_of(seg, "z end left", file, &at)?,
            length_of(seg, "z end right", file, &at)?,
        )) {
            Some(z) => z,
            None => match grade_of(seg, file, &at)? {
                Some(g) => zs + length * g / 100.0,
                None => zs,
            },
        };
        if (zs - z_end).abs() > 1e-3 && !segments.is_empty() {
            report.push(format!("{at}: z start {zs:.2} m does not continue the last end {z_end:.2} m: the step is smoothed"));
        }
        spec.grade_pct = if length > 0.0 { (ze - zs) / length * 100.0 } else { 0.0 };
        z_end = ze;
        let bks = angle_of(seg, "banking start", file, &at)?;
        let bke = angle_of(seg, "banking end", file, &at)?;
        if let (Some(a), Some(b)) = (bks, bke)
            && (a - b).abs() > 0.1
        {
            report.push(format!(
                "{at}: banking {a}° … {b}°: {}° (one banking per segment)",
                0.5 * (a + b)
            ));
        }
        // TORCS banks positive with the left side raised, as ours
        spec.bank_deg = match (bks, bke) {
            (Some(a), Some(b)) => 0.5 * (a + b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => 0.0,
        };
        // per-segment borders: a width of 0 removes the kerb on that side
        let border = |side: &str| -> Result<Option<bool>, ConfigError> {
            Ok(match section(seg, &format!("{side} Border")) {
                Some(b) => {
                    length_of(b, "width", file, &format!("{at}/{side} Border"))?.map(|w| w > 0.0)
                }
                None => None,
            })
        };
        let (bl, br) = (border("Left")?, border("Right")?);
        if bl.is_some() || br.is_some() {
            let inside = |left: bool| match kind {
                SegmentKind::Left => left,
                SegmentKind::Right => !left,
                SegmentKind::Straight => false,
            };
            let l = bl.unwrap_or(inside(true));
            let r = br.unwrap_or(inside(false));
            spec.kerbs = Some(match (l, r) {
                (false, false) => KerbSides::None,
                (true, false) => KerbSides::Left,
                (false, true) => KerbSides::Right,
                (true, true) => KerbSides::Both,
            });
        }
        for child in sections(seg) {
            let n = child.attribute("name").unwrap_or("");
            if !n.ends_with(" Border") {
                report.push(format!(
                    "{at}/{n}: not mapped (our sides and barriers are one for the track)"
                ));
            }
        }
        const KNOWN: [&str; 16] = [
            "type",
            "lg",
            "arc",
            "radius",
            "end radius",
            "z start",
            "z end",
            "z start left",
            "z start right",
            "z end left",
            "z end right",
            "grade",
            "banking start",
            "banking end",
            "profil",
            "profil steps length",
        ];
        for a in seg.children().filter(|c| c.is_element() && c.tag_name().name() != "section") {
            let n = a.attribute("name").unwrap_or("");
            if !KNOWN.contains(&n) {
                report.push(format!("{at}/{n}: not mapped"));
            }
        }
        if let Some(p) = attstr(seg, "profil")
            && p != "linear"
        {
            report
                .push(format!("{at}/profil \"{p}\": elevation read as linear within the segment"));
        }
        segments.push(spec);
    }
    if segments.len() < 2 {
        return Err(err(
            "Main Track/Track Segments",
            format!("expected at least 2 segments, got {}", segments.len()),
        ));
    }
    let spec = TrackSpec {
        profile_step_m,
        kerb_width_m,
        runoff_width_m,
        barrier_height_m,
        ..TrackSpec::with_segments(&name, width_m, 0.0, segments)
    };
    Ok(TorcsImport { spec, report })
}

/// Writes `spec` as TORCS track XML (version 4); the report lists what TORCS's format does not
/// hold.
pub fn export_torcs(spec: &TrackSpec) -> (String, Vec<String>) {
    let mut report = Vec::new();
    let mut x = String::new();
    let esc = |s: &str| {
        s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
    };
    let num = |x: &mut String, ind: &str, name: &str, unit: &str, v: f64| {
        let u = if unit.is_empty() { String::new() } else { format!(" unit=\"{unit}\"") };
        let _ = writeln!(x, "{ind}<attnum name=\"{name}\"{u} val=\"{v}\"/>");
    };
    let st = |x: &mut String, ind: &str, name: &str, v: &str| {
        let _ = writeln!(x, "{ind}<attstr name=\"{name}\" val=\"{}\"/>", esc(v));
    };
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str("<!DOCTYPE params SYSTEM \"../../../src/libs/tgf/params.dtd\">\n");
    let _ = writeln!(x, "<params name=\"{}\" type=\"param\" mode=\"mw\">", esc(&spec.name));
    x.push_str("  <section name=\"Header\">\n");
    st(&mut x, "    ", "name", &spec.name);
    st(&mut x, "    ", "category", "road");
    num(&mut x, "    ", "version", "", 4.0);
    st(&mut x, "    ", "description", "written by griplimit track export-torcs");
    x.push_str("  </section>\n  <section name=\"Main Track\">\n");
    num(&mut x, "    ", "width", "m", spec.width_m);
    num(&mut x, "    ", "profil steps length", "m", spec.profile_step_m);
    st(&mut x, "    ", "surface", "asphalt");
    for side in ["Left", "Right"] {
        let _ = writeln!(x, "    <section name=\"{side} Side\">");
        num(&mut x, "      ", "width", "m", spec.runoff_width_m);
        st(&mut x, "      ", "surface", "grass");
        let _ = writeln!(x, "    </section>\n    <section name=\"{side} Border\">");
        num(&mut x, "      ", "width", "m", spec.kerb_width_m);
        st(&mut x, "      ", "surface", "curb");
        st(&mut x, "      ", "style", "curb");
        let _ = writeln!(x, "    </section>\n    <section name=\"{side} Barrier\">");
        num(&mut x, "      ", "height", "m", spec.barrier_height_m);
        st(&mut x, "      ", "style", "wall");
        x.push_str("    </section>\n");
    }
    x.push_str("    <section name=\"Track Segments\">\n");
    for seg in &spec.segments {
        let _ = writeln!(x, "      <section name=\"{}\">", esc(&seg.name));
        let ind = "        ";
        match seg.kind {
            SegmentKind::Straight => {
                st(&mut x, ind, "type", "str");
                num(&mut x, ind, "lg", "m", seg.length_m.unwrap_or(0.0));
            }
            k => {
                st(&mut x, ind, "type", if k == SegmentKind::Left { "lft" } else { "rgt" });
                num(&mut x, ind, "arc", "deg", seg.arc_deg.unwrap_or(0.0));
                let r0 = seg.radius_start_m.unwrap_or(0.0);
                num(&mut x, ind, "radius", "m", r0);
                num(&mut x, ind, "end radius", "m", seg.radius_end_m.unwrap_or(r0));
            }
        }
        num(&mut x, ind, "grade", "%", seg.grade_pct);
        if seg.bank_deg != 0.0 {
            num(&mut x, ind, "banking start", "deg", seg.bank_deg);
            num(&mut x, ind, "banking end", "deg", seg.bank_deg);
        }
        // our kerbs as per-segment border widths (TORCS has borders along the whole track)
        let (kl, kr) = match seg.kerbs.unwrap_or(KerbSides::Inside) {
            KerbSides::None => (false, false),
            KerbSides::Left => (true, false),
            KerbSides::Right => (false, true),
            KerbSides::Both => (true, true),
            KerbSides::Inside => (seg.kind == SegmentKind::Left, seg.kind == SegmentKind::Right),
        };
        for (side, on) in [("Left", kl), ("Right", kr)] {
            let _ = writeln!(x, "{ind}<section name=\"{side} Border\">");
            num(
                &mut x,
                &format!("{ind}  "),
                "width",
                "m",
                if on { spec.kerb_width_m } else { 0.0 },
            );
            let _ = writeln!(x, "{ind}</section>");
        }
        x.push_str("      </section>\n");
        if seg.width_m.is_some() {
            report.push(format!(
                "segment \"{}\": its own width is not exported (TORCS's main track has one width)",
                seg.name
            ));
        }
        if seg.bumps.is_some() {
            report.push(format!(
                "segment \"{}\": bumps not exported (TORCS puts bumps in its surface table)",
                seg.name
            ));
        }
    }
    x.push_str("    </section>\n  </section>\n</params>\n");
    if spec.start_heading_deg != 0.0 {
        report.push(format!(
            "start heading {}° not exported: TORCS tracks start heading along +x",
            spec.start_heading_deg
        ));
    }
    report.push(format!(
        "grades written as TORCS grades; TORCS joins them piecewise linearly where griplimit blends them over {} m",
        spec.grade_blend_length_m
    ));
    (x, report)
}

/// A value with its `unit` attribute.
struct Num {
    value: f64,
    unit: Option<String>,
}

fn sections<'a>(n: roxmltree::Node<'a, 'a>) -> impl Iterator<Item = roxmltree::Node<'a, 'a>> {
    n.children().filter(|c| c.is_element() && c.tag_name().name() == "section")
}

fn section<'a>(n: roxmltree::Node<'a, 'a>, name: &str) -> Option<roxmltree::Node<'a, 'a>> {
    sections(n).find(|c| c.attribute("name") == Some(name))
}

fn attstr(n: roxmltree::Node, name: &str) -> Option<String> {
    n.children()
        .find(|c| {
            c.is_element() && c.tag_name().name() == "attstr" && c.attribute("name") == Some(name)
        })
        .and_then(|c| c.attribute("val").map(str::to_string))
}

fn attnum(n: roxmltree::Node, name: &str) -> Option<Num> {
    let c = n.children().find(|c| {
        c.is_element() && c.tag_name().name() == "attnum" && c.attribute("name") == Some(name)
    })?;
    Some(Num {
        value: c.attribute("val").and_then(|v| v.trim().parse().ok()).unwrap_or(f64::NAN),
        unit: c.attribute("unit").map(str::to_string),
    })
}

fn checked(
    n: &roxmltree::Node,
    name: &str,
    file: &Path,
    at: &str,
) -> Result<Option<Num>, ConfigError> {
    match attnum(*n, name) {
        Some(v) if !v.value.is_finite() => {
            Err(ConfigError::new(file, format!("{at}/{name}"), "expected a number in val"))
        }
        v => Ok(v),
    }
}

/// The units a value may carry, each with its factor to ours; `None` is a value without a unit
/// (SI in TORCS: m, rad, a fraction).
struct Units {
    expected: &'static str,
    factors: &'static [(Option<&'static str>, f64)],
}

const LENGTH_M: Units = Units {
    expected: "a length unit (m, ft, km, cm, mm, in)",
    factors: &[
        (None, 1.0),
        (Some("m"), 1.0),
        (Some("ft"), 0.3048),
        (Some("km"), 1000.0),
        (Some("cm"), 0.01),
        (Some("mm"), 0.001),
        (Some("in"), 0.0254),
    ],
};
const ANGLE_DEG: Units = Units {
    expected: "an angle unit (deg, rad)",
    factors: &[
        (Some("deg"), 1.0),
        (None, 180.0 / std::f64::consts::PI),
        (Some("rad"), 180.0 / std::f64::consts::PI),
    ],
};
const GRADE_PCT: Units =
    Units { expected: "% or no unit", factors: &[(Some("%"), 1.0), (None, 100.0)] };

/// The number `name` of `n` in our unit, by its `unit` attribute.
fn quantity(
    n: roxmltree::Node,
    name: &str,
    units: &Units,
    file: &Path,
    at: &str,
) -> Result<Option<f64>, ConfigError> {
    let Some(v) = checked(&n, name, file, at)? else { return Ok(None) };
    match units.factors.iter().find(|(u, _)| *u == v.unit.as_deref()) {
        Some((_, k)) => Ok(Some(v.value * k)),
        None => Err(ConfigError::new(
            file,
            format!("{at}/{name}"),
            format!("expected {}, got \"{}\"", units.expected, v.unit.unwrap_or_default()),
        )),
    }
}

/// A length in m.
fn length_of(
    n: roxmltree::Node,
    name: &str,
    file: &Path,
    at: &str,
) -> Result<Option<f64>, ConfigError> {
    quantity(n, name, &LENGTH_M, file, at)
}

/// An angle in degrees.
fn angle_of(
    n: roxmltree::Node,
    name: &str,
    file: &Path,
    at: &str,
) -> Result<Option<f64>, ConfigError> {
    quantity(n, name, &ANGLE_DEG, file, at)
}

/// The `grade` in percent.
fn grade_of(n: roxmltree::Node, file: &Path, at: &str) -> Result<Option<f64>, ConfigError> {
    quantity(n, "grade", &GRADE_PCT, file, at)
}
