//! `griplimit plot episode | learning | compare`.

use anyhow::{Context, Result, bail};
use clap::Subcommand;
use griplimit::config::Validate;
use griplimit::plot::laps;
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
    /// Two or more laps overlaid, with the time difference to the first.
    Compare {
        /// Telemetry files (repeat; at least two).
        #[arg(long, required = true)]
        telemetry: Vec<PathBuf>,
        /// Names for the legend, in the same order (default: the file names).
        #[arg(long)]
        name: Vec<String>,
        #[arg(long)]
        out: PathBuf,
    },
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
        PlotKind::Compare { telemetry, name, out } => {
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
            laps::compare(&runs, &out)
                .with_context(|| format!("cannot write {}", out.display()))?;
            out
        }
    };
    println!("wrote {}", out.display());
    Ok(())
}
