//! `griplimit study`.

use anyhow::Result;
use clap::Args;
use griplimit::config::Validate;
use griplimit::sim::SimConfig;
use griplimit::study::StudyKind;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args)]
pub struct StudyArgs {
    #[arg(value_enum)]
    name: StudyKind,
    #[arg(long, default_value = "configs/cars/155-dtm.toml")]
    car: PathBuf,
    /// Track (default: the study's own: skidpad, dragstrip or brondehach).
    #[arg(long)]
    track: Option<PathBuf>,
    #[arg(long, default_value = "configs/sim.toml")]
    sim: PathBuf,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: StudyArgs) -> Result<()> {
    let car = CarSpec::load(&a.car)?;
    let sim_cfg = SimConfig::load(&a.sim)?;
    let track = match &a.track {
        Some(t) => Some(Arc::new(Track::load(t)?)),
        None => None,
    };
    let summary = griplimit::study::run(a.name, &car, track, &sim_cfg, &a.out)?;
    println!("{}", std::fs::read_to_string(&summary)?);
    println!("wrote {}", a.out.display());
    Ok(())
}
