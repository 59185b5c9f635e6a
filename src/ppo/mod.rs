//! PPO (Schulman et al. 2017) in burn, as in the paper: one network from observations to a diagonal
//! Gaussian over the two actions and a value, trained with the clipped surrogate, the clipped value
//! loss and an entropy bonus; the hyper-parameters of Table 2 in `configs/train/paper.toml`.

pub mod backend;
pub mod config;
pub mod gae;
pub mod model;
pub mod tensorboard;
pub mod trainer;

pub use backend::BackendKind;
pub use config::PpoConfig;

use crate::env::{ObservationKind, RunFile};
use model::{BurnLearner, CnnPolicy, MlpPolicy};
use trainer::Learner;

/// The learner for a run file: the CNN for pixels, the MLP for state vectors, on `backend`
/// (`auto` settled for the network; an error if the backend is not in this build or machine).
pub fn make_learner(run: &RunFile, backend: BackendKind) -> anyhow::Result<Box<dyn Learner>> {
    let p = &run.ppo;
    let backend = backend.resolve()?;
    Ok(match run.env.observation {
        ObservationKind::Pixels => {
            let (f, h, w) = (run.env.frame_stack, run.env.height as usize, run.env.width as usize);
            Box::new(BurnLearner::new(p, backend, f * h * w, |d| CnnPolicy::new(f, h, w, p.init_log_std, backend.prefers_space_to_depth(), d))?)
        }
        ObservationKind::State => {
            let n = crate::env::observation::STATE_LEN;
            Box::new(BurnLearner::new(p, backend, n, |d| MlpPolicy::new(n, &p.mlp_hidden, p.init_log_std, d))?)
        }
    })
}
