//! PPO (Schulman et al. 2017) in burn, as in the paper: one network from observations to a diagonal
//! Gaussian over the two actions and a value, trained with the clipped surrogate, the clipped value
//! loss and an entropy bonus; the hyper-parameters of Table 2 in `configs/train/paper.toml`.
//!
//! - [`config`]: every hyper-parameter; [`gae`]: advantages and returns; [`buffer`]: the rollout;
//! - [`model`]: the networks and their optimiser; [`loss`]: the PPO loss; [`update`]: the epochs
//!   of minibatch steps; [`learner`]: what the training loop needs of them; [`backend`]: flex or
//!   libtorch; [`reward_scale`]: the optional scaling of rewards by the return's running std;
//!   [`test_action`]: the action a test episode applies (the mean, as in the paper, or others).

pub mod backend;
pub mod buffer;
pub mod config;
pub mod gae;
pub mod learner;
pub mod loss;
pub mod model;
pub mod reward_scale;
pub mod test_action;
pub mod update;

pub use backend::BackendKind;
pub use config::{CriticKind, LrAfterFirstLap, PpoConfig, RewardScaling};
pub use learner::{ActOut, Learner, Minibatch, Phase, UpdateStats};
pub use test_action::TestAction;
