//! Reward scaling by the running standard deviation of the discounted return, as Stable-Baselines3's
//! `VecNormalize(norm_reward=True)` and Gymnasium's `NormalizeReward` do (Engstrom et al. 2020,
//! "Implementation Matters in Deep Policy Gradients"): each instance keeps its discounted return
//! G ← γ·G + r; the running variance of all G seen so far scales the rewards the learner sees,
//! r / √(Var G + ε), clipped to ±`clip`. The logged returns stay the environment's own.
//!
//! Its statistics are part of the training state (the checkpoint), so a resumed run scales exactly
//! as an uninterrupted one.

use serde::{Deserialize, Serialize};

/// Added to the variance before the square root (SB3's `epsilon`).
const EPSILON: f64 = 1e-8;

/// Running mean and variance of a stream of values, updated a batch at a time (Chan et al. 1979,
/// the parallel form SB3's `RunningMeanStd` uses, with its starting count of 1e-4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunningMeanStd {
    pub mean: f64,
    pub var: f64,
    pub count: f64,
}

impl Default for RunningMeanStd {
    fn default() -> Self {
        Self { mean: 0.0, var: 1.0, count: 1e-4 }
    }
}

impl RunningMeanStd {
    pub fn update(&mut self, batch: &[f64]) {
        if batch.is_empty() {
            return;
        }
        let n = batch.len() as f64;
        let mean = batch.iter().sum::<f64>() / n;
        let var = batch.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let delta = mean - self.mean;
        let total = self.count + n;
        let m2 = self.var * self.count + var * n + delta * delta * self.count * n / total;
        self.mean += delta * n / total;
        self.var = m2 / total;
        self.count = total;
    }
}

/// The scaler of a run's rewards: one discounted return per training instance and their statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardScaler {
    pub gamma: f64,
    pub clip: f64,
    /// Discounted return of each instance's episode so far.
    pub returns: Vec<f64>,
    pub stats: RunningMeanStd,
}

impl RewardScaler {
    pub fn new(instances: usize, gamma: f64, clip: f64) -> Self {
        Self { gamma, clip, returns: vec![0.0; instances], stats: RunningMeanStd::default() }
    }

    /// Forgets the episodes in flight (they are abandoned, and fresh ones start).
    pub fn drop_episodes(&mut self) {
        self.returns.iter_mut().for_each(|g| *g = 0.0);
    }

    /// The scaled rewards of one vector step (`rewards[e]` of instance e, `done[e]` when its
    /// episode ended in it).
    pub fn scale(&mut self, rewards: &[f64], done: &[bool]) -> Vec<f64> {
        for (g, r) in self.returns.iter_mut().zip(rewards) {
            *g = *g * self.gamma + r;
        }
        self.stats.update(&self.returns);
        let sd = (self.stats.var + EPSILON).sqrt();
        for (g, &d) in self.returns.iter_mut().zip(done) {
            if d {
                *g = 0.0;
            }
        }
        rewards.iter().map(|r| (r / sd).clamp(-self.clip, self.clip)).collect()
    }
}
