//! `griplimit serve-scr`.

use super::Files;
use anyhow::{Result, bail};
use clap::Args;
use griplimit::scr::{Pacing, ScrConfig, ScrServer};
use std::net::IpAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Args)]
pub struct ServeScrArgs {
    #[command(flatten)]
    files: Files,
    /// UDP port of car 0; car i listens on port + i.
    #[arg(long, default_value_t = 3001)]
    port: u16,
    /// Address to bind (only this machine unless told otherwise).
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// Cars in the race, one client each.
    #[arg(long, default_value_t = 1)]
    cars: usize,
    /// real-time: 20 control steps per second of wall time; lock-step: each step waits for every
    /// client's reply (for training).
    #[arg(long, value_enum, default_value_t = Pacing::RealTime)]
    pacing: Pacing,
    /// Keep the car's automatic gearbox even when a client sends a gear.
    #[arg(long)]
    auto_gear: bool,
    /// Laps of the race (0: no lap limit).
    #[arg(long, default_value_t = 0)]
    laps: usize,
    /// End the race after this much simulated time, s.
    #[arg(long)]
    max_time_s: Option<f64>,
    /// Drop a client silent for this long (wall time), s.
    #[arg(long, default_value_t = 5.0)]
    client_timeout_s: f64,
    /// Add the car's 64x64 RGB camera image to the sensors (vtorcs's `-vision`, the `img` field).
    #[arg(long)]
    vision: bool,
}

pub fn run(a: ServeScrArgs) -> Result<()> {
    let (track, car, sim_cfg) = a.files.load()?;
    let config = ScrConfig {
        host: a.host,
        base_port: a.port,
        cars: a.cars,
        pacing: a.pacing,
        auto_gear: a.auto_gear,
        laps: a.laps,
        max_time_s: a.max_time_s,
        client_timeout_s: a.client_timeout_s,
        vision: a.vision,
    };
    if let Err(e) = config.validate() {
        bail!("{e}");
    }
    let mut server = ScrServer::bind(config, track, &car, &sim_cfg)?;
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))?;
    let summary = server.run(&stop, &mut |line| eprintln!("{line}"))?;
    for (i, laps) in summary.lap_times_s.iter().enumerate() {
        let t: Vec<String> = laps.iter().map(|t| format!("{t:.3}")).collect();
        println!("car {i}: {:.0} m, laps [{}] s", summary.distance_m[i], t.join(", "));
    }
    Ok(())
}
