//! `griplimit drive`.

use super::Files;
use anyhow::{Context, Result, bail};
use clap::Args;
use griplimit::driver::{DriveLimits, DriverKind, drive};
use griplimit::progress::Progress;
use griplimit::sim::{Sim, StartState};
use griplimit::telemetry::{Recorder, driving_metrics};
use std::path::PathBuf;

#[derive(Args)]
pub struct DriveArgs {
    #[command(flatten)]
    files: Files,
    #[arg(long, value_enum, default_value_t = DriverKind::Baseline)]
    driver: DriverKind,
    /// The driver's grip margin: the fraction of the tire's peak friction (baseline, default 0.8)
    /// or the lateral friction (racing, default 0.90) its speed profile is planned with.
    #[arg(long)]
    grip_fraction: Option<f64>,
    #[arg(long, default_value_t = 1)]
    laps: usize,
    /// Telemetry CSV to write (one row per control step), with a JSON summary beside it.
    #[arg(long)]
    telemetry: Option<PathBuf>,
    /// Give up after this much simulated time per lap, s.
    #[arg(long, default_value_t = 300.0)]
    max_lap_time_s: f64,
}

pub fn run(a: DriveArgs) -> Result<()> {
    let (track, car, sim_cfg) = a.files.load()?;
    if a.laps == 0 {
        bail!("--laps: expected at least 1");
    }
    if let Some(f) = a.grip_fraction
        && !(f > 0.0 && f <= 1.5)
    {
        bail!("--grip-fraction: expected a fraction in (0, 1.5], got {f}");
    }
    let mut driver = a.driver.make(&track, &car, a.grip_fraction, sim_cfg.gravity_mps2);
    let mut sim = Sim::new(track.clone(), &car, sim_cfg, StartState::at(0.0));
    let mut recorder = match &a.telemetry {
        Some(p) => Some(
            Recorder::create(&p.with_extension(""))
                .with_context(|| format!("cannot write telemetry to {}", p.display()))?,
        ),
        None => None,
    };
    let limits = DriveLimits { laps: a.laps, max_lap_time_s: a.max_lap_time_s };
    let total_m = track.length_m * a.laps as f64;
    let mut progress = Progress::new("drive", total_m as u64, "m");
    let road = track.spec.surfaces.road.friction;
    let g = sim.config.gravity_mps2;
    let mut lap_samples = vec![sim.sample()];
    let summary = drive(&mut sim, driver.as_mut(), &limits, recorder.as_mut(), |s, lap| {
        progress.set_message(format!("{:5.1} km/h  gear {}", s.speed_mps * 3.6, s.gear));
        progress.set_position(s.distance_m.clamp(0.0, total_m) as u64);
        lap_samples.push(*s);
        if let Some(l) = lap {
            let m = driving_metrics(&lap_samples, &car, road, g);
            progress.println(&format!("lap {} {:.3} s: {m}", l.lap, l.lap_time_s));
            lap_samples = vec![*s];
        }
    })?;
    progress.finish();
    if let Some(r) = recorder {
        let p = r.finish(&summary)?;
        println!("telemetry: {} (+ .json summary)", p.display());
    }
    for (i, t) in summary.lap_times_s.iter().enumerate() {
        println!("lap {} time {:.3} s", i + 1, t);
    }
    println!(
        "max |track_pos| {:.2}, damage {:.0}, impacts {}: {}",
        summary.max_abs_track_pos,
        summary.damage,
        summary.impacts,
        if summary.clean() { "clean" } else { "not clean" }
    );
    if let Some(f) = summary.failure(&limits) {
        bail!("{f}");
    }
    Ok(())
}
