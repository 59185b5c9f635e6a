//! How a test episode turns the policy's Gaussian N(μ, σ²) into the action it applies.
//!
//! The paper tests with the mean action μ. The environment clips every action to [−1, 1], so
//! where μ lies near or beyond a bound the mean's applied action `clip(μ)` is not what the
//! training episodes applied on average, `E[clip(μ + σ·z)]`: at μ = 1.1 and σ = 0.3 the
//! training steering averages 0.92, the mean action steers 1.0. [`TestAction::Expected`] tests
//! with that average instead, [`TestAction::Sampled`] with draws as in training.

use chacha20::ChaCha8Rng;
use rand::RngExt;
use serde::Deserialize;

/// The action of a test episode.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum TestAction {
    /// The mean action μ (the paper; Stable Baselines' `deterministic=True`).
    #[default]
    Mean,
    /// The expected applied action under the policy's noise, `E[clip(μ + σ·z, −1, 1)]` per
    /// component: deterministic, and equal to the average of what training applied.
    Expected,
    /// A draw `μ + σ·z` per step, as in training (seeded by the test's seed).
    Sampled,
}

impl TestAction {
    /// The action for a policy with means `mean` and log standard deviations `log_std`; `rng`
    /// is drawn from only by [`TestAction::Sampled`].
    pub fn pick(self, mean: [f32; 2], log_std: [f32; 2], rng: &mut ChaCha8Rng) -> [f32; 2] {
        match self {
            Self::Mean => mean,
            Self::Expected => {
                [0, 1].map(|k| expected_clipped(mean[k] as f64, (log_std[k] as f64).exp()) as f32)
            }
            Self::Sampled => [0, 1].map(|k| {
                let z: f32 = rng.sample(rand_distr::StandardNormal);
                mean[k] + log_std[k].exp() * z
            }),
        }
    }
}

/// `E[clip(X, −1, 1)]` for X ~ N(`mean`, `std`²): with α = (−1 − μ)/σ, β = (1 − μ)/σ,
/// −Φ(α) + (1 − Φ(β)) + μ (Φ(β) − Φ(α)) + σ (φ(α) − φ(β)) (the mean of a censored normal);
/// `clip(mean)` when `std` is 0.
pub fn expected_clipped(mean: f64, std: f64) -> f64 {
    if std <= 0.0 || !std.is_finite() {
        return mean.clamp(-1.0, 1.0);
    }
    let cdf = |x: f64| 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2);
    let pdf = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let (a, b) = ((-1.0 - mean) / std, (1.0 - mean) / std);
    let (fa, fb) = (cdf(a), cdf(b));
    (-fa + (1.0 - fb) + mean * (fb - fa) + std * (pdf(a) - pdf(b))).clamp(-1.0, 1.0)
}
