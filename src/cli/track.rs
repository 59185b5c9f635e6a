//! `griplimit track`.

use anyhow::Result;
use clap::Args;
use griplimit::track::Track;
use std::path::PathBuf;

#[derive(Args)]
pub struct TrackArgs {
    #[arg(long)]
    track: PathBuf,
}

pub fn run(a: TrackArgs) -> Result<()> {
    let t = Track::load(&a.track)?;
    let f = t.facts();
    println!(
        "{}: {:.2} m, {} segments, {}",
        t.name,
        t.length_m,
        t.segments.len(),
        if t.direction < 0.0 { "clockwise" } else { "counter-clockwise" }
    );
    println!("corners (runs of same-direction curves): {}", t.corner_sequence());
    println!(
        "tightest radius {:.1} m, elevation {:.1} .. {:.1} m",
        f.min_radius_m, f.min_z_m, f.max_z_m
    );
    println!(
        "closure corrected: heading {:.4}°, position {:.3} m",
        t.closure_heading_error_rad.to_degrees(),
        t.closure_position_error_m
    );
    println!("mesh: {} chunks, {} triangles", f.mesh_chunks, f.mesh_triangles);
    Ok(())
}
