//! PPO (Schulman et al. 2017) in burn, as in the paper: one network from observations to a diagonal
//! Gaussian over the two actions and a value, trained with the clipped surrogate, the clipped value
//! loss and an entropy bonus; the hyper-parameters of Table 2 in `configs/train/paper.toml`.

pub mod config;
pub mod gae;
pub mod model;
pub mod tensorboard;
pub mod trainer;

pub use config::PpoConfig;

use crate::env::{ObservationKind, RunFile};
use model::{BurnLearner, CnnPolicy, MlpPolicy};
use trainer::Learner;

/// The learner for a run file: the CNN for pixels, the MLP for state vectors.
pub fn make_learner(run: &RunFile) -> Box<dyn Learner> {
    let p = &run.ppo;
    match run.env.observation {
        ObservationKind::Pixels => {
            let (f, h, w) = (run.env.frame_stack, run.env.height as usize, run.env.width as usize);
            Box::new(BurnLearner::new(p, f * h * w, |d| CnnPolicy::new(f, h, w, p.init_log_std, d)))
        }
        ObservationKind::State => {
            let n = crate::env::observation::STATE_LEN;
            Box::new(BurnLearner::new(p, n, |d| MlpPolicy::new(n, &p.mlp_hidden, p.init_log_std, d)))
        }
    }
}
