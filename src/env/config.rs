//! The environment's configuration: the `[env]` and `[reward]` tables of `configs/train/*.toml`.

use super::observation::STATE_LEN;
use crate::config::{Check, ConfigError};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What the agent observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationKind {
    /// The last `frame_stack` camera frames, 84x84 grayscale each (the paper's 84x84x4).
    Pixels,
    /// TORCS/SCR-like sensors: 19 track-edge range finders, speed, heading error, track_pos,
    /// wheel spin speeds, rpm (see `observation.rs`).
    State,
}

/// Where episodes start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartKind {
    /// At `start_s_m` from rest (the paper).
    Line,
    /// Anywhere along the track, at `start_speed_mps` capped by the baseline driver's grip-limited
    /// speed there, so every corner is practised from the first iteration.
    Random,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EnvConfig {
    /// Track, car and physics-stepping files (relative to the working directory).
    pub track: PathBuf,
    pub car: PathBuf,
    pub sim: PathBuf,
    pub observation: ObservationKind,
    /// With pixels: each observation also carries the state vector, for an asymmetric critic. Not
    /// a key of the `[env]` table: `ppo.critic = "state"` sets it.
    #[serde(skip)]
    pub critic_state: bool,
    /// Frames per pixel observation (oldest first).
    pub frame_stack: usize,
    /// Camera resolution (the paper: 84x84).
    pub width: u32,
    pub height: u32,
    /// Episodes are truncated after this many control steps.
    pub max_steps: u64,
    pub start: StartKind,
    /// Lap distance of a `line` start, m.
    pub start_s_m: f64,
    /// Speed of a `random` start, m/s.
    pub start_speed_mps: f64,
    /// The lap counts as finished this far before a full lap (Brondehach: 3919.3 − 19.3 = 3900 m).
    pub finish_margin_m: f64,
    /// Laps to the finish (default 1, the paper's): an episode finishes `laps` lap lengths less
    /// `finish_margin_m` from its start. `eval --flying` drives 2, timing the second.
    #[serde(default = "default_laps")]
    pub laps: u32,
    /// Beyond the paper (default false): an episode that finishes ends *truncated*, not
    /// terminated, so the learner bootstraps from the value of its final observation as it does at
    /// `max_steps` (partial-episode bootstrapping: Pardo et al. 2018, "Time limits in
    /// reinforcement learning"). From random starts the finish lies a lap after wherever the
    /// episode began, which the observation does not show; as a terminal state it asks the critic
    /// for a drop in value it cannot see coming. The episode's termination stays `finished`, with
    /// its lap time, and the finish reward is still paid (`reward.finish`).
    #[serde(default)]
    pub finish_truncates: bool,
    /// Number of parallel instances (the paper: 24).
    pub instances: usize,
    /// Worker threads that step the instances (0: one per core).
    pub threads: usize,
    /// State vectors: distances ahead along the centreline, m, at which the vector also carries
    /// the road's curvature and vertical curvature (see `observation.rs`); empty (the default):
    /// the 28 SCR-like values only.
    #[serde(default)]
    pub state_preview_m: Vec<f64>,
    /// Random starts, beyond the paper (default 0: off): the share of starts placed up to
    /// `failure_start_lead_m` before where one of the instance's last
    /// [`super::env::FAILURES_KEPT`] episodes failed (left the road, turned back, were damaged
    /// or went backwards: [`super::Termination::is_failure_place`]),
    /// so the corners the agent leaves the road in are practised more often (a start
    /// distribution after the failures, in the spirit of Florensa et al. 2017, "Reverse
    /// curriculum generation"). The other starts stay uniform along the track.
    #[serde(default)]
    pub failure_start_fraction: f64,
    /// How far before a failure such a start lies, drawn uniformly from [0, this], m.
    #[serde(default = "default_failure_start_lead_m")]
    pub failure_start_lead_m: f64,
    /// Pixels, beyond the paper (default false): a new episode's frame stack shows the car
    /// arriving at its start speed (the start view moved back along the car's velocity by one
    /// control step per older frame) instead of the start view in every slot, which is what a
    /// car standing still sees; so a start at speed and a stop look different.
    #[serde(default)]
    pub start_motion_frames: bool,
    /// Random starts, beyond the paper (default 0: off): above 0, a random start's speed is this
    /// fraction of the centreline's quasi-steady-state lap speed there (the car's grip, engine
    /// and brakes: [`crate::vehicle::qss`], the centreline lap of `griplimit study lap`) instead
    /// of `start_speed_mps` capped by the baseline driver's profile; so a start on a straight is
    /// as fast as a quick lap is there, and a braking zone is practised from the speed it is
    /// reached at (starts at 15 m/s never rehearse arriving fast). Test episodes start so too.
    #[serde(default)]
    pub start_speed_qss_fraction: f64,
}

fn default_failure_start_lead_m() -> f64 {
    300.0
}

fn default_laps() -> u32 {
    1
}

/// Which per-step progress signal the reward uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardKind {
    /// Centreline progress per step, m (the paper's eq. 1).
    Progress,
    /// Change of the time difference to the baseline driver's reference lap, scaled by the
    /// reference speed to metres: v_ref·(t_ref(s_t) − t_ref(s_{t−1}) − Δt).
    TimeDifference,
}

/// The reward of the paper's eq. 1–3 and Table 1.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RewardConfig {
    pub kind: RewardKind,
    /// Reference speed v_ref, m/s (Table 1: 20).
    pub reference_speed_mps: f64,
    /// Action scaling p_sc (Table 1: 15) and bound p_bnd (Table 1: 1.2); see `reward.rs`.
    pub action_scale: f64,
    pub action_bound: f64,
    /// Termination rewards.
    pub finish: f64,
    pub off_track: f64,
    /// |track_pos| beyond which the car has left the track (Table 1: 1.2).
    pub off_track_limit: f64,
    pub turn_back: f64,
    /// Heading error beyond which the car has turned back, degrees.
    pub turn_back_deg: f64,
    pub damage: f64,
    pub backwards: f64,
    /// A step whose progress is below −this is progress backwards, m (a small tolerance for a car
    /// settling at rest).
    pub backwards_tolerance_m: f64,
    pub low_progress: f64,
    /// Low progress: more than this many steps and the episode reward still < 0 (Table 1: 500).
    pub low_progress_steps: u64,
    /// Beyond the paper (default 0: off): the episode also ends as low progress, with its reward,
    /// once the car has been slower than this for `stall_steps` consecutive steps, m/s. The paper's
    /// rule never ends an episode whose reward is exactly 0, so a car that stops is otherwise only
    /// truncated (docs/limitations.md).
    #[serde(default)]
    pub stall_speed_mps: f64,
    /// Consecutive steps below `stall_speed_mps` that end the episode (default 0: off).
    #[serde(default)]
    pub stall_steps: u64,
}

impl EnvConfig {
    /// Values in a state vector: the 28 SCR-like ones and two per preview distance.
    pub fn state_len(&self) -> usize {
        STATE_LEN + 2 * self.state_preview_m.len()
    }

    /// The worker threads to use: `threads`, or one per core when it is 0.
    pub fn worker_threads(&self) -> usize {
        if self.threads == 0 { super::workers::available_cores() } else { self.threads }
    }

    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        if self.frame_stack == 0 || self.frame_stack > 16 {
            return Err(
                ck.fail("env.frame_stack", format!("expected 1..=16, got {}", self.frame_stack))
            );
        }
        for (k, v) in [("env.width", self.width), ("env.height", self.height)] {
            if !(8..=1024).contains(&v) {
                return Err(ck.fail(k, format!("expected 8..=1024 pixels, got {v}")));
            }
        }
        if self.max_steps == 0 {
            return Err(ck.fail("env.max_steps", "expected at least 1"));
        }
        if self.instances == 0 || self.instances > 1024 {
            return Err(
                ck.fail("env.instances", format!("expected 1..=1024, got {}", self.instances))
            );
        }
        ck.non_negative("env.start_s_m", self.start_s_m)?;
        ck.range("env.start_speed_mps", self.start_speed_mps, 0.0, 100.0)?;
        ck.non_negative("env.finish_margin_m", self.finish_margin_m)?;
        if !(1..=100).contains(&self.laps) {
            return Err(ck.fail("env.laps", format!("expected 1..=100 laps, got {}", self.laps)));
        }
        ck.range("env.failure_start_fraction", self.failure_start_fraction, 0.0, 1.0)?;
        ck.range("env.failure_start_lead_m", self.failure_start_lead_m, 0.0, 10_000.0)?;
        if self.failure_start_fraction > 0.0 && self.start != StartKind::Random {
            return Err(ck.fail(
                "env.failure_start_fraction",
                "expected 0 unless env.start = \"random\" (a line start has one place to start)",
            ));
        }
        ck.range("env.start_speed_qss_fraction", self.start_speed_qss_fraction, 0.0, 1.0)?;
        if self.start_speed_qss_fraction > 0.0 && self.start != StartKind::Random {
            return Err(ck.fail(
                "env.start_speed_qss_fraction",
                "expected 0 unless env.start = \"random\" (a line start is from rest)",
            ));
        }
        if self.state_preview_m.len() > 16 {
            return Err(ck.fail(
                "env.state_preview_m",
                format!("expected at most 16 distances, got {}", self.state_preview_m.len()),
            ));
        }
        if self.observation == ObservationKind::Pixels
            && !self.critic_state
            && !self.state_preview_m.is_empty()
        {
            return Err(ck.fail(
                "env.state_preview_m",
                "a pixel observation carries no state vector unless ppo.critic = \"state\" (`griplimit train`'s asymmetric critic): expected no distances",
            ));
        }
        for (i, &d) in self.state_preview_m.iter().enumerate() {
            if !(d > 0.0 && d <= 1000.0) {
                return Err(ck.fail(
                    &format!("env.state_preview_m[{i}]"),
                    format!("expected a distance ahead in (0, 1000] m, got {d}"),
                ));
            }
        }
        if self.threads > 1024 {
            return Err(ck.fail(
                "env.threads",
                format!("expected 0 (one per core) or 1..=1024, got {}", self.threads),
            ));
        }
        Ok(())
    }
}

impl RewardConfig {
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        ck.positive("reward.reference_speed_mps", self.reference_speed_mps)?;
        ck.non_negative("reward.action_scale", self.action_scale)?;
        ck.range("reward.action_bound", self.action_bound, 1.0, 10.0)?;
        ck.positive("reward.off_track_limit", self.off_track_limit)?;
        ck.range("reward.turn_back_deg", self.turn_back_deg, 1.0, 180.0)?;
        ck.non_negative("reward.backwards_tolerance_m", self.backwards_tolerance_m)?;
        ck.range("reward.stall_speed_mps", self.stall_speed_mps, 0.0, 100.0)?;
        if (self.stall_speed_mps > 0.0) != (self.stall_steps > 0) {
            return Err(ck.fail(
                "reward.stall_speed_mps / reward.stall_steps",
                "expected both set (> 0) to end stalled episodes, or both 0 (off)",
            ));
        }
        for (k, v) in [
            ("finish", self.finish),
            ("off_track", self.off_track),
            ("turn_back", self.turn_back),
            ("damage", self.damage),
            ("backwards", self.backwards),
            ("low_progress", self.low_progress),
        ] {
            if !v.is_finite() {
                return Err(ck.fail(&format!("reward.{k}"), "expected a finite number"));
            }
        }
        Ok(())
    }
}
