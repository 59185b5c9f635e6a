//! The run file (`configs/train/*.toml`): the environment, its reward and the learner, `[env]`,
//! `[reward]` and `[ppo]`.

use crate::config::{ConfigError, Validate};
use crate::env::{EnvConfig, RewardConfig, Shared};
use crate::ppo::PpoConfig;
use crate::sim::SimConfig;
use crate::track::Track;
use crate::vehicle::CarSpec;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub env: EnvConfig,
    pub reward: RewardConfig,
    pub ppo: PpoConfig,
}

impl Validate for RunFile {
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        self.env.validate(file)?;
        self.reward.validate(file)?;
        self.ppo.validate(file)
    }
}

impl RunFile {
    /// Reads, parses and validates a run file; also returns its text (a run folder keeps it, and
    /// `--resume` checks that it is unchanged).
    pub fn load_with_text(path: &Path) -> Result<(Self, String), ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::new(path, "", format!("cannot read file: {e}")))?;
        Ok((Self::from_toml_str(&text, path)?, text))
    }

    /// Loads the track, car and stepping files it names and builds what the instances share.
    pub fn shared(&self) -> Result<Arc<Shared>, ConfigError> {
        let track = Arc::new(Track::load(&self.env.track)?);
        let car = CarSpec::load(&self.env.car)?;
        let sim = SimConfig::load(&self.env.sim)?;
        Ok(Shared::new(track, car, sim, self.env.clone(), self.reward.clone()))
    }
}
