//! How a test episode turns the policy's Gaussian N(μ, σ²) into the action it applies.
//!
//! The paper tests with the mean action μ. The environment clips every action to [−1, 1], so
//! where μ lies near or beyond a bound the mean's applied action `clip(μ)` is not what the
//! training episodes applied on average, `E[clip(μ + σ·z)]`: at μ = 1.1 and σ = 0.3 the
//! training steering averages 0.92, the mean action steers 1.0. [`TestAction::Expected`] tests
//! with that average instead, [`TestAction::Sampled`] with draws as in training.
//!
//! The pedal action is one axis, + throttle and − brake, and the brake is several times stronger
//! than the engine, so noise around a mean slows the car: at μ = −0.19 and σ = 0.3 the training
//! steps brake at 0.24 on average and throttle at 0.05, where the mean brakes at 0.19 (measured
//! on Brondehach: the noisy car reaches the corner at 605 m 3–5 m/s slower than its mean,
//! docs/runs.md). [`TestAction::ExpectedPedals`] presses each pedal at its training average,
//! `E[clip(μ + σ·z, 0, 1)]` of throttle and `E[clip(−μ − σ·z, 0, 1)]` of brake, both at once:
//! deterministic, and the average pedal force training applied (the drive and brake torques are
//! linear in their pedals), where the other modes give their difference. On those Brondehach
//! policies it drove like the mean, not like the noisy car: the noise of both components together
//! slows it (docs/runs.md, `state_value_clip_ab`).

use crate::vehicle::Controls;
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
    /// Each pedal at its expected value under the policy's noise, both at once, and the expected
    /// steering (see the module documentation): deterministic.
    ExpectedPedals,
}

impl TestAction {
    /// The action for a policy with means `mean` and log standard deviations `log_std`; `rng`
    /// is drawn from only by [`TestAction::Sampled`]. [`TestAction::ExpectedPedals`] gives the
    /// expected action (its pedals' difference); its step is [`TestAction::pedals`].
    pub fn pick(self, mean: [f32; 2], log_std: [f32; 2], rng: &mut ChaCha8Rng) -> [f32; 2] {
        match self {
            Self::Mean => mean,
            Self::Expected | Self::ExpectedPedals => {
                [0, 1].map(|k| expected_clipped(mean[k] as f64, (log_std[k] as f64).exp()) as f32)
            }
            Self::Sampled => [0, 1].map(|k| {
                let z: f32 = rng.sample(rand_distr::StandardNormal);
                mean[k] + log_std[k].exp() * z
            }),
        }
    }

    /// The controls of an [`TestAction::ExpectedPedals`] step (None for the other modes, which
    /// step with [`TestAction::pick`]'s action): throttle `E[clip(X, 0, 1)]`, brake
    /// `E[clip(−X, 0, 1)]` for X ~ N(μ₀, σ₀²), steering `E[clip(Y, −1, 1)]` for Y ~ N(μ₁, σ₁²).
    /// Throttle less brake is the expected action's pedal.
    pub fn pedals(self, mean: [f32; 2], log_std: [f32; 2]) -> Option<Controls> {
        if self != Self::ExpectedPedals {
            return None;
        }
        let (m, s) = ([mean[0] as f64, mean[1] as f64], [0, 1].map(|k| (log_std[k] as f64).exp()));
        Some(Controls::pedals(
            expected_clipped_to(m[0], s[0], 0.0, 1.0),
            -expected_clipped_to(m[0], s[0], -1.0, 0.0),
            expected_clipped(m[1], s[1]),
        ))
    }
}

/// `E[clip(X, −1, 1)]` for X ~ N(`mean`, `std`²) ([`expected_clipped_to`]).
pub fn expected_clipped(mean: f64, std: f64) -> f64 {
    expected_clipped_to(mean, std, -1.0, 1.0)
}

/// `E[clip(X, lo, hi)]` for X ~ N(`mean`, `std`²): with α = (lo − μ)/σ, β = (hi − μ)/σ,
/// lo·Φ(α) + hi·(1 − Φ(β)) + μ (Φ(β) − Φ(α)) + σ (φ(α) − φ(β)) (the mean of a censored normal);
/// `clip(mean)` when `std` is 0.
pub fn expected_clipped_to(mean: f64, std: f64, lo: f64, hi: f64) -> f64 {
    if std <= 0.0 || !std.is_finite() {
        return mean.clamp(lo, hi);
    }
    let cdf = |x: f64| 0.5 * libm::erfc(-x / std::f64::consts::SQRT_2);
    let pdf = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let (a, b) = ((lo - mean) / std, (hi - mean) / std);
    let (fa, fb) = (cdf(a), cdf(b));
    (lo * fa + hi * (1.0 - fb) + mean * (fb - fa) + std * (pdf(a) - pdf(b))).clamp(lo, hi)
}
