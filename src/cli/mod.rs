//! One module per subcommand: its arguments (clap) and one small function that loads the files,
//! calls the library and prints the result.

pub mod bench;
pub mod drive;
pub mod plot;
pub mod render;
pub mod serve_scr;
#[cfg(feature = "studio")]
pub mod studio;
pub mod study;
pub mod track;
pub mod train;

use anyhow::Result;
use griplimit::config::Validate;
use griplimit::sim::SimConfig;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::PathBuf;
use std::sync::Arc;

/// Environment defaults for the renderer, set before any thread starts.
pub fn set_process_defaults() {
    // lavapipe: rasterising in the thread that submits (no rasteriser threads) is fastest with one
    // renderer per core, as the environments use it (docs/camera.md)
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        // SAFETY: called first in main, when no other thread exists
        unsafe { std::env::set_var("LP_NUM_THREADS", "0") };
    }
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: as above; silences Mesa's harmless warning on headless machines
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}

/// The track, car and physics-stepping files of a run.
#[derive(clap::Args)]
pub struct Files {
    #[arg(long, default_value = "tracks/brondehach.toml")]
    pub track: PathBuf,
    #[arg(long, default_value = "configs/cars/155-dtm.toml")]
    pub car: PathBuf,
    /// Physics stepping file.
    #[arg(long, default_value = "configs/sim.toml")]
    pub sim: PathBuf,
}

impl Files {
    pub fn load(&self) -> Result<(Arc<Track>, CarSpec, SimConfig)> {
        Ok((
            Arc::new(Track::load(&self.track)?),
            CarSpec::load(&self.car)?,
            SimConfig::load(&self.sim)?,
        ))
    }
}
