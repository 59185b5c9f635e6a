//! PPO (Schulman et al. 2017) in burn, as in the paper: one network from observations to a diagonal
//! Gaussian over the two actions and a value.

pub mod config;
pub mod gae;
pub mod tensorboard;
pub mod trainer;

pub use config::PpoConfig;
