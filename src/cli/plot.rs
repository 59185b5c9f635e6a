//! `griplimit plot episode | learning | imitation | compare`.

use super::Files;
use anyhow::{Context, Result, bail};
use clap::Subcommand;
use griplimit::config::Validate;
use griplimit::plot::laps::{self, ReferenceLap};
use griplimit::study::manoeuvres::{QssLaps, qss_laps};
use griplimit::telemetry::read_csv;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum PlotKind {
    /// One recorded episode: inputs, speeds, track position, g-g diagram, trajectory.
    Episode {
        #[arg(long)]
        telemetry: PathBuf,
        #[arg(long, default_value = "tracks/brondehach.toml")]
        track: PathBuf,
        /// For the wheel radius (wheel speeds in km/h).
        #[arg(long, default_value = "configs/cars/155-dtm.toml")]
        car: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// A training run's learning curves (test distance and lap time against steps, returns, losses).
    Learning {
        /// The run folder (with progress.csv).
        #[arg(long)]
        run: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// An imitation run's rounds (test distance and lap time, error against the expert, collection).
    Imitation {
        /// The imitation run folder (with imitation.csv).
        #[arg(long)]
        run: PathBuf,
        #[arg(long)]
        out: PathBuf,
    },
    /// Two or more laps overlaid, with the time difference to the first.
    Compare {
        /// Telemetry files (repeat; at least two).
        #[arg(long, required = true)]
        telemetry: Vec<PathBuf>,
        /// Names for the legend, in the same order (default: the file names).
        #[arg(long)]
        name: Vec<String>,
        /// Also draw the QSS lap on the minimum-curvature line of --track with --car (its speed
        /// profile and g-g points).
        #[arg(long)]
        qss: bool,
        #[command(flatten)]
        files: Files,
        #[arg(long)]
        out: PathBuf,
    },
}

/// The QSS lap on the minimum-curvature line as a reference lap for `plot compare`.
fn qss_reference(files: &Files) -> Result<ReferenceLap> {
    let (track, car, sim) = files.load()?;
    let g = sim.gravity_mps2;
    let QssLaps { line, line_lap: lap, .. } = qss_laps(&track, &car, g);
    let n = line.s_m.len();
    let gg_g = (0..n)
        .map(|i| {
            let (v, w) = (lap.v_mps[i], lap.v_mps[(i + 1) % n]);
            let ax = (w * w - v * v) / (2.0 * line.step_m(i).max(1e-3));
            (v * v * line.curvature_1pm[i] / g, ax / g)
        })
        .collect();
    Ok(ReferenceLap {
        name: format!("QSS, min-curvature line ({:.2} s)", lap.lap_time_s),
        speed_kmh: (0..n).map(|i| (line.track_s_m[i], lap.v_mps[i] * 3.6)).collect(),
        gg_g,
        track_length_m: track.length_m,
    })
}

pub fn run(what: PlotKind) -> Result<()> {
    let out = match what {
        PlotKind::Episode { telemetry, track, car, out } => {
            let samples = read_csv(&telemetry)?;
            let track = Track::load(&track)?;
            let car = CarSpec::load(&car)?;
            laps::episode(&samples, &track, car.tire.radius_m, &out)
                .with_context(|| format!("cannot write {}", out.display()))?;
            out
        }
        PlotKind::Learning { run, out } => {
            laps::learning(&run, &out)?;
            out
        }
        PlotKind::Imitation { run, out } => {
            laps::imitation(&run, &out)?;
            out
        }
        PlotKind::Compare { telemetry, name, qss, files, out } => {
            if telemetry.len() < 2 {
                bail!(
                    "--telemetry: expected at least two files to compare, got {}",
                    telemetry.len()
                );
            }
            if !name.is_empty() && name.len() != telemetry.len() {
                bail!(
                    "--name: expected one name per --telemetry file ({}), got {}",
                    telemetry.len(),
                    name.len()
                );
            }
            let mut runs = Vec::new();
            for (i, t) in telemetry.iter().enumerate() {
                let n = name.get(i).cloned().unwrap_or_else(|| {
                    t.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
                });
                runs.push((n, read_csv(t)?));
            }
            let reference = if qss { Some(qss_reference(&files)?) } else { None };
            laps::compare(&runs, reference.as_ref(), &out)
                .with_context(|| format!("cannot write {}", out.display()))?;
            out
        }
    };
    println!("wrote {}", out.display());
    Ok(())
}
