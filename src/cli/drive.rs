//! `griplimit drive`.

use super::Files;
use anyhow::{Context, Result, bail};
use clap::Args;
use griplimit::config::Validate;
use griplimit::driver::{
    CornerMargins, DriveLimits, Driver, DriverKind, PracticeConfig, RacingConfig, RacingDriver,
    drive, practise,
};
use griplimit::progress::Progress;
use griplimit::sim::SimConfig;
use griplimit::sim::{Sim, StartState};
use griplimit::telemetry::{Recorder, driving_metrics};
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::PathBuf;
use std::sync::Arc;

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
    /// Racing driver: practise first, at most this many runs (a lap from a standing start and a
    /// flying lap each), learning its margins corner by corner, and drive with the margins of the
    /// fastest flying lap that stayed within |track_pos| 0.9.
    #[arg(long)]
    practice: Option<usize>,
    /// Racing driver: its margins corner by corner from this CSV (as `--save-margins` writes).
    #[arg(long)]
    corner_margins: Option<PathBuf>,
    /// Racing driver: write the margins it drives with to this CSV.
    #[arg(long)]
    save_margins: Option<PathBuf>,
    /// Racing driver: its tuning from this TOML file (the keys of `RacingConfig`, each optional:
    /// margins, line, preview, look-ahead, slide catching); `--grip-fraction` overrides its
    /// `grip_fraction`.
    #[arg(long)]
    racing_config: Option<PathBuf>,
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
    let racing_only = [
        ("--practice", a.practice.is_some()),
        ("--corner-margins", a.corner_margins.is_some()),
        ("--save-margins", a.save_margins.is_some()),
        ("--racing-config", a.racing_config.is_some()),
    ];
    let mut driver = if a.driver == DriverKind::Racing {
        racing_driver(&a, &track, &car, &sim_cfg)?
    } else {
        if let Some((flag, _)) = racing_only.iter().find(|f| f.1) {
            bail!("{flag}: only the racing driver takes this (--driver racing)");
        }
        a.driver.make(&track, &car, a.grip_fraction, sim_cfg.gravity_mps2)
    };
    let mut sim = Sim::new(track.clone(), &car, sim_cfg, StartState::at(0.0));
    let mut recorder = match &a.telemetry {
        Some(p) => Some(
            Recorder::create(p)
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

/// The racing driver with its margins: uniform, read from `--corner-margins`, or learnt in
/// `--practice` runs; written to `--save-margins` when asked.
fn racing_driver(
    a: &DriveArgs,
    track: &Arc<Track>,
    car: &CarSpec,
    sim_cfg: &SimConfig,
) -> Result<Box<dyn Driver + Send>> {
    let mut racing = match &a.racing_config {
        Some(p) => RacingConfig::load(p)?,
        None => RacingConfig::default(),
    };
    if let Some(f) = a.grip_fraction {
        racing.grip_fraction = f;
    }
    let g = sim_cfg.gravity_mps2;
    // practice plans the line once; the other ways plan it below
    let mut line = None;
    let margins = match (a.practice, &a.corner_margins) {
        (Some(_), Some(_)) => bail!("--practice and --corner-margins: give one of them"),
        (Some(0), None) => bail!("--practice: expected at least 1 run"),
        (Some(runs), None) => {
            let cfg = PracticeConfig { max_runs: runs, ..PracticeConfig::default() };
            let mut progress = Progress::new("practice", runs as u64, "runs");
            let p = practise(track, car, sim_cfg, &racing, &cfg, |r, run| {
                let laps: Vec<String> =
                    run.lap_times_s.iter().map(|t| format!("{t:.3} s")).collect();
                progress.println(&format!(
                    "run {}: laps [{}], flying {}, max |track_pos| {:.2}, {}{}",
                    r + 1,
                    laps.join(", "),
                    run.flying_lap_s.map_or("-".into(), |t| format!("{t:.3} s")),
                    run.max_abs_track_pos,
                    if run.held { "held" } else { "not held" },
                    if run.kept { ", kept" } else { "" }
                ));
                progress.set_position(r as u64 + 1);
            })?;
            progress.finish();
            let best = p.best_run();
            println!(
                "practice: {} runs; kept run {}: flying lap {}",
                p.runs.len(),
                p.best + 1,
                best.flying_lap_s.map_or("not held".into(), |t| format!("{t:.3} s"))
            );
            let margins = best.margins.clone();
            line = Some(p.line);
            margins
        }
        (None, Some(path)) => CornerMargins::load(path, track)?,
        (None, None) => racing.uniform_margins(track),
    };
    if let Some(p) = &a.save_margins {
        margins
            .save(p)
            .with_context(|| format!("cannot write corner margins to {}", p.display()))?;
        println!("corner margins: {}", p.display());
    }
    let line = line.unwrap_or_else(|| RacingDriver::plan_line(track, car, &racing, g));
    Ok(Box::new(RacingDriver::on_line(track, car, racing, g, line, &margins)))
}
