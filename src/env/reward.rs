//! The paper's reward (eq. 1–3, Table 1), whole: r_t = progress_t + r_ter − r_act, with the
//! progress term, the action-bound penalty r_act, and the termination rules with their rewards
//! r_ter.
//!
//! The progress term is the centreline progress of the step, m (eq. 1), or optionally
//! (`reward.kind = "time_difference"`) the change of the time difference to the baseline
//! driver's reference lap, scaled to metres by the reference speed:
//! v_ref·(t_ref(s_t) − t_ref(s_{t−1}) − Δt).
//!
//! The action-bound penalty. As printed, r_act = (|a|/p_sc − p_bnd + 1)² is 0.04 at a = 0 and
//! smallest at |a| = p_sc·(p_bnd − 1) = 3, which cannot be meant for actions that are clipped to
//! [−1, 1]. We keep its two parameters and its purpose (keep the policy's outputs near the feasible
//! range) and use
//!
//!   r_act = p_sc · Σ_i max(0, |a_i| − p_bnd)²
//!
//! zero while every raw action component is within ±p_bnd (the clip range plus 20 % with
//! p_bnd = 1.2, so Gaussian samples just past ±1 are not punished), growing quadratically outside,
//! weighted by p_sc = 15. At |a_i| = 2 it costs 9.6, several steps of progress.

use super::config::{RewardConfig, RewardKind};
use serde::{Deserialize, Serialize};

/// Why an episode terminated (a truncated episode has no termination).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    Finished,
    OffTrack,
    TurnedBack,
    Damaged,
    Backwards,
    LowProgress,
}

impl Termination {
    /// Every reason, in the order of the discriminants (the `ends_*` columns of `progress.csv`).
    pub const ALL: [Termination; 6] = [
        Termination::Finished,
        Termination::OffTrack,
        Termination::TurnedBack,
        Termination::Damaged,
        Termination::Backwards,
        Termination::LowProgress,
    ];

    /// An end that happens at a place on the track: the car left the road, turned back, was
    /// damaged or went backwards. A finished lap is none, and nor is low progress (the car crawled
    /// or stopped, which says nothing about the corner): counting stops as failure places let a
    /// policy that stops make its own starts there (`docs/runs.md`, failure starts on pixels).
    pub fn is_failure_place(self) -> bool {
        !matches!(self, Termination::Finished | Termination::LowProgress)
    }

    /// The reason's name, as serde writes it.
    pub fn name(self) -> &'static str {
        match self {
            Termination::Finished => "finished",
            Termination::OffTrack => "off_track",
            Termination::TurnedBack => "turned_back",
            Termination::Damaged => "damaged",
            Termination::Backwards => "backwards",
            Termination::LowProgress => "low_progress",
        }
    }

    /// The termination reward r_ter of this reason.
    pub fn reward(self, cfg: &RewardConfig) -> f64 {
        match self {
            Termination::Finished => cfg.finish,
            Termination::OffTrack => cfg.off_track,
            Termination::TurnedBack => cfg.turn_back,
            Termination::Damaged => cfg.damage,
            Termination::Backwards => cfg.backwards,
            Termination::LowProgress => cfg.low_progress,
        }
    }
}

/// The progress term of a step, m: the centreline progress `progress_m`, or with
/// `RewardKind::TimeDifference` v_ref·(`dt_ref_s` − `control_dt_s`), where `dt_ref_s` is the
/// reference lap's time between the step's start and end positions.
pub fn progress_term(cfg: &RewardConfig, progress_m: f64, dt_ref_s: f64, control_dt_s: f64) -> f64 {
    match cfg.kind {
        RewardKind::Progress => progress_m,
        RewardKind::TimeDifference => cfg.reference_speed_mps * (dt_ref_s - control_dt_s),
    }
}

/// A step's reward and its parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReward {
    /// r_t = progress term − r_act + r_ter.
    pub total: f64,
    /// The action-bound penalty r_act.
    pub action_penalty: f64,
    /// Why the episode ends with this step, if it does (r_ter is then part of `total`).
    pub termination: Option<Termination>,
}

/// The whole reward of a step from its progress term, the raw action and the facts of the step
/// (`facts.episode_reward` is the episode's reward before this step; the termination rules see
/// it with this step's progress and penalty added).
pub fn step_reward(
    cfg: &RewardConfig,
    progress_term: f64,
    raw_action: [f64; 2],
    facts: StepFacts,
) -> StepReward {
    let penalty = action_penalty(raw_action, cfg);
    let mut total = progress_term - penalty;
    let termination =
        termination(&StepFacts { episode_reward: facts.episode_reward + total, ..facts }, cfg);
    if let Some(t) = termination {
        total += t.reward(cfg);
    }
    StepReward { total, action_penalty: penalty, termination }
}

/// r_act for the raw (unclipped) action.
pub fn action_penalty(raw: [f64; 2], cfg: &RewardConfig) -> f64 {
    raw.iter().map(|a| (a.abs() - cfg.action_bound).max(0.0).powi(2)).sum::<f64>()
        * cfg.action_scale
}

/// What the termination check looks at after a step.
#[derive(Debug, Clone, Copy)]
pub struct StepFacts {
    pub distance_m: f64,
    pub finish_distance_m: f64,
    pub progress_m: f64,
    pub track_pos: f64,
    pub heading_error_rad: f64,
    pub damage: f64,
    pub steps: u64,
    /// Episode reward including this step's progress and penalty (before r_ter).
    pub episode_reward: f64,
    /// Consecutive steps, this one included, below `stall_speed_mps`.
    pub slow_steps: u64,
}

/// The first termination reason that applies, in the order: finished, damaged, off track, turned
/// back, backwards, low progress (the paper's rule, or the optional stall rule).
pub fn termination(f: &StepFacts, cfg: &RewardConfig) -> Option<Termination> {
    if f.distance_m > f.finish_distance_m {
        Some(Termination::Finished)
    } else if f.damage > 0.0 {
        Some(Termination::Damaged)
    } else if f.track_pos.abs() > cfg.off_track_limit {
        Some(Termination::OffTrack)
    } else if f.heading_error_rad.abs() > cfg.turn_back_deg.to_radians() {
        Some(Termination::TurnedBack)
    } else if f.progress_m < -cfg.backwards_tolerance_m {
        Some(Termination::Backwards)
    } else if (f.steps > cfg.low_progress_steps && f.episode_reward < 0.0)
        || (cfg.stall_steps > 0 && f.slow_steps >= cfg.stall_steps)
    {
        Some(Termination::LowProgress)
    } else {
        None
    }
}
