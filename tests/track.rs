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
