//! The run file (`configs/train/*.toml`): the environment, its reward and the learner, `[env]`,
//! `[reward]` and `[ppo]`, and optionally `[tracks]`, the tracks the training episodes run on, and
//! `[imitation]`, DAgger's settings.

use super::imitation::ImitationConfig;
use crate::config::{Check, ConfigError, Validate};
use crate::env::{EnvConfig, ObservationKind, RewardConfig, Shared};
use crate::ppo::{CriticKind, PpoConfig};
use crate::sim::SimConfig;
use crate::track::Track;
use crate::track::generate::{GenerateOptions, generate};
use crate::vehicle::CarSpec;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile {
    pub env: EnvConfig,
    pub reward: RewardConfig,
    pub ppo: PpoConfig,
    /// Where the training episodes run; without it on `[env] track`. The test episodes always run
    /// on `[env] track`, so with `[tracks]` they measure a track the agent did not train on.
    pub tracks: Option<TrackSchedule>,
    /// DAgger from a classical driver (`griplimit imitate`); `train` does not read it.
    pub imitation: Option<ImitationConfig>,
}

/// The tracks of the training episodes, changed every `every_updates` PPO updates (at an update's
/// start: every instance starts a fresh episode on the new track, seeded as at a restart).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum TrackSchedule {
    /// The track files in turn.
    List { files: Vec<PathBuf>, every_updates: u64 },
    /// Generated circuits (`griplimit track generate`), seeds `seed`, `seed + 1`, …
    Generated { seed: u64, length_m: f64, difficulty: f64, every_updates: u64 },
}

/// One track of the schedule: the built track and, for a generated one, its file's text.
pub struct TrainingTrack {
    pub track: Arc<Track>,
    pub file_text: Option<String>,
}

impl TrackSchedule {
    fn every_updates(&self) -> u64 {
        match self {
            TrackSchedule::List { every_updates, .. }
            | TrackSchedule::Generated { every_updates, .. } => *every_updates,
        }
    }
}

impl Validate for RunFile {
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        self.env_config().validate(file)?;
        self.reward.validate(file)?;
        self.ppo.validate(file)?;
        if let Some(i) = &self.imitation {
            i.validate(file)?;
        }
        let ck = Check { file };
        if self.ppo.critic == CriticKind::State && self.env.observation != ObservationKind::Pixels {
            return Err(ck.fail(
                "ppo.critic",
                "\"state\" is the asymmetric critic of a pixel policy: expected env.observation = \"pixels\" (the state-vector MLPs' critic sees the state already)",
            ));
        }
        match &self.tracks {
            None => Ok(()),
            Some(t) if t.every_updates() == 0 => {
                Err(ck.fail("tracks.every_updates", "expected at least 1 update per track"))
            }
            Some(TrackSchedule::List { files, .. }) if files.is_empty() => {
                Err(ck.fail("tracks.files", "expected at least one track file"))
            }
            Some(TrackSchedule::Generated { length_m, difficulty, .. }) => {
                ck.range("tracks.length_m", *length_m, 500.0, 20000.0)?;
                ck.range("tracks.difficulty", *difficulty, 0.0, 1.0)
            }
            Some(_) => Ok(()),
        }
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

    /// Loads the track, car and stepping files it names and builds what the instances share (on
    /// `[env] track`: the test episodes' track).
    pub fn shared(&self) -> Result<Arc<Shared>, ConfigError> {
        let track = Arc::new(Track::load(&self.env.track)?);
        let car = CarSpec::load(&self.env.car)?;
        let sim = SimConfig::load(&self.env.sim)?;
        Ok(Shared::new(track, car, sim, self.env_config(), self.reward.clone()))
    }

    /// `[env]` with what `[ppo]` adds to it: the state vector beside the pixels for an asymmetric
    /// critic.
    fn env_config(&self) -> EnvConfig {
        EnvConfig { critic_state: self.ppo.critic == CriticKind::State, ..self.env.clone() }
    }

    /// Which of `[tracks]`'s tracks the training episodes of PPO update `update` (0-based) run on:
    /// its index in the schedule, 0 without `[tracks]`.
    pub fn training_track_index(&self, update: u64) -> u64 {
        self.tracks.as_ref().map_or(0, |t| update / t.every_updates())
    }

    /// The track of the training episodes for schedule index `k`: `None` without `[tracks]`
    /// (they run on `[env] track`); for a generated track also its file's text (the run folder
    /// keeps it).
    pub fn training_track(&self, k: u64) -> Result<Option<TrainingTrack>, ConfigError> {
        match &self.tracks {
            None => Ok(None),
            Some(TrackSchedule::List { files, .. }) => {
                let f = &files[(k % files.len() as u64) as usize];
                Ok(Some(TrainingTrack { track: Arc::new(Track::load(f)?), file_text: None }))
            }
            Some(TrackSchedule::Generated { seed, length_m, difficulty, .. }) => {
                let (length_m, difficulty) = (*length_m, *difficulty);
                let o = GenerateOptions { seed: seed + k, length_m, difficulty };
                let field = "tracks";
                let spec = generate(&o)
                    .map_err(|e| ConfigError::new("(generated)", field, e.to_string()))?;
                let text = spec
                    .to_toml(&format!(
                        "Training track {k}: griplimit track generate --seed {} --length-m {length_m} --difficulty {difficulty}",
                        o.seed
                    ))
                    .map_err(|e| ConfigError::new("(generated)", field, e.to_string()))?;
                let track = Track::build(spec, Path::new("(generated)"))?;
                Ok(Some(TrainingTrack { track: Arc::new(track), file_text: Some(text) }))
            }
        }
    }
}
