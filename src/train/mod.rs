//! Training runs: the run file, the training loop (rollout → GAE → PPO update → logs → test
//! episode → checkpoint), and what a run folder holds: `config.toml`, `progress.csv`,
//! `sessions.csv`, TensorBoard events, `tests/` and `checkpoint/`; [`branch`], a new run from another's
//! checkpoint under a changed `[ppo]`; and [`imitation`], DAgger from a
//! classical driver, the labelled pre-training variant.

pub mod branch;
pub mod checkpoint;
pub mod imitation;
pub mod logs;
pub mod run_file;
pub mod tensorboard;
pub mod trainer;

pub use branch::branch_run;
pub use checkpoint::TrainState;
pub use imitation::{ImitationConfig, RoundRow, imitate};
pub use run_file::{RunFile, TrackSchedule};
pub use trainer::{TestEpisode, test_episode, train, train_with_budget};

use crate::env::{Observation, ObservationKind};
use crate::ppo::buffer::pixel_to_f32;
use crate::ppo::model::{BurnLearner, CnnPolicy, CnnStateCritic, MlpPolicy};
use crate::ppo::{BackendKind, CriticKind, Learner};

/// The learner for a run file: the CNN for pixels (with a value head, or with `ppo.critic = "state"`
/// an MLP critic on the state vector), the MLPs for state vectors, on `backend`
/// (`auto` settled for the network; an error if the backend is not in this build or machine).
pub fn make_learner(run: &RunFile, backend: BackendKind) -> anyhow::Result<Box<dyn Learner>> {
    let p = &run.ppo;
    let backend = backend.resolve()?;
    let state_len = run.env.state_len();
    Ok(match run.env.observation {
        ObservationKind::Pixels => {
            let (f, h, w) = (run.env.frame_stack, run.env.height as usize, run.env.width as usize);
            let cnn = |d: &_| {
                CnnPolicy::new(f, h, w, p.init_log_std, backend.prefers_space_to_depth(), d)
            };
            match p.critic {
                CriticKind::Shared => Box::new(BurnLearner::new(p, backend, obs_dim(run), cnn)?),
                CriticKind::State => Box::new(BurnLearner::new(p, backend, obs_dim(run), |d| {
                    CnnStateCritic::new(cnn(d), state_len, &p.mlp_hidden, d)
                })?),
            }
        }
        ObservationKind::State => Box::new(BurnLearner::new(p, backend, state_len, |d| {
            MlpPolicy::new(state_len, &p.mlp_hidden, p.init_log_std, d)
        })?),
    })
}

/// Values per observation of a run file's environment.
pub fn obs_dim(run: &RunFile) -> usize {
    match run.env.observation {
        ObservationKind::Pixels => {
            run.env.frame_stack * (run.env.width * run.env.height) as usize
                + if run.ppo.critic == CriticKind::State { run.env.state_len() } else { 0 }
        }
        ObservationKind::State => run.env.state_len(),
    }
}

/// An observation as network input: pixels scaled to [0, 1] (then the critic's state, if any),
/// appended to `out`.
pub fn obs_to_f32(o: &Observation, out: &mut Vec<f32>) {
    match o {
        Observation::Pixels(p) => out.extend(p.iter().map(|&v| pixel_to_f32(v))),
        Observation::State(s) => out.extend_from_slice(s),
        Observation::PixelsAndState(p, s) => {
            out.extend(p.iter().map(|&v| pixel_to_f32(v)));
            out.extend_from_slice(s);
        }
    }
}
