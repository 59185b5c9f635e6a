//! The racing environment of the paper, with Gymnasium's conventions: observations (stacked
//! 84x84 grayscale frames, or a TORCS/SCR-like state vector), 2 continuous actions, the reward of
//! eq. 1–3 and Table 1, termination and truncation, recording, and a vectorised version.

pub mod config;
#[allow(clippy::module_inception)]
mod env;
pub mod observation;
pub mod reward;
mod vec_env;
pub mod workers;

pub use config::{EnvConfig, ObservationKind, RewardConfig, RewardKind, StartKind};
pub use env::{Env, EnvCore, Info, Observation, Shared, StepResult};
pub use observation::BoxSpace;
pub use reward::Termination;
pub use vec_env::VecEnv;

use crate::config::{ConfigError, Validate};
use crate::sim::SimConfig;
use crate::track::Track;
use crate::vehicle::CarSpec;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

/// A run file (`configs/train/*.toml`): `[env]`, `[reward]` and `[ppo]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub env: EnvConfig,
    pub reward: RewardConfig,
    pub ppo: crate::ppo::PpoConfig,
}

/// The old name of [`RunFile`].
pub type EnvFile = RunFile;

impl Validate for RunFile {
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        self.env.validate(file)?;
        self.reward.validate(file)?;
        self.ppo.validate(file)
    }
}

impl RunFile {

    /// Loads the track, car and stepping files it names and builds what the instances share.
    pub fn shared(&self) -> Result<Arc<Shared>, ConfigError> {
        let track = Arc::new(Track::load(&self.env.track)?);
        let car = CarSpec::load(&self.env.car)?;
        let sim = SimConfig::load(&self.env.sim)?;
        Ok(Shared::new(track, car, sim, self.env.clone(), self.reward.clone()))
    }
}
