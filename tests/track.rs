//! Track files: length, closure, corner sequence, projection round trips, malformed files.

use griplimit::track::{Material, Track};
use std::path::Path;

fn load(name: &str) -> Track {
    Track::load(Path::new(&format!("{}/tracks/{name}.toml", env!("CARGO_MANIFEST_DIR")))).unwrap()
}

const TRACKS: [&str; 3] = ["brondehach", "oval", "skidpad"];

#[test]
fn brondehach_matches_torcs_length_and_corners() {
    let t = load("brondehach");
    assert_eq!(t.segments.len(), 91);
    assert!((t.length_m - 3919.0).abs() / 3919.0 < 0.005, "length {}", t.length_m);
    assert!(t.direction < 0.0, "Brondehach runs clockwise");
    // corners as runs of same-direction curves in TORCS's segment order (pit_exit .. pit_entry)
    assert_eq!(t.corner_sequence(), "RRRRLLLLRRRRRRLRLR");
    assert_eq!(t.segments[0].name, "end_line");
    assert_eq!(t.segments[90].name, "pit_end");
    let tightest = t.samples.iter().map(|s| s.curvature_1pm.abs()).fold(0.0, f64::max);
    assert!((1.0 / tightest - 20.0).abs() < 0.5, "tightest radius {}", 1.0 / tightest);
}

#[test]
fn oval_and_skidpad_lengths() {
    let oval = load("oval");
    let expect = 300.0 + 2.0 * std::f64::consts::PI * 60.0;
    assert!((oval.length_m - expect).abs() < 1e-6, "{}", oval.length_m);
    let pad = load("skidpad");
    assert!((pad.length_m - 2.0 * std::f64::consts::PI * 100.0).abs() < 1e-6);
    // the skidpad is a circle: every centreline point is 100 m from the centre (0, 100)
    for s in &pad.samples {
        let r = (s.pos_m[0] - 0.0).hypot(s.pos_m[1] - 100.0);
        assert!((r - 100.0).abs() < 1e-6, "r {r}");
    }
}

#[test]
fn every_track_closes_exactly() {
    for name in TRACKS {
        let t = load(name);
        let a = t.frame(t.length_m - 1e-6);
        let b = t.frame(0.0);
        let gap = ((a.pos_m[0] - b.pos_m[0]).powi(2)
            + (a.pos_m[1] - b.pos_m[1]).powi(2)
            + (a.pos_m[2] - b.pos_m[2]).powi(2))
        .sqrt();
        assert!(gap < 1e-3, "{name}: gap {gap} m");
        let dpsi = griplimit::track::wrap_angle(a.heading_rad - b.heading_rad);
        assert!(dpsi.abs() < 1e-3, "{name}: heading jump {dpsi}");
        // consecutive samples are one sample step apart all the way round, wrap included
        let n = t.samples.len();
        for i in 0..n {
            let (p, q) = (t.samples[i].pos_m, t.samples[(i + 1) % n].pos_m);
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!((d - t.ds_m).abs() < 0.01 * t.ds_m, "{name}: sample {i} spacing {d}");
        }
    }
}

#[test]
fn projection_round_trips_on_every_track() {
    for name in TRACKS {
        let t = load(name);
        let mut s = 0.3;
        while s < t.length_m {
            let hw = t.frame(s).half_width_m;
            for frac in [-0.95, -0.4, 0.0, 0.5, 0.98] {
                let d = frac * hw;
                let p = t.surface_point(s, d, false);
                for hint in [Some((s + 4.0) % t.length_m), None] {
                    let c = t.project(p, hint);
                    let ds = t.delta_s(s, c.s_m);
                    assert!(ds.abs() < 0.02, "{name}: s {s} d {d} hint {hint:?}: got s {}", c.s_m);
                    assert!(
                        (c.lateral_m - d).abs() < 0.02,
                        "{name}: s {s} d {d}: got d {}",
                        c.lateral_m
                    );
                    assert!((c.track_pos - frac).abs() < 0.01);
                }
            }
            s += 7.3;
        }
    }
}

#[test]
fn mesh_has_every_material_and_follows_the_bumps() {
    let t = load("brondehach");
    let chunks = t.mesh_chunks();
    let covered: f64 = chunks.iter().map(|c| c.s_end_m - c.s_start_m).sum();
    assert!((covered - t.length_m).abs() < 1e-6);
    for m in [Material::Road, Material::Kerb, Material::Grass, Material::Barrier] {
        assert!(chunks.iter().any(|c| c.materials.contains(&m)), "{m:?} missing");
    }
    // the bumpy section really is bumpy, the rest smooth
    let bumpy = t.segments.iter().find(|s| s.name == "curve87").unwrap();
    let smooth = t.segments.iter().find(|s| s.name == "straight48").unwrap();
    let rms = |seg: &griplimit::track::SegmentInfo| {
        let n = 200;
        let sum: f64 = (0..n)
            .map(|k| {
                t.bump_height(seg.s_start_m + seg.length_m * (k as f64 + 0.5) / n as f64, 1.0)
                    .powi(2)
            })
            .sum();
        (sum / n as f64).sqrt()
    };
    assert!(rms(bumpy) > 0.003, "bumpy rms {}", rms(bumpy));
    assert_eq!(rms(smooth), 0.0);
    // ground vertices carry the bump heights
    let c = chunks
        .iter()
        .find(|c| c.s_start_m <= bumpy.s_start_m + 20.0 && c.s_end_m > bumpy.s_start_m + 20.0)
        .unwrap();
    for (v, tc) in c.vertices.iter().zip(&c.track_coords).take(17 * 3) {
        let (s, d) = (tc[0] as f64, tc[1] as f64);
        let hw = t.frame(s).half_width_m;
        if d.abs() > hw {
            continue;
        }
        let p = t.surface_point(s, d, true);
        assert!(((v[2] as f64) - p[2]).abs() < 1e-3);
    }
}

#[test]
fn bump_field_is_deterministic_from_the_seed() {
    let a = load("brondehach");
    let b = load("brondehach");
    for k in 0..100 {
        let s = 1950.0 + k as f64 * 2.1;
        assert_eq!(a.bump_height(s, 0.7).to_bits(), b.bump_height(s, 0.7).to_bits());
    }
}

const HEADER: &str = r#"
name = "test"
width_m = 12.0
start_heading_deg = 0.0
profile_step_m = 4.0
sample_step_m = 0.5
mesh_step_m = 1.0
chunk_length_m = 10.0
blend_length_m = 10.0
grade_blend_length_m = 100.0
kerb_width_m = 1.0
runoff_width_m = 6.0
barrier_height_m = 1.0
bump_seed = 1
[surfaces]
road = { friction = 1.1, rolling_resistance = 0.0 }
kerb = { friction = 1.0, rolling_resistance = 0.005 }
grass = { friction = 0.6, rolling_resistance = 0.05 }
barrier = { friction = 0.3, rolling_resistance = 0.0 }
"#;

fn oval(turn1: &str, extra: &str) -> String {
    format!(
        "{HEADER}{extra}\n[[segment]]\nname = \"a\"\ntype = \"straight\"\nlength_m = 150.0\n\n[[segment]]\nname = \"turn1\"\ntype = \"left\"\n{turn1}\n\n[[segment]]\nname = \"b\"\ntype = \"straight\"\nlength_m = 150.0\n\n[[segment]]\nname = \"turn2\"\ntype = \"left\"\narc_deg = 180.0\nradius_start_m = 60.0\n"
    )
}

fn err(text: &str) -> String {
    Track::from_toml_str(text, Path::new("tracks/test.toml")).unwrap_err().to_string()
}

#[test]
fn a_valid_inline_track_builds() {
    let t = Track::from_toml_str(
        &oval("arc_deg = 180.0\nradius_start_m = 60.0", ""),
        Path::new("x.toml"),
    )
    .unwrap();
    assert!(t.direction > 0.0);
}

#[test]
fn negative_radius_names_the_segment() {
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = -60.0", ""));
    assert!(
        e.contains("tracks/test.toml")
            && e.contains("segment[1] \"turn1\".radius_start_m")
            && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn unknown_key_is_an_error() {
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = 60.0\nradius_m = 3.0", ""));
    assert!(e.contains("unknown field") && e.contains("radius_m"), "{e}");
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = 60.0", "colour = \"red\""));
    assert!(e.contains("unknown field") && e.contains("colour"), "{e}");
}

#[test]
fn missing_curve_keys_are_named() {
    let e = err(&oval("radius_start_m = 60.0", ""));
    assert!(e.contains("turn1") && e.contains("arc_deg"), "{e}");
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = 60.0\nlength_m = 3.0", ""));
    assert!(e.contains("turn1") && e.contains("length_m"), "{e}");
}

#[test]
fn a_track_that_cannot_close_is_an_error() {
    // 170° instead of 180°: the heading is 10° off at the end
    let e = err(&oval("arc_deg = 170.0\nradius_start_m = 60.0", ""));
    assert!(e.contains("cannot close") && e.contains("turn2"), "{e}");
    // right heading but the loop misses its start by 30 m
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = 75.0", ""));
    assert!(e.contains("cannot close") && e.contains("from the start"), "{e}");
    // turning only 180° in all is not a loop
    let text = format!(
        "{HEADER}\n[[segment]]\nname = \"a\"\ntype = \"straight\"\nlength_m = 10.0\n[[segment]]\nname = \"b\"\ntype = \"left\"\narc_deg = 180.0\nradius_start_m = 60.0\n"
    );
    assert!(err(&text).contains("±360°"));
}

#[test]
fn small_closure_errors_are_distributed() {
    // 181° + 179°: the loop closes only after distributing a small error
    let text = oval("arc_deg = 180.5\nradius_start_m = 60.0", "").replace(
        "arc_deg = 180.0\nradius_start_m = 60.0\n",
        "arc_deg = 179.5\nradius_start_m = 60.0\n",
    );
    let t = Track::from_toml_str(&text, Path::new("x.toml")).unwrap();
    assert!(t.closure_position_error_m > 0.1);
    let (a, b) = (t.frame(t.length_m - 1e-6), t.frame(0.0));
    assert!((a.pos_m[0] - b.pos_m[0]).hypot(a.pos_m[1] - b.pos_m[1]) < 1e-3);
}

#[test]
fn self_overlap_is_an_error() {
    // a hairpin oval whose straights are 20 m apart: the barriers of one stand on the other's road
    let text = format!(
        "{}\n[[segment]]\nname = \"a\"\ntype = \"straight\"\nlength_m = 300.0\n[[segment]]\nname = \"t1\"\ntype = \"left\"\narc_deg = 180.0\nradius_start_m = 10.0\n[[segment]]\nname = \"b\"\ntype = \"straight\"\nlength_m = 300.0\n[[segment]]\nname = \"t2\"\ntype = \"left\"\narc_deg = 180.0\nradius_start_m = 10.0\n",
        HEADER.replace("runoff_width_m = 6.0", "runoff_width_m = 20.0")
    );
    let e = err(&text);
    assert!(e.contains("overlaps itself"), "{e}");
    // a radius inside the half width folds the inner edge
    let e = err(&oval("arc_deg = 180.0\nradius_start_m = 60.0", "").replace(
        "arc_deg = 180.0\nradius_start_m = 60.0\n",
        "arc_deg = 180.0\nradius_start_m = 5.0\n",
    ));
    assert!(e.contains("smaller than the half width"), "{e}");
}

// ---- generated tracks ----

use griplimit::track::centerline_import::import_centerline;
use griplimit::track::generate::{GenerateOptions, generate, min_radius_m};
use griplimit::track::torcs::{export_torcs, import_torcs};

#[test]
fn generated_tracks_are_valid_deterministic_and_as_asked() {
    for (seed, length_m, difficulty) in
        [(0, 3000.0, 0.5), (1, 3000.0, 0.0), (2, 3000.0, 1.0), (3, 1500.0, 0.3), (4, 6000.0, 0.8)]
    {
        let o = GenerateOptions { seed, length_m, difficulty };
        let spec = generate(&o).unwrap();
        let t = Track::build(spec.clone(), Path::new("gen")).unwrap();
        // widened corners add a little length
        assert!((t.length_m - length_m).abs() / length_m < 0.15, "seed {seed}: {} m", t.length_m);
        let r = t.facts().min_radius_m;
        assert!(r >= min_radius_m(difficulty) * 0.98, "seed {seed}: radius {r} m");
        assert!(t.closure_position_error_m < 1.0, "seed {seed}: {}", t.closure_position_error_m);
        // the same options, the same track
        let again = generate(&o).unwrap();
        assert_eq!(spec.to_toml("").unwrap(), again.to_toml("").unwrap());
        // the file written loads back to the same track
        let back =
            Track::from_toml_str(&spec.to_toml("a header").unwrap(), Path::new("gen")).unwrap();
        assert_eq!(back.length_m, t.length_m);
    }
    let a = generate(&GenerateOptions { seed: 10, ..Default::default() }).unwrap();
    let b = generate(&GenerateOptions { seed: 11, ..Default::default() }).unwrap();
    assert_ne!(a.to_toml("").unwrap(), b.to_toml("").unwrap());
    // harder tracks have more corners
    let corners = |d: f64| {
        (0..5)
            .map(|seed| {
                generate(&GenerateOptions { seed, length_m: 3000.0, difficulty: d }).unwrap()
            })
            .map(|s| {
                s.segments
                    .iter()
                    .filter(|x| x.kind != griplimit::track::SegmentKind::Straight)
                    .count()
            })
            .sum::<usize>()
    };
    assert!(corners(1.0) > corners(0.0));
    for (o, field) in [
        (GenerateOptions { length_m: 100.0, ..Default::default() }, "--length-m"),
        (GenerateOptions { difficulty: 1.5, ..Default::default() }, "--difficulty"),
        (GenerateOptions { difficulty: f64::NAN, ..Default::default() }, "--difficulty"),
    ] {
        let e = generate(&o).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}

// ---- centreline import (TUMFTM racetrack-database format) ----

/// Brondehach's centreline every `step` m as racetrack-database rows, the reference line
/// `offset_m` to the left of the road's middle (the widths measured from it).
fn brondehach_csv(step: f64, offset_m: f64) -> String {
    let t = load("brondehach");
    let mut out = String::from("# x_m,y_m,w_tr_right_m,w_tr_left_m\n");
    let n = (t.length_m / step) as usize;
    for i in 0..n {
        let f = t.frame(i as f64 * step);
        let (x, y) = (f.pos_m[0] + f.left[0] * offset_m, f.pos_m[1] + f.left[1] * offset_m);
        out.push_str(&format!("{x:.4},{y:.4},{:.4},{:.4}\n", 6.5 + offset_m, 6.5 - offset_m));
    }
    out
}

#[test]
fn a_centreline_file_imports_within_its_tolerance() {
    // points every 5 m as in the racetrack-database, their reference line 1.5 m left of the middle
    let csv = brondehach_csv(5.0, 1.5);
    let fit =
        import_centerline(&csv, Path::new("brondehach.csv"), "Brondehach (points)", 1.0).unwrap();
    assert!(fit.max_deviation_m <= 1.0, "{}", fit.max_deviation_m);
    assert!(fit.rms_deviation_m < 0.5 * fit.max_deviation_m + 0.2, "{}", fit.rms_deviation_m);
    let t = Track::build(fit.spec.clone(), Path::new("fit")).unwrap();
    let orig = load("brondehach");
    assert!((t.length_m - orig.length_m).abs() / orig.length_m < 0.003, "{} m", t.length_m);
    assert_eq!(fit.spec.width_m, 13.0, "the widths are kept");
    assert!(t.direction < 0.0);
    assert!(fit.spec.segments.len() < 400, "{} segments", fit.spec.segments.len());
    // denser points fit tighter: Brondehach's curvature steps between points limit the fit to
    // about a tenth of the point spacing squared over the tightest radius
    let dense = brondehach_csv(2.0, 1.5);
    let fine = import_centerline(&dense, Path::new("dense.csv"), "b", 0.25).unwrap();
    assert!(fine.max_deviation_m <= 0.25, "{}", fine.max_deviation_m);
    // a tolerance the points cannot meet is an error that says how close the fit came
    let e =
        import_centerline(&csv, Path::new("brondehach.csv"), "b", 0.05).unwrap_err().to_string();
    assert!(e.contains("--tolerance-m") && e.contains("the finest fit came"), "{e}");
}

#[test]
fn malformed_centreline_files_name_the_line_and_column() {
    let good = brondehach_csv(10.0, 0.0);
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    lines[5] = "1.0,abc,6.5,6.5".into();
    let e = import_centerline(&lines.join("\n"), Path::new("t.csv"), "t", 1.0).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("t.csv") && msg.contains("line 6") && msg.contains("y_m"), "{msg}");
    lines[5] = "1.0,2.0,6.5".into();
    let msg =
        import_centerline(&lines.join("\n"), Path::new("t.csv"), "t", 1.0).unwrap_err().to_string();
    assert!(msg.contains("expected 4 columns"), "{msg}");
    lines[5] = "1.0,2.0,-1,6.5".into();
    let msg =
        import_centerline(&lines.join("\n"), Path::new("t.csv"), "t", 1.0).unwrap_err().to_string();
    assert!(msg.contains("w_tr_right_m"), "{msg}");
    // half a loop is no circuit
    let half: Vec<&str> = good.lines().take(good.lines().count() / 2).collect();
    let msg =
        import_centerline(&half.join("\n"), Path::new("t.csv"), "t", 1.0).unwrap_err().to_string();
    assert!(msg.contains("not one closed loop"), "{msg}");
    let msg = import_centerline(&good, Path::new("t.csv"), "t", -1.0).unwrap_err().to_string();
    assert!(msg.contains("--tolerance-m"), "{msg}");
}

// ---- TORCS track XML ----

#[test]
fn brondehach_round_trips_through_torcs_xml() {
    let orig = load("brondehach");
    let (xml, report) = export_torcs(&orig.spec);
    assert!(report.iter().any(|l| l.contains("bumps")), "{report:?}");
    let imp = import_torcs(&xml, Path::new("brondehach.xml")).unwrap();
    let t = Track::build(imp.spec.clone(), Path::new("imported")).unwrap();
    assert_eq!(t.segments.len(), 91);
    assert!((t.length_m - orig.length_m).abs() < 1e-6, "{} vs {}", t.length_m, orig.length_m);
    assert_eq!(t.corner_sequence(), orig.corner_sequence());
    for (a, b) in imp.spec.segments.iter().zip(&orig.spec.segments) {
        assert_eq!(
            (&a.name, a.kind, a.length_m, a.arc_deg),
            (&b.name, b.kind, b.length_m, b.arc_deg)
        );
        assert_eq!((a.radius_start_m, a.radius_end_m), (b.radius_start_m, b.radius_end_m));
        assert!(
            (a.grade_pct - b.grade_pct).abs() < 1e-9,
            "{}: {} vs {}",
            a.name,
            a.grade_pct,
            b.grade_pct
        );
    }
    // kerbs survive as per-segment border widths
    for (a, b) in t.segments.iter().zip(&orig.segments) {
        assert_eq!((a.kerb_left, a.kerb_right), (b.kerb_left, b.kerb_right), "{}", a.name);
    }
}

/// A TORCS version 4 track in the shape trackgen reads: feet and radians where the units say so,
/// z given at segment ends, a pit section and a per-segment side our format does not hold.
const TORCS_SQUARE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE params SYSTEM "../../../src/libs/tgf/params.dtd">
<params name="Square" type="param" mode="mw">
  <section name="Header">
    <attstr name="name" val="Square"/>
    <attnum name="version" val="4"/>
  </section>
  <section name="Graphic"><attstr name="3d description" val="square.ac"/></section>
  <section name="Main Track">
    <attnum name="width" unit="ft" val="40"/>
    <attstr name="surface" val="asphalt-lines"/>
    <section name="Left Side"><attnum name="width" unit="m" val="5"/><attstr name="surface" val="sand"/></section>
    <section name="Right Side"><attnum name="width" unit="m" val="5"/></section>
    <section name="Left Border"><attnum name="width" unit="m" val="1.5"/><attstr name="style" val="curb"/></section>
    <section name="Right Border"><attnum name="width" unit="m" val="1.5"/><attstr name="style" val="curb"/></section>
    <section name="Left Barrier"><attnum name="height" unit="m" val="1.2"/></section>
    <section name="Right Barrier"><attnum name="height" unit="m" val="1.2"/></section>
    <section name="Track Segments">
      <section name="s1"><attstr name="type" val="str"/><attnum name="lg" unit="m" val="200"/><attnum name="z end" unit="m" val="4"/></section>
      <section name="c1"><attstr name="type" val="lft"/><attnum name="arc" val="1.5707963267948966"/><attnum name="radius" unit="m" val="50"/><attnum name="end radius" unit="m" val="70"/></section>
      <section name="s2"><attstr name="type" val="str"/><attnum name="lg" unit="m" val="140"/><attnum name="grade" unit="%" val="-2"/></section>
      <section name="c2"><attstr name="type" val="lft"/><attnum name="arc" unit="deg" val="90"/><attnum name="radius" unit="m" val="60"/><attnum name="banking start" unit="deg" val="3"/><attnum name="banking end" unit="deg" val="5"/></section>
      <section name="s3"><attstr name="type" val="str"/><attnum name="lg" unit="m" val="200"/>
        <section name="Left Side"><attnum name="width" unit="m" val="10"/></section>
      </section>
      <section name="c3"><attstr name="type" val="lft"/><attnum name="arc" unit="deg" val="90"/><attnum name="radius" unit="m" val="60"/></section>
      <section name="s4"><attstr name="type" val="str"/><attnum name="lg" unit="m" val="140"/></section>
      <section name="c4"><attstr name="type" val="lft"/><attnum name="arc" unit="deg" val="90"/><attnum name="radius" unit="m" val="60"/>
        <section name="Right Border"><attnum name="width" unit="m" val="1.5"/></section>
      </section>
    </section>
  </section>
  <section name="Pits"><attstr name="side" val="right"/></section>
</params>
"#;

#[test]
fn a_torcs_file_maps_units_elevation_and_reports_the_rest() {
    let imp = import_torcs(TORCS_SQUARE, Path::new("square.xml")).unwrap();
    let s = &imp.spec;
    assert_eq!(s.name, "Square");
    assert!((s.width_m - 12.192).abs() < 1e-9, "40 ft: {}", s.width_m);
    assert_eq!((s.runoff_width_m, s.kerb_width_m, s.barrier_height_m), (5.0, 1.5, 1.2));
    let seg = |n: &str| s.segments.iter().find(|x| x.name == n).unwrap();
    assert!((seg("c1").arc_deg.unwrap() - 90.0).abs() < 1e-9, "radians without a unit");
    assert_eq!((seg("c1").radius_start_m, seg("c1").radius_end_m), (Some(50.0), Some(70.0)));
    assert!((seg("s1").grade_pct - 2.0).abs() < 1e-9, "4 m up over 200 m: {}", seg("s1").grade_pct);
    assert!(seg("c1").grade_pct.abs() < 1e-9, "level after a z end");
    assert!((seg("s2").grade_pct + 2.0).abs() < 1e-9);
    assert_eq!(seg("c2").bank_deg, 4.0);
    // c4's right border on the outside of a left curve: kerbs both sides
    assert_eq!(seg("c4").kerbs, Some(griplimit::track::KerbSides::Both));
    let r = imp.report.join("\n");
    for needle in
        ["\"Graphic\"", "\"Pits\"", "s3/Left Side", "banking 3° … 5°", "sand", "asphalt-lines"]
    {
        assert!(r.contains(needle), "report lacks {needle}:\n{r}");
    }
    let t = Track::build(imp.spec.clone(), Path::new("square")).unwrap();
    assert_eq!(t.corner_sequence(), "LLLL");
    assert!(t.direction > 0.0);
}

#[test]
fn malformed_torcs_files_name_the_field() {
    for (edit, needle) in [
        (("params", "parms"), "expected a TORCS <params>"),
        (
            (
                "val=\"str\"/><attnum name=\"lg\" unit=\"m\" val=\"200\"/><attnum name=\"z end\"",
                "val=\"bend\"/><attnum name=\"lg\" unit=\"m\" val=\"200\"/><attnum name=\"z end\"",
            ),
            "s1/type",
        ),
        (("unit=\"ft\" val=\"40\"", "unit=\"furlong\" val=\"40\""), "Main Track/width"),
        (
            (
                "name=\"lg\" unit=\"m\" val=\"140\"/><attnum name=\"grade\"",
                "name=\"lg\" unit=\"m\" val=\"x\"/><attnum name=\"grade\"",
            ),
            "s2/lg",
        ),
        (("</params>", ""), "not well-formed"),
    ] {
        let text = TORCS_SQUARE.replace(edit.0, edit.1);
        assert_ne!(text, TORCS_SQUARE, "{needle}: the edit did not apply");
        let e = import_torcs(&text, Path::new("square.xml")).unwrap_err().to_string();
        assert!(e.contains("square.xml") && e.contains(needle), "{needle}: {e}");
    }
}

// ---- the studio's evaluation of a draft ----

#[test]
fn the_studio_names_every_problem_of_a_draft() {
    let car = griplimit::vehicle::CarSpec::load(Path::new(&format!(
        "{}/configs/cars/155-dtm.toml",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap();
    use griplimit::config::Validate;
    let oval = load("oval").spec;
    let (e, t) = griplimit::studio::evaluate(&oval, &car, 9.81, Path::new("draft"));
    assert!(e.ok && t.is_some(), "{:?}", e.issues);
    assert!((e.length_m.unwrap() - 676.99).abs() < 0.01);
    assert!(e.qss_line_s.unwrap() < e.qss_centreline_s.unwrap());
    let g = e.geometry.unwrap();
    assert_eq!(g.segments.len(), 4);
    assert_eq!(g.marks.len(), 6, "a mark every 100 m");
    // both turns below the car's turning circle: each named, and the build error too
    let mut bad = oval.clone();
    for i in [1, 3] {
        bad.segments[i].radius_start_m = Some(2.0);
    }
    let (e, t) = griplimit::studio::evaluate(&bad, &car, 9.81, Path::new("draft"));
    assert!(!e.ok && t.is_none());
    let fields: Vec<&str> = e.issues.iter().map(|i| i.field.as_str()).collect();
    assert_eq!(
        fields[..2],
        ["segment[1] \"turn1\".radius_start_m", "segment[3] \"turn2\".radius_start_m"]
    );
    assert!(e.issues[0].message.contains("turning circle"), "{:?}", e.issues);
    assert_eq!(e.issues.len(), 3, "{:?}", e.issues);
}

#[test]
fn brondehach_from_torcs_segment_data_imports_as_our_track() {
    let path = format!("{}/tests/data/brondehach_torcs.xml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let imp = import_torcs(&text, Path::new(&path)).unwrap();
    let t = Track::build(imp.spec.clone(), Path::new(&path)).unwrap();
    let ours = load("brondehach");
    assert_eq!(t.segments.len(), ours.segments.len());
    assert!((t.length_m - ours.length_m).abs() < 1e-6, "{} vs {}", t.length_m, ours.length_m);
    assert_eq!(t.corner_sequence(), ours.corner_sequence());
    assert!(t.direction < 0.0);
    // the grades come back from the z written at the segment ends (to the 0.1 mm of the file)
    for (a, b) in imp.spec.segments.iter().zip(&ours.spec.segments) {
        assert!(
            (a.grade_pct - b.grade_pct).abs() < 0.01,
            "{}: {} vs {}",
            a.name,
            a.grade_pct,
            b.grade_pct
        );
    }
    assert!(imp.report.iter().any(|l| l.contains("asphalt2-lines")), "{:?}", imp.report);
}
