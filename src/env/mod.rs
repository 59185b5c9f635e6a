//! The racing environment of the paper, with Gymnasium's conventions: observations (stacked
//! 84x84 grayscale frames, or a TORCS/SCR-like state vector), 2 continuous actions, the reward of
//! eq. 1–3 and Table 1, termination and truncation, recording, and a vectorised version.

pub mod config;
#[allow(clippy::module_inception)]
mod env;
pub mod observation;
pub mod reward;
mod vec_env;

pub use config::{EnvConfig, ObservationKind, RewardConfig, RewardKind, StartKind};
pub use env::{Env, EnvCore, Info, Observation, Shared, StepResult};
pub use observation::BoxSpace;
pub use reward::Termination;
pub use vec_env::VecEnv;

use crate::config::{ConfigError, load_toml};
use crate::sim::SimConfig;
use crate::track::Track;
use crate::vehicle::CarSpec;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

/// The environment part of a run file (`configs/train/*.toml`): `[env]` and `[reward]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvFile {
    pub env: EnvConfig,
    pub reward: RewardConfig,
}

impl EnvFile {
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let f: EnvFile = load_toml(path)?;
        f.env.validate(path)?;
        f.reward.validate(path)?;
        Ok(f)
    }

    /// Parses run-file text (`file` is only used in messages).
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let f: EnvFile = crate::config::parse_toml(text, file)?;
        f.env.validate(file)?;
        f.reward.validate(file)?;
        Ok(f)
    }

    /// Loads the track, car and stepping files it names and builds what the instances share.
    pub fn shared(&self) -> Result<Arc<Shared>, ConfigError> {
        let track = Arc::new(Track::load(&self.env.track)?);
        let car = CarSpec::load(&self.env.car)?;
        let sim = SimConfig::load(&self.env.sim)?;
        Ok(Shared::new(track, car, sim, self.env.clone(), self.reward.clone()))
    }
}
