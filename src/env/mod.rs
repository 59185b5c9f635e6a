//! The racing environment of the paper, with Gymnasium's conventions: observations (stacked
//! 84x84 grayscale frames, or a TORCS/SCR-like state vector), 2 continuous actions, the reward of
//! eq. 1–3 and Table 1, termination and truncation, recording, and a vectorised version.

pub mod config;
#[allow(clippy::module_inception)]
mod env;
mod episode;
pub mod observation;
pub mod reward;
mod vec_env;
pub mod workers;

pub use config::{EnvConfig, ObservationKind, RewardConfig, RewardKind, StartKind};
pub use env::{Env, EnvCore, EnvSnapshot, Info, Observation, Shared, StepResult};
pub use episode::EpisodeSummary;
pub use observation::{BoxSpace, STATE_LEN};
pub use reward::Termination;
pub use vec_env::{AutoReset, VecEnv, VecEnvSnapshot};
