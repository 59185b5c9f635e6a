//! `griplimit studio`.

use anyhow::{Context, Result};
use clap::Args;
use griplimit::config::Validate;
use griplimit::sim::SimConfig;
use griplimit::studio::{StudioConfig, serve};
use griplimit::vehicle::CarSpec;
use std::io::Write;
use std::net::IpAddr;
use std::path::PathBuf;

#[derive(Args)]
pub struct StudioArgs {
    /// The track file to edit (a new one is started from a generated circuit if it does not exist).
    #[arg(default_value = "tracks/brondehach.toml")]
    track: PathBuf,
    /// Port of the page (0: any free port).
    #[arg(long, default_value_t = 8077)]
    port: u16,
    /// Address to bind (only this machine unless told otherwise).
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// The folder save requests may write into.
    #[arg(long, default_value = "tracks")]
    tracks_dir: PathBuf,
    #[arg(long, default_value = "configs/cars/155-dtm.toml")]
    car: PathBuf,
    /// Physics stepping file.
    #[arg(long, default_value = "configs/sim.toml")]
    sim: PathBuf,
}

pub fn run(a: StudioArgs) -> Result<()> {
    let car = CarSpec::load(&a.car)?;
    let sim = SimConfig::load(&a.sim)?;
    let cfg = StudioConfig {
        file: a.track.clone(),
        tracks_dir: a.tracks_dir,
        car,
        sim,
        host: a.host,
        port: a.port,
    };
    serve(cfg, |addr| {
        println!("studio: editing {} at http://{addr}/ (Ctrl-C ends it)", a.track.display());
        let _ = std::io::stdout().flush();
    })
    .context("studio")
}
