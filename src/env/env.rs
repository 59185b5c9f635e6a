//! One racing environment instance: Gymnasium's `reset(seed)` / `step(action)` contract.

use super::config::{EnvConfig, ObservationKind, RewardConfig, RewardKind, StartKind};
use super::episode::EpisodeSummary;
use super::observation::{BoxSpace, RoadAhead, state_vector};
use super::reward::{StepFacts, StepReward, Termination, progress_term, step_reward};
use crate::driver::{BaselineConfig, BaselineDriver};
use crate::render::{CameraPose, RenderConfig, Renderer, camera_pose};
use crate::sim::Sample;
use crate::sim::{Sim, SimConfig, StartState};
use crate::telemetry::Recorder;
use crate::track::{Track, nearest_sample_index, path::centreline};
use crate::vehicle::qss::{self, Envelope};
use crate::vehicle::{CarSpec, Controls};
use chacha20::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;

/// An observation: stacked frames (frame_stack × height × width bytes, oldest first) or the state
/// vector.
#[derive(Debug, Clone, PartialEq)]
pub enum Observation {
    Pixels(Vec<u8>),
    State(Vec<f32>),
    /// The pixels for the policy and the privileged state vector for an asymmetric critic
    /// (`env.critic_state`, set by `ppo.critic = "state"`); the policy never reads the state.
    PixelsAndState(Vec<u8>, Vec<f32>),
}

impl Observation {
    /// Pixels `p`, with the critic's state `critic` when there is one.
    pub fn pixels(p: Vec<u8>, critic: Option<Vec<f32>>) -> Observation {
        match critic {
            Some(v) => Observation::PixelsAndState(p, v),
            None => Observation::Pixels(p),
        }
    }

    /// Its pixels and its reals.
    pub fn dims(&self) -> (usize, usize) {
        match self {
            Observation::Pixels(p) => (p.len(), 0),
            Observation::State(v) => (0, v.len()),
            Observation::PixelsAndState(p, v) => (p.len(), v.len()),
        }
    }

    /// The part the policy sees (the pixels of [`Observation::PixelsAndState`]).
    pub fn for_policy(self) -> Observation {
        match self {
            Observation::PixelsAndState(p, _) => Observation::Pixels(p),
            o => o,
        }
    }
}

/// Side information of a step. The privileged state (full telemetry) lives here, never in the
/// pixel observation.
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    pub sample: Sample,
    /// Centreline progress of this step, m.
    pub progress_m: f64,
    /// The action-bound penalty of this step.
    pub action_penalty: f64,
    pub termination: Option<Termination>,
    /// Set when the episode ended in this step.
    pub episode: Option<EpisodeSummary>,
    /// With auto-reset (VecEnv): the last observation of the episode that just ended; the step's
    /// observation is then the first one of the next episode.
    pub final_observation: Option<Observation>,
    /// With auto-reset (VecEnv): the first state of the next episode (the reset's own info).
    pub reset_sample: Option<Sample>,
}

impl Info {
    /// The info of an episode's first observation (nothing has happened yet).
    pub fn at_start(sample: Sample) -> Self {
        Self {
            sample,
            progress_m: 0.0,
            action_penalty: 0.0,
            termination: None,
            episode: None,
            final_observation: None,
            reset_sample: None,
        }
    }
}

/// What `step` returns.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    pub observation: Observation,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: Info,
}

/// Everything the instances of one configuration share, built once.
pub struct Shared {
    pub track: Arc<Track>,
    pub car: CarSpec,
    pub sim: SimConfig,
    pub env: EnvConfig,
    pub reward: RewardConfig,
    /// The baseline driver: its speed profile caps random start speeds and gives the reference lap.
    pub baseline: BaselineDriver,
    /// Reference lap time at every track sample, s (from the baseline speed profile).
    pub reference_time_s: Vec<f64>,
    /// The state vector's preview of the road ahead (`env.state_preview_m`).
    pub road_ahead: RoadAhead,
    /// Random starts' speeds at every track sample, m/s, when `env.start_speed_qss_fraction` is
    /// above 0 (that fraction of the centreline's QSS lap speed); empty otherwise.
    pub qss_start_speed_mps: Vec<f64>,
}

impl Shared {
    pub fn new(
        track: Arc<Track>,
        car: CarSpec,
        sim: SimConfig,
        env: EnvConfig,
        reward: RewardConfig,
    ) -> Arc<Self> {
        let baseline =
            BaselineDriver::new(&track, &car, BaselineConfig::default(), sim.gravity_mps2);
        let n = track.samples.len();
        let mut t = vec![0.0; n];
        for i in 1..n {
            let v = 0.5 * (baseline.profile_mps[i - 1] + baseline.profile_mps[i]);
            t[i] = t[i - 1] + track.ds_m / v.max(1.0);
        }
        let road_ahead = RoadAhead::new(&track, &env.state_preview_m);
        let qss_start_speed_mps = if env.start_speed_qss_fraction > 0.0 {
            centreline_qss_speeds_mps(&track, &car, sim.gravity_mps2)
                .into_iter()
                .map(|v| env.start_speed_qss_fraction * v)
                .collect()
        } else {
            Vec::new()
        };
        Arc::new(Self {
            track,
            car,
            sim,
            env,
            reward,
            baseline,
            reference_time_s: t,
            road_ahead,
            qss_start_speed_mps,
        })
    }

    /// A random start's speed at lap distance `s` (m), m/s: `env.start_speed_mps` capped by the
    /// baseline driver's profile, or the share `env.start_speed_qss_fraction` of the centreline's
    /// QSS lap speed.
    pub fn random_start_speed_mps(&self, s: f64) -> f64 {
        if self.qss_start_speed_mps.is_empty() {
            return self.env.start_speed_mps.min(self.baseline.target_speed(s));
        }
        let n = self.qss_start_speed_mps.len();
        self.qss_start_speed_mps[nearest_sample_index(s, self.track.ds_m, n)]
    }

    /// Reference time at distance `x` along the loop from the start line (laps unwrapped, so
    /// `x` may exceed the lap length or be negative), s; linear between samples.
    pub fn reference_time(&self, x: f64) -> f64 {
        let n = self.reference_time_s.len();
        let lap = self.reference_lap_time_s();
        let laps = (x / self.track.length_m).floor();
        let u = (x - laps * self.track.length_m) / self.track.ds_m;
        let i = (u.floor() as usize).min(n - 1);
        let next = if i + 1 < n { self.reference_time_s[i + 1] } else { lap };
        laps * lap + self.reference_time_s[i] + (u - i as f64) * (next - self.reference_time_s[i])
    }

    /// Lap time of the reference lap, s.
    pub fn reference_lap_time_s(&self) -> f64 {
        let n = self.reference_time_s.len();
        let v = 0.5 * (self.baseline.profile_mps[n - 1] + self.baseline.profile_mps[0]);
        self.reference_time_s[n - 1] + self.track.ds_m / v.max(1.0)
    }

    /// Distance from an episode's start to its finish, m: `env.laps` lap lengths less the margin.
    pub fn finish_distance_m(&self) -> f64 {
        f64::from(self.env.laps) * self.track.length_m - self.env.finish_margin_m
    }

    /// The render configuration of the agent's camera.
    pub fn render_config(&self, max_batch: u32) -> RenderConfig {
        RenderConfig {
            width: self.env.width,
            height: self.env.height,
            ..RenderConfig::agent(max_batch)
        }
    }

    pub fn observation_space(&self) -> BoxSpace {
        match self.env.observation {
            ObservationKind::Pixels => BoxSpace {
                shape: vec![
                    self.env.frame_stack,
                    self.env.height as usize,
                    self.env.width as usize,
                ],
                low: 0.0,
                high: 255.0,
                dtype: "u8",
            },
            ObservationKind::State => BoxSpace {
                shape: vec![self.env.state_len()],
                low: -f64::INFINITY,
                high: f64::INFINITY,
                dtype: "f32",
            },
        }
    }

    /// Two reals in [−1, 1]: throttle (+) / brake (−), steering (+ left). Values outside are clipped
    /// before they reach the car, and penalised.
    pub fn action_space(&self) -> BoxSpace {
        BoxSpace { shape: vec![2], low: -1.0, high: 1.0, dtype: "f32" }
    }
}

/// The quasi-steady-state lap speed on the centreline (`vehicle::qss` on a 2.5 m path), resampled
/// to every track sample by linear interpolation in lap distance, m/s.
fn centreline_qss_speeds_mps(track: &Track, car: &CarSpec, g: f64) -> Vec<f64> {
    let env = Envelope::new(car, track.spec.surfaces.road.friction, g);
    let path = centreline(track, 2.5);
    let v = qss::solve(&path, &env, qss::top_speed(&env)).v_mps;
    let (s, n, len) = (&path.track_s_m, path.track_s_m.len(), track.length_m);
    let mut j = 0;
    (0..track.samples.len())
        .map(|k| {
            let x = k as f64 * track.ds_m;
            while j + 1 < n && s[j + 1] <= x {
                j += 1;
            }
            // the segment from point j to the next (the last wraps to the first, a lap on)
            let (s0, s1) = (s[j], if j + 1 < n { s[j + 1] } else { s[0] + len });
            let (v0, v1) = (v[j], v[(j + 1) % n]);
            let u = if s1 > s0 { ((x - s0) / (s1 - s0)).clamp(0.0, 1.0) } else { 0.0 };
            v0 + u * (v1 - v0)
        })
        .collect()
}

/// Failures an instance remembers for its failure starts (`env.failure_start_fraction`): enough
/// to cover the few corners a policy fails in at once, few enough to follow it as it learns.
pub const FAILURES_KEPT: usize = 32;

/// One instance without its renderer (a VecEnv renders each worker's run of instances in one batch).
pub struct EnvCore {
    pub shared: Arc<Shared>,
    pub sim: Sim,
    rng: ChaCha8Rng,
    steps: u64,
    episode_return: f64,
    max_abs_track_pos: f64,
    /// Consecutive steps below the reward's `stall_speed_mps`.
    slow_steps: u64,
    frames: VecDeque<Vec<u8>>,
    record_dir: Option<PathBuf>,
    recorder: Option<Recorder>,
    episodes: u64,
    /// The random generator's seed and word position as the current episode began, before its
    /// start was drawn.
    episode_rng: ([u8; 32], u128),
    /// The current episode's raw actions, in order: with `episode_rng` they rebuild it exactly.
    actions: Vec<[f64; 2]>,
    /// Lap distances where the instance's last episodes failed, oldest first (at most
    /// [`FAILURES_KEPT`]), m.
    failures_s_m: VecDeque<f64>,
}

/// An instance's state between two steps, small enough for a checkpoint: the episode in flight is
/// kept as where it began and the actions taken since, and [`EnvCore::restore`] replays them (the
/// physics is deterministic, and a reset depends on earlier episodes only through the failure
/// places, which are kept and change only as an episode ends), so a resumed run
/// continues exactly where an uninterrupted one would. The Rapier world itself is not stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvSnapshot {
    /// ChaCha8 seed and word position of the random generator as the episode began.
    pub rng_seed: [u8; 32],
    pub rng_word_pos: u128,
    /// Episodes begun so far, this one included.
    pub episodes: u64,
    /// The episode's raw actions so far.
    pub actions: Vec<[f64; 2]>,
    /// The frame stack, oldest first (pixel observations; empty for the state vector).
    pub frames: Vec<serde_bytes::ByteBuf>,
    /// Where the last episodes failed, oldest first, m (see `env.failure_start_fraction`).
    #[serde(default)]
    pub failures_s_m: Vec<f64>,
}

impl EnvCore {
    pub fn new(shared: Arc<Shared>, seed: u64) -> Self {
        let sim = Sim::new(
            shared.track.clone(),
            &shared.car,
            shared.sim.clone(),
            StartState::at(shared.env.start_s_m),
        );
        let rng = ChaCha8Rng::seed_from_u64(seed);
        Self {
            shared,
            sim,
            episode_rng: (rng.get_seed(), rng.get_word_pos()),
            actions: Vec::new(),
            failures_s_m: VecDeque::new(),
            rng,
            steps: 0,
            episode_return: 0.0,
            max_abs_track_pos: 0.0,
            slow_steps: 0,
            frames: VecDeque::new(),
            record_dir: None,
            recorder: None,
            episodes: 0,
        }
    }

    /// Records every following episode to `dir/episode_NNNNN.{csv,json}`.
    pub fn record_to(&mut self, dir: Option<PathBuf>) {
        self.record_dir = dir;
    }

    /// Starts a new episode (the physics part of `reset`). With `seed` the random generator is
    /// re-seeded first and the failure places are forgotten, so a seeded reset starts as in a
    /// fresh instance.
    pub fn begin_episode(&mut self, seed: Option<u64>) -> std::io::Result<()> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
            self.failures_s_m.clear();
        }
        self.episode_rng = (self.rng.get_seed(), self.rng.get_word_pos());
        self.actions.clear();
        let sh = self.shared.clone();
        let start = match sh.env.start {
            StartKind::Line => StartState::at(sh.env.start_s_m),
            StartKind::Random => {
                let s = self.random_start_s_m();
                StartState { speed_mps: sh.random_start_speed_mps(s), ..StartState::at(s) }
            }
        };
        self.sim.reset(start);
        self.steps = 0;
        self.episode_return = 0.0;
        self.max_abs_track_pos = 0.0;
        self.slow_steps = 0;
        self.frames.clear();
        self.recorder = match &self.record_dir {
            Some(d) => {
                Some(Recorder::create(&d.join(format!("episode_{:05}.csv", self.episodes)))?)
            }
            None => None,
        };
        self.episodes += 1;
        Ok(())
    }

    /// A random start's lap distance: uniform along the track, or, for the share
    /// `env.failure_start_fraction` once the instance has failed, up to `env.failure_start_lead_m`
    /// before one of its recent failures (the generator is drawn from for this only once the
    /// instance has failed, so runs without the share, and test episodes, start where they
    /// always did), m.
    fn random_start_s_m(&mut self) -> f64 {
        let (env, length) = (&self.shared.env, self.shared.track.length_m);
        if env.failure_start_fraction > 0.0
            && !self.failures_s_m.is_empty()
            && self.rng.random::<f64>() < env.failure_start_fraction
        {
            let failure = self.failures_s_m[self.rng.random_range(0..self.failures_s_m.len())];
            let lead = self.rng.random::<f64>() * env.failure_start_lead_m;
            return (failure - lead).rem_euclid(length);
        }
        self.rng.random_range(0.0..length)
    }

    /// Where the instance's last episodes failed, oldest first, m.
    pub fn failures_s_m(&self) -> impl Iterator<Item = f64> + '_ {
        self.failures_s_m.iter().copied()
    }

    /// The physics part of `step`: applies the (clipped) action for one control step, computes the
    /// reward and the termination.
    pub fn physics_step(
        &mut self,
        raw_action: [f64; 2],
    ) -> std::io::Result<(f64, bool, bool, Info)> {
        self.physics_step_with(raw_action, Controls::new(raw_action[0], raw_action[1]))
    }

    /// A step with the two pedals given apart (the learner's expected-pedals test action); the
    /// reward's action term and the telemetry's actions see `[throttle − brake, steer]`. The
    /// episode's action list keeps that too, so a snapshot of an episode with such steps does not
    /// replay it: test episodes, which are never snapshotted, are what it is for.
    pub fn physics_step_pedals(
        &mut self,
        controls: Controls,
    ) -> std::io::Result<(f64, bool, bool, Info)> {
        self.physics_step_with([controls.throttle_brake(), controls.steer], controls)
    }

    fn physics_step_with(
        &mut self,
        raw_action: [f64; 2],
        controls: Controls,
    ) -> std::io::Result<(f64, bool, bool, Info)> {
        let sh = self.shared.clone();
        let cfg = &sh.reward;
        let d0 = self.sim.odometer.distance_m;
        self.actions.push(raw_action);
        self.sim.step(controls);
        self.steps += 1;
        let progress = self.sim.odometer.distance_m - d0;
        let start = self.sim.start_s_m();
        let dt_ref_s = match cfg.kind {
            RewardKind::Progress => 0.0,
            RewardKind::TimeDifference => {
                sh.reference_time(start + self.sim.odometer.distance_m)
                    - sh.reference_time(start + d0)
            }
        };
        let signal = progress_term(cfg, progress, dt_ref_s, sh.sim.control_dt_s());
        let sample = self.sim.sample();
        self.max_abs_track_pos = self.max_abs_track_pos.max(sample.track_pos.abs());
        self.slow_steps =
            if sample.speed_mps < cfg.stall_speed_mps { self.slow_steps + 1 } else { 0 };
        let facts = StepFacts {
            distance_m: self.sim.odometer.distance_m,
            finish_distance_m: sh.finish_distance_m(),
            progress_m: progress,
            track_pos: sample.track_pos,
            heading_error_rad: sample.heading_error_rad,
            damage: sample.damage,
            steps: self.steps,
            episode_reward: self.episode_return,
            slow_steps: self.slow_steps,
        };
        let StepReward { total: reward, action_penalty: penalty, termination: term } =
            step_reward(cfg, signal, raw_action, facts);
        self.episode_return += reward;
        let finish_truncates = sh.env.finish_truncates && term == Some(Termination::Finished);
        let terminated = term.is_some() && !finish_truncates;
        let truncated = finish_truncates || (!terminated && self.steps >= sh.env.max_steps);
        if let Some(r) = self.recorder.as_mut() {
            r.record(&sample, raw_action, reward)?;
        }
        let episode = (terminated || truncated).then(|| EpisodeSummary {
            steps: self.steps,
            distance_m: self.sim.odometer.distance_m,
            lap_time_s: (term == Some(Termination::Finished)).then_some(self.sim.time_s),
            termination: term,
            truncated,
            episode_return: self.episode_return,
            max_abs_track_pos: self.max_abs_track_pos,
            damage: sample.damage,
        });
        if let Some(ep) = &episode
            && let Some(r) = self.recorder.take()
        {
            r.finish(ep)?;
        }
        if term.is_some_and(Termination::is_failure_place) && sh.env.failure_start_fraction > 0.0 {
            if self.failures_s_m.len() == FAILURES_KEPT {
                self.failures_s_m.pop_front();
            }
            self.failures_s_m.push_back(sample.s_m);
        }
        let info = Info {
            sample,
            progress_m: progress,
            action_penalty: penalty,
            termination: term,
            episode,
            final_observation: None,
            reset_sample: None,
        };
        Ok((reward, terminated, truncated, info))
    }

    /// The chassis camera now.
    pub fn camera_pose(&self) -> CameraPose {
        camera_pose(self.sim.view(), &self.shared.car.camera)
    }

    /// The camera poses a new episode's frame stack starts from, oldest first: with
    /// `env.start_motion_frames`, one per frame of the stack, the start pose moved back along the
    /// car's velocity by a control step per frame (as if it had arrived at its start speed; all
    /// the same for a car at rest); else the start pose alone, which then fills the stack.
    pub fn start_poses(&self) -> Vec<CameraPose> {
        let now = self.camera_pose();
        let k = self.shared.env.frame_stack;
        if !self.shared.env.start_motion_frames || k < 2 {
            return vec![now];
        }
        let view = self.sim.view();
        let v = view.world.bodies[view.car.chassis].linvel();
        let dt_s = self.shared.sim.control_dt_s() as f32;
        (0..k)
            .rev()
            .map(|j| {
                let back_s = dt_s * j as f32;
                let mut p = now;
                p.eye_m = [
                    now.eye_m[0] - v.x * back_s,
                    now.eye_m[1] - v.y * back_s,
                    now.eye_m[2] - v.z * back_s,
                ];
                p
            })
            .collect()
    }

    /// Adds a rendered frame to the stack (after a reset the first frame fills the whole stack).
    pub fn push_frame(&mut self, frame: &[u8]) {
        let k = self.shared.env.frame_stack;
        if self.frames.is_empty() {
            for _ in 0..k {
                self.frames.push_back(frame.to_vec());
            }
        } else {
            roll(&mut self.frames, frame);
        }
    }

    /// Hands over the frame stack of the episode that ends, for an auto-reset (the next
    /// `begin_episode` starts an empty stack).
    pub fn take_frames(&mut self) -> VecDeque<Vec<u8>> {
        std::mem::take(&mut self.frames)
    }

    /// The current observation (pixels need their frames pushed first).
    pub fn observation(&self) -> Observation {
        match self.shared.env.observation {
            ObservationKind::Pixels => {
                let mut v = Vec::with_capacity(self.frames.iter().map(Vec::len).sum());
                for f in &self.frames {
                    v.extend_from_slice(f);
                }
                Observation::pixels(v, self.critic_state())
            }
            ObservationKind::State => {
                Observation::State(state_vector(&self.sim, &self.shared.road_ahead))
            }
        }
    }

    /// The state vector now for the critic of pixel observations (`env.critic_state`), else none.
    pub fn critic_state(&self) -> Option<Vec<f32>> {
        self.shared.env.critic_state.then(|| state_vector(&self.sim, &self.shared.road_ahead))
    }

    /// The instance's state now (see [`EnvSnapshot`]).
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            rng_seed: self.episode_rng.0,
            rng_word_pos: self.episode_rng.1,
            episodes: self.episodes,
            actions: self.actions.clone(),
            frames: self.frames.iter().map(|f| serde_bytes::ByteBuf::from(f.clone())).collect(),
            failures_s_m: self.failures_s_m.iter().copied().collect(),
        }
    }

    /// Puts the instance into the state `snap` was taken in: begins its episode from the saved
    /// generator and replays its actions. A recording instance does not record the replay.
    pub fn restore(&mut self, snap: &EnvSnapshot) -> std::io::Result<()> {
        let bad = |what: String| std::io::Error::new(std::io::ErrorKind::InvalidData, what);
        let frame = (self.shared.env.width * self.shared.env.height) as usize;
        let want = if self.needs_pixels() { self.shared.env.frame_stack } else { 0 };
        if snap.episodes == 0
            || snap.frames.len() != want
            || snap.frames.iter().any(|f| f.len() != frame)
        {
            return Err(bad(format!(
                "environment state: expected an episode begun and {want} frames of {frame} bytes, got {} episodes and {} frames",
                snap.episodes,
                snap.frames.len()
            )));
        }
        if snap.actions.len() as u64 > self.shared.env.max_steps {
            return Err(bad(format!(
                "environment state: {} actions, more than an episode of env.max_steps = {} holds",
                snap.actions.len(),
                self.shared.env.max_steps
            )));
        }
        let length = self.shared.track.length_m;
        if snap.failures_s_m.len() > FAILURES_KEPT
            || snap.failures_s_m.iter().any(|s| !(0.0..=length).contains(s))
        {
            return Err(bad(format!(
                "environment state: expected at most {FAILURES_KEPT} failure places in [0, {length}] m, got {:?}",
                snap.failures_s_m
            )));
        }
        self.failures_s_m = snap.failures_s_m.iter().copied().collect();
        let record_dir = self.record_dir.take();
        let mut rng = ChaCha8Rng::from_seed(snap.rng_seed);
        rng.set_word_pos(snap.rng_word_pos);
        self.rng = rng;
        self.episodes = snap.episodes - 1;
        let replay = self.begin_episode(None).and_then(|()| {
            for &a in &snap.actions {
                self.physics_step(a)?;
            }
            Ok(())
        });
        self.record_dir = record_dir;
        replay?;
        self.frames = snap.frames.iter().map(|f| f.to_vec()).collect();
        Ok(())
    }

    pub fn needs_pixels(&self) -> bool {
        self.shared.env.observation == ObservationKind::Pixels
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// A single environment with its own renderer.
pub struct Env {
    pub core: EnvCore,
    renderer: Option<Renderer>,
}

impl Env {
    pub fn new(shared: Arc<Shared>, seed: u64) -> Result<Self, crate::render::RenderError> {
        let core = EnvCore::new(shared.clone(), seed);
        let renderer = if core.needs_pixels() {
            Some(Renderer::new(&shared.track, shared.render_config(1))?)
        } else {
            None
        };
        Ok(Self { core, renderer })
    }

    /// Renders the views at `poses` (one at a time: the renderer draws batches of one) and pushes
    /// them onto the frame stack, in order.
    fn render_frames(&mut self, poses: &[CameraPose]) -> anyhow::Result<()> {
        if let Some(r) = self.renderer.as_mut() {
            for pose in poses {
                let f = r.render(std::slice::from_ref(pose))?;
                self.core.push_frame(&f);
            }
        }
        Ok(())
    }

    /// Starts an episode; returns the first observation and its info.
    pub fn reset(&mut self, seed: Option<u64>) -> anyhow::Result<(Observation, Info)> {
        self.core.begin_episode(seed)?;
        if self.renderer.is_some() {
            self.render_frames(&self.core.start_poses())?;
        }
        Ok((self.core.observation(), Info::at_start(self.core.sim.sample())))
    }

    /// One control step with the raw action (clipped to [−1, 1] before it reaches the car).
    pub fn step(&mut self, action: [f64; 2]) -> anyhow::Result<StepResult> {
        let stepped = self.core.physics_step(action)?;
        self.finish_step(stepped)
    }

    /// A step with the two pedals given apart ([`EnvCore::physics_step_pedals`]).
    pub fn step_pedals(&mut self, controls: Controls) -> anyhow::Result<StepResult> {
        let stepped = self.core.physics_step_pedals(controls)?;
        self.finish_step(stepped)
    }

    fn finish_step(&mut self, stepped: (f64, bool, bool, Info)) -> anyhow::Result<StepResult> {
        let (reward, terminated, truncated, info) = stepped;
        if self.renderer.is_some() {
            self.render_frames(&[self.core.camera_pose()])?;
        }
        Ok(StepResult { observation: self.core.observation(), reward, terminated, truncated, info })
    }

    pub fn observation_space(&self) -> BoxSpace {
        self.core.shared.observation_space()
    }

    pub fn action_space(&self) -> BoxSpace {
        self.core.shared.action_space()
    }
}

/// A frame stack moved on by one frame (the oldest dropped, `frame` appended), flattened oldest
/// first: what [`EnvCore::push_frame`] then [`EnvCore::observation`] give.
pub fn stack_with(mut stack: VecDeque<Vec<u8>>, frame: &[u8]) -> Vec<u8> {
    roll(&mut stack, frame);
    stack.into_iter().flatten().collect()
}

/// Drops the oldest frame of a full stack and appends `frame`, reusing the dropped buffer.
fn roll(stack: &mut VecDeque<Vec<u8>>, frame: &[u8]) {
    if let Some(mut old) = stack.pop_front() {
        old.copy_from_slice(frame);
        stack.push_back(old);
    }
}
