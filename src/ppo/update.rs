//! The optimisation phase of a PPO update: epochs of shuffled minibatches over the rollout
//! (Schulman et al. 2017, Algorithm 1), stopped early when a minibatch's approximate KL exceeds
//! `target_kl`.

use super::PpoConfig;
use super::buffer::{MinibatchColumns, RolloutBuffer};
use super::learner::{Learner, UpdateStats};
use chacha20::ChaCha8Rng;
use rand::seq::SliceRandom;

/// Runs the gradient steps of one update at learning rate `lr`; returns each step's diagnostics.
pub fn optimise(
    learner: &mut dyn Learner,
    buf: &RolloutBuffer,
    adv: &[f32],
    ret: &[f32],
    cfg: &PpoConfig,
    lr: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<UpdateStats> {
    let mut idx: Vec<usize> = (0..buf.len()).collect();
    let mut stats = Vec::new();
    let mut cols = MinibatchColumns::default();
    let follow = cfg.smoothness_coef > 0.0;
    for _ in 0..cfg.epochs {
        idx.shuffle(rng);
        for chunk in idx.chunks(cfg.minibatch_size) {
            let mb = buf.minibatch(chunk, adv, ret, follow, &mut cols);
            let st = learner.update(&mb, lr);
            stats.push(st);
            if cfg.target_kl > 0.0 && st.approx_kl > cfg.target_kl {
                return stats;
            }
        }
    }
    stats
}

/// Explained variance of the values as predictors of the returns: 1 − Var(R − V) / Var(R).
pub fn explained_variance(returns: &[f32], values: &[f32]) -> f64 {
    let var = |v: &mut dyn Iterator<Item = f64>, n: usize| {
        let xs: Vec<f64> = v.collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64
    };
    let n = returns.len();
    let resid = var(&mut returns.iter().zip(values).map(|(r, v)| (r - v) as f64), n);
    1.0 - resid / var(&mut returns.iter().map(|&r| r as f64), n).max(1e-12)
}
