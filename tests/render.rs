//! The offscreen camera on lavapipe (or a GPU): shape, determinism, and that the picture follows
//! the car. Needs a Vulkan driver (Debian: mesa-vulkan-drivers), which scripts/setup.sh installs.

use griplimit::config::Validate;
use griplimit::render::{CameraPose, ImageFormat, RenderConfig, Renderer, camera_pose};
use griplimit::sim::{Sim, SimConfig, StartState};
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::Path;
use std::sync::Arc;

fn setup() -> (Arc<Track>, CarSpec) {
    let root = env!("CARGO_MANIFEST_DIR");
    let t = Arc::new(Track::load(Path::new(&format!("{root}/tracks/brondehach.toml"))).unwrap());
    let c = CarSpec::load(Path::new(&format!("{root}/configs/cars/155-dtm.toml"))).unwrap();
    (t, c)
}

fn pose(track: &Arc<Track>, car: &CarSpec, start: StartState) -> CameraPose {
    let sim = Sim::new(track.clone(), car, SimConfig::default(), start);
    camera_pose(sim.view(), &car.camera)
}

/// Column centroid and coverage of the asphalt pixels (luma 0.2..0.3) in rows 36..46 (just below the horizon, where the road edges are in the frame) of an 84x84 frame.
fn road_centroid(img: &[u8]) -> (f64, f64) {
    let (mut sum, mut n) = (0.0f64, 0.0f64);
    for y in 36..46 {
        for x in 0..84 {
            let v = img[y * 84 + x];
            if (50..=78).contains(&v) {
                sum += x as f64;
                n += 1.0;
            }
        }
    }
    (sum / n.max(1.0), n / (10.0 * 84.0))
}

#[test]
fn agent_frames_are_84x84_gray_and_batched() {
    let (t, c) = setup();
    let mut r = Renderer::new(&t, RenderConfig::agent(4)).unwrap();
    let poses: Vec<_> =
        [40.0, 500.0, 1200.0].iter().map(|&s| pose(&t, &c, StartState::at(s))).collect();
    let one = r.render(&poses[..1]).unwrap();
    assert_eq!(one.len(), 84 * 84);
    let three = r.render(&poses).unwrap();
    assert_eq!(three.len(), 3 * 84 * 84);
    // the batch's first layer is the single view
    assert_eq!(&three[..84 * 84], &one[..]);
    // too many views is an error, not a panic
    assert!(r.render(&vec![poses[0]; 5]).is_err());
}

#[test]
fn frames_are_deterministic_and_differ_by_position() {
    let (t, c) = setup();
    let mut a = Renderer::new(&t, RenderConfig::agent(2)).unwrap();
    let mut b = Renderer::new(&t, RenderConfig::agent(1)).unwrap();
    let p = pose(&t, &c, StartState::at(1500.0));
    let q = pose(&t, &c, StartState::at(1520.0));
    let fa = a.render(&[p]).unwrap();
    assert_eq!(fa, a.render(&[p]).unwrap());
    assert_eq!(fa, b.render(&[p]).unwrap(), "two renderers give the same frame");
    let fq = a.render(&[q]).unwrap();
    let differ = fa.iter().zip(&fq).filter(|(x, y)| x != y).count();
    assert!(differ > 300, "only {differ} pixels differ 20 m apart");
}

#[test]
fn road_is_in_the_lower_middle_and_shifts_with_offset_and_yaw() {
    let (t, c) = setup();
    let mut r = Renderer::new(&t, RenderConfig::agent(1)).unwrap();
    // straight48 (s 2..86 m) is straight
    let centre = r.render(&[pose(&t, &c, StartState::at(20.0))]).unwrap();
    let (x0, frac) = road_centroid(&centre);
    assert!((x0 - 41.5).abs() < 3.0, "road centroid column {x0}");
    assert!(frac > 0.3, "road covers only {frac} of the band below the horizon");
    // the sky is at the top
    assert!(centre[..84 * 10].iter().all(|&v| v > 150), "top rows are not sky");
    // car 3 m to the left: the road moves right in the image
    let left =
        r.render(&[pose(&t, &c, StartState { lateral_m: 3.0, ..StartState::at(20.0) })]).unwrap();
    let (xl, _) = road_centroid(&left);
    assert!(xl > x0 + 2.0, "offset left: centroid {xl} vs {x0}");
    let right =
        r.render(&[pose(&t, &c, StartState { lateral_m: -3.0, ..StartState::at(20.0) })]).unwrap();
    assert!(road_centroid(&right).0 < x0 - 2.0);
    // car yawed left: the road moves right
    let yawed = r
        .render(&[pose(&t, &c, StartState { heading_offset_rad: 0.15, ..StartState::at(20.0) })])
        .unwrap();
    let (xy, _) = road_centroid(&yawed);
    assert!(xy > x0 + 2.0, "yawed left: centroid {xy} vs {x0}");
}

#[test]
fn rgb_frames_have_three_channels() {
    let (t, c) = setup();
    let cfg =
        RenderConfig { width: 64, height: 48, format: ImageFormat::Rgb, ..RenderConfig::agent(1) };
    let mut r = Renderer::new(&t, cfg).unwrap();
    let img = r.render(&[pose(&t, &c, StartState::at(20.0))]).unwrap();
    assert_eq!(img.len(), 64 * 48 * 3);
    // sky is blue-ish: blue channel above red at the top-left pixel
    assert!(img[2] > img[0]);
    // grass somewhere: green dominant pixels exist
    assert!(
        img.chunks_exact(3)
            .any(|p| p[1] as i32 > p[0] as i32 + 40 && p[1] as i32 > p[2] as i32 + 40)
    );
}

#[test]
fn bad_render_configs_are_errors() {
    let (t, _) = setup();
    let e = Renderer::new(&t, RenderConfig { width: 0, ..RenderConfig::agent(1) })
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("width"), "{e}");
    let e = Renderer::new(&t, RenderConfig::agent(0)).err().unwrap().to_string();
    assert!(e.contains("max_batch"), "{e}");
}

#[test]
fn the_agents_gray_view_is_the_luma_of_the_colour_view() {
    // the gray pipeline shades in luma with its own (fewer) varyings; it must show the same scene
    let (t, c) = setup();
    let mut gray = Renderer::new(&t, RenderConfig::agent(3)).unwrap();
    let mut rgb =
        Renderer::new(&t, RenderConfig { format: ImageFormat::Rgb, ..RenderConfig::agent(3) })
            .unwrap();
    // a straight, a bend with kerbs, a spot with roadside boards and trees
    let poses: Vec<_> =
        [20.0, 640.0, 2410.0].iter().map(|&s| pose(&t, &c, StartState::at(s))).collect();
    let g = gray.render(&poses).unwrap();
    let col = rgb.render(&poses).unwrap();
    let mut worst = 0i32;
    for (k, px) in col.chunks_exact(3).enumerate() {
        let y = 0.299 * px[0] as f64 + 0.587 * px[1] as f64 + 0.114 * px[2] as f64;
        worst = worst.max((g[k] as i32 - y.round() as i32).abs());
    }
    // each RGB channel is rounded to a byte before its luma is taken: at most ~1 level apart
    assert!(worst <= 2, "gray and the luma of the colour view differ by {worst} levels");
    // and the view is not trivially uniform
    let distinct: std::collections::BTreeSet<u8> = g.iter().copied().collect();
    assert!(distinct.len() > 20, "only {} gray levels", distinct.len());
}
