//! N instances stepped in parallel on `W` workers: the calling thread and `W − 1` threads kept
//! for the VecEnv's life, which wait for the next step spinning (`super::workers`). A step has two
//! phases:
//! 1. physics: the workers take instances one at a time from a shared counter, so an instance that
//!    costs more (a crash, a reset) does not leave the other workers idle. Right after its physics
//!    step an instance notes its camera pose; if its episode ended, it also sets its frame stack
//!    aside, starts the next episode and notes that episode's first camera pose.
//! 2. camera: the views (one per instance, plus the first view of each episode that restarts) are
//!    dealt out to the workers as contiguous runs of instances, in inverse proportion to each
//!    worker's measured time per view (so the workers finish together); each worker draws its run
//!    in one batch with its own renderer, fills the frame stacks and builds the instances' results.
//!
//! Auto-reset: when an episode ends, `info` keeps its final observation and summary and the
//! returned observation is the first of the next episode (the Stable-Baselines convention, which
//! the paper used).
//!
//! Results do not depend on the number of workers or on which worker steps or draws an instance:
//! each instance has its own physics world and random generator, and a view's pixels do not
//! depend on the renderer or on the batch it is drawn in.

use super::env::{EnvCore, EnvSnapshot, Info, Observation, Shared, StepResult};
use super::observation::BoxSpace;
use super::workers::{SpinBarrier, Workers, lock};
use crate::render::{CameraPose, Renderer};
use crate::sim::Sample;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

/// What the physics phase leaves for the camera phase, per instance.
#[derive(Default)]
struct Slot {
    /// (reward, terminated, truncated, info) of the step.
    result: Option<std::io::Result<(f64, bool, bool, Info)>>,
    /// Camera pose after the step (pixels).
    pose: Option<CameraPose>,
    /// For an episode that ended, or one begun in this step (next-step autoreset): the new
    /// episode's start poses, oldest first ([`EnvCore::start_poses`]; pixels).
    restart_poses: Vec<CameraPose>,
    /// For an episode that ended: its frame stack (pixels) or its last observation (state).
    ended_frames: Option<VecDeque<Vec<u8>>>,
    final_state: Option<Observation>,
    /// For an episode that ended, with `env.critic_state`: its last state vector.
    final_critic_state: Option<Vec<f32>>,
    /// For an episode that ended: the next episode's first state.
    reset_sample: Option<Sample>,
}

/// The worker of each instance when the instances with `weights` (views each) are dealt out as
/// contiguous runs, worker w taking the fraction `shares[w]` of the views: the run an instance's
/// midpoint falls in.
fn owners(weights: &[u8], shares: &[f64]) -> Vec<usize> {
    let total: f64 = weights.iter().map(|&w| w as f64).sum::<f64>().max(1.0);
    let sum: f64 = shares.iter().sum();
    let mut bounds: Vec<f64> = shares
        .iter()
        .scan(0.0, |acc, s| {
            *acc += s / sum;
            Some(*acc)
        })
        .collect();
    if let Some(last) = bounds.last_mut() {
        *last = f64::INFINITY;
    }
    let mut before = 0.0;
    weights
        .iter()
        .map(|&w| {
            let mid = (before + 0.5 * w as f64) / total;
            before += w as f64;
            bounds.iter().position(|&b| mid < b).unwrap_or(shares.len() - 1)
        })
        .collect()
}

/// When an instance whose episode ended starts its next one (Gymnasium's autoreset modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AutoReset {
    /// In the step that ends it: that step returns the next episode's first observation, and the
    /// ended one's last in `info.final_observation` (Stable-Baselines3, the trainer).
    #[default]
    SameStep,
    /// In the step after: the step that ends the episode returns its last observation; the next
    /// step ignores the instance's action and returns the new episode's first observation with
    /// reward 0 (Gymnasium's default, RLlib).
    NextStep,
}

/// Every instance's state between two steps (see [`EnvSnapshot`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VecEnvSnapshot {
    pub instances: Vec<EnvSnapshot>,
    /// With [`AutoReset::NextStep`]: the instances whose episode ended in the last step.
    pub awaiting_reset: Vec<bool>,
}

/// A vector of environments with auto-reset.
pub struct VecEnv {
    pub shared: Arc<Shared>,
    autoreset: AutoReset,
    /// Per instance, with [`AutoReset::NextStep`]: its episode ended in the last step.
    awaiting_reset: Vec<AtomicBool>,
    instances: Vec<Mutex<EnvCore>>,
    slots: Vec<Mutex<Slot>>,
    /// Views of each instance in this step's camera phase (1, or 2 when its episode restarts).
    weights: Vec<AtomicU8>,
    /// One renderer per worker (pixel observations only); worker w locks only its own.
    renderers: Vec<Mutex<Option<Renderer>>>,
    workers: Workers,
    /// Per worker, a running mean of its camera phase's seconds per view: the views are dealt out
    /// in inverse proportion, so the workers finish together. (Which worker draws a view does not
    /// change its pixels, so this changes no result.)
    view_cost_s: Vec<Mutex<f64>>,
}

impl VecEnv {
    /// `n` instances on `threads` workers (the calling thread is one of them).
    pub fn new(shared: Arc<Shared>, n: usize, threads: usize) -> Result<Self> {
        let workers = threads.clamp(1, n.max(1));
        let instances: Vec<Mutex<EnvCore>> =
            (0..n).map(|i| Mutex::new(EnvCore::new(shared.clone(), i as u64))).collect();
        let pixels = instances.first().is_some_and(|c| lock(c).needs_pixels());
        // an even deal gives a worker at most ~n/W instances and their restarts, plus one instance
        // (a worker measured faster may get more: `render_all` then draws several batches)
        let max_batch = (2 * n.div_ceil(workers) + 2).min(256) as u32;
        let renderers = (0..workers)
            .map(|_| {
                if pixels {
                    Renderer::new(&shared.track, shared.render_config(max_batch))
                        .map(|r| Mutex::new(Some(r)))
                } else {
                    Ok(Mutex::new(None))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let pool = Workers::new(workers, "griplimit-env").map_err(|e| {
            anyhow::anyhow!("cannot start the environment's {} worker threads: {e}", workers - 1)
        })?;
        Ok(Self {
            shared,
            autoreset: AutoReset::SameStep,
            awaiting_reset: (0..n).map(|_| AtomicBool::new(false)).collect(),
            slots: (0..n).map(|_| Mutex::new(Slot::default())).collect(),
            weights: (0..n).map(|_| AtomicU8::new(1)).collect(),
            instances,
            view_cost_s: (0..workers).map(|_| Mutex::new(1e-3)).collect(),
            renderers,
            workers: pool,
        })
    }

    pub fn len(&self) -> usize {
        self.instances.len()
    }

    /// The autoreset mode from now on (the default is [`AutoReset::SameStep`]).
    pub fn set_autoreset(&mut self, mode: AutoReset) {
        self.autoreset = mode;
    }

    pub fn is_empty(&self) -> bool {
        self.instances.is_empty()
    }

    /// Number of workers a step runs on.
    pub fn workers(&self) -> usize {
        self.workers.len()
    }

    /// Resets every instance; instance i is seeded with `seed + i`.
    pub fn reset(&mut self, seed: u64) -> Result<Vec<(Observation, Info)>> {
        let n = self.instances.len();
        let owner = owners(&vec![1u8; n], &vec![1.0; self.workers()]);
        for a in &self.awaiting_reset {
            a.store(false, Ordering::Relaxed);
        }
        let instances = &self.instances;
        let parts = on_workers(
            &mut self.workers,
            &self.renderers,
            |w, renderer| -> Result<Vec<(usize, (Observation, Info))>> {
                let mine: Vec<usize> = (0..n).filter(|&k| owner[k] == w).collect();
                let mut guards: Vec<MutexGuard<EnvCore>> =
                    mine.iter().map(|&k| lock(&instances[k])).collect();
                for (c, &k) in guards.iter_mut().zip(&mine) {
                    c.begin_episode(Some(seed + k as u64))?;
                }
                if let Some(r) = renderer {
                    let starts: Vec<Vec<CameraPose>> =
                        guards.iter().map(|c| c.start_poses()).collect();
                    let frames = render_all(r, &starts.concat())?;
                    let mut views = frames.chunks_exact(r.config.frame_bytes());
                    for (c, poses) in guards.iter_mut().zip(&starts) {
                        for f in views.by_ref().take(poses.len()) {
                            c.push_frame(f);
                        }
                    }
                }
                Ok(guards
                    .iter()
                    .zip(&mine)
                    .map(|(c, &k)| (k, (c.observation(), Info::at_start(c.sim.sample()))))
                    .collect())
            },
        );
        gather(n, parts)
    }

    /// Every instance's state now, for a checkpoint (see [`EnvSnapshot`]).
    pub fn snapshot(&self) -> VecEnvSnapshot {
        VecEnvSnapshot {
            instances: self.instances.iter().map(|c| lock(c).snapshot()).collect(),
            awaiting_reset: self.awaiting_reset.iter().map(|a| a.load(Ordering::Relaxed)).collect(),
        }
    }

    /// Puts every instance into the state of `snap` (replaying the episodes in flight on the
    /// workers); returns their current observations, as the step before the snapshot returned them.
    pub fn restore(&mut self, snap: &VecEnvSnapshot) -> Result<Vec<Observation>> {
        let n = self.instances.len();
        anyhow::ensure!(
            snap.instances.len() == n && snap.awaiting_reset.len() == n,
            "environment state: {} instances saved, the run has {n}",
            snap.instances.len()
        );
        for (a, &v) in self.awaiting_reset.iter().zip(&snap.awaiting_reset) {
            a.store(v, Ordering::Relaxed);
        }
        let next = AtomicUsize::new(0);
        let instances = &self.instances;
        let parts = on_workers(
            &mut self.workers,
            &self.renderers,
            |_, _| -> Result<Vec<(usize, Observation)>> {
                let mut out = Vec::new();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n {
                        return Ok(out);
                    }
                    let mut c = lock(&instances[k]);
                    c.restore(&snap.instances[k])?;
                    out.push((k, c.observation()));
                }
            },
        );
        gather(n, parts)
    }

    /// Steps every instance with its action (index order).
    pub fn step(&mut self, actions: &[[f64; 2]]) -> Result<Vec<StepResult>> {
        let n = self.instances.len();
        anyhow::ensure!(actions.len() == n, "expected {n} actions, got {}", actions.len());
        let next = AtomicUsize::new(0);
        let barrier = SpinBarrier::new(self.workers());
        let shares: Vec<f64> = self.view_cost_s.iter().map(|c| 1.0 / *lock(c)).collect();
        let (instances, slots, weights, view_cost_s) =
            (&self.instances, &self.slots, &self.weights, &self.view_cost_s);
        let (mode, awaiting) = (self.autoreset, &self.awaiting_reset);
        let parts = on_workers(
            &mut self.workers,
            &self.renderers,
            |w, renderer| -> Result<Vec<(usize, StepResult)>> {
                // phase 1; a panic must still reach the barrier, or the other workers wait forever
                let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= n {
                            break;
                        }
                        let mut core = lock(&instances[k]);
                        let mut slot = lock(&slots[k]);
                        physics_phase(&mut core, &mut slot, actions[k], mode, &awaiting[k]);
                        weights[k].store(
                            (slot.pose.is_some() as usize + slot.restart_poses.len()).max(1) as u8,
                            Ordering::Relaxed,
                        );
                    }
                }));
                barrier.wait();
                if let Err(panic) = stepped {
                    std::panic::resume_unwind(panic);
                }
                // phase 2: this worker's run of instances
                let wts: Vec<u8> = weights.iter().map(|x| x.load(Ordering::Relaxed)).collect();
                let t_camera = std::time::Instant::now();
                let owner = owners(&wts, &shares);
                let mine: Vec<usize> = (0..n).filter(|&k| owner[k] == w).collect();
                let mut guards: Vec<MutexGuard<EnvCore>> =
                    mine.iter().map(|&k| lock(&instances[k])).collect();
                let mut my_slots: Vec<Slot> =
                    mine.iter().map(|&k| std::mem::take(&mut *lock(&slots[k]))).collect();
                if let Some(r) = renderer {
                    let mut poses = Vec::with_capacity(2 * mine.len());
                    for s in &my_slots {
                        poses.extend(s.pose);
                        poses.extend(&s.restart_poses);
                    }
                    let frames = render_all(r, &poses)?;
                    let mut views = frames.chunks_exact(r.config.frame_bytes());
                    for (c, s) in guards.iter_mut().zip(&mut my_slots) {
                        match s.ended_frames.take() {
                            // the finished episode's final observation: its stack moved on by its
                            // last view; then the next episode's start views
                            Some(stack) => {
                                let view = views.next().expect("the last view of the episode");
                                s.final_state = Some(Observation::pixels(
                                    super::env::stack_with(stack, view),
                                    s.final_critic_state.take(),
                                ));
                                for f in views.by_ref().take(s.restart_poses.len()) {
                                    c.push_frame(f);
                                }
                            }
                            None => {
                                let n = s.pose.is_some() as usize + s.restart_poses.len();
                                for f in views.by_ref().take(n) {
                                    c.push_frame(f);
                                }
                            }
                        }
                    }
                }
                let out = guards
                    .iter()
                    .zip(my_slots)
                    .zip(&mine)
                    .map(|((c, s), &k)| {
                        let (reward, terminated, truncated, mut info) =
                            s.result.expect("every instance was stepped")?;
                        info.final_observation = s.final_state;
                        info.reset_sample = s.reset_sample;
                        Ok((
                            k,
                            StepResult {
                                observation: c.observation(),
                                reward,
                                terminated,
                                truncated,
                                info,
                            },
                        ))
                    })
                    .collect();
                let views: usize = mine.iter().map(|&k| wts[k] as usize).sum();
                if views > 0 {
                    let mut c = lock(&view_cost_s[w]);
                    *c = 0.8 * *c + 0.2 * t_camera.elapsed().as_secs_f64() / views as f64;
                }
                out
            },
        );
        gather(n, parts)
    }

    pub fn observation_space(&self) -> BoxSpace {
        self.shared.observation_space()
    }

    pub fn action_space(&self) -> BoxSpace {
        self.shared.action_space()
    }
}

/// Runs `work(w, renderer_w)` for every worker w, worker 0 on the calling thread; returns the
/// workers' outputs in worker order.
fn on_workers<T: Send>(
    workers: &mut Workers,
    renderers: &[Mutex<Option<Renderer>>],
    work: impl Fn(usize, Option<&mut Renderer>) -> T + Sync,
) -> Vec<T> {
    let out: Vec<Mutex<Option<T>>> = (0..renderers.len()).map(|_| Mutex::new(None)).collect();
    workers.run(&|w| {
        let mut r = lock(&renderers[w]);
        *lock(&out[w]) = Some(work(w, r.as_mut()));
    });
    out.into_iter()
        .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()).expect("every worker ran"))
        .collect()
}

/// One instance's physics phase: the step, its camera pose, and for an episode that ended, the
/// start of the next one (in this step, or with [`AutoReset::NextStep`] instead of the next step).
fn physics_phase(
    core: &mut EnvCore,
    slot: &mut Slot,
    action: [f64; 2],
    mode: AutoReset,
    awaiting: &AtomicBool,
) {
    *slot = Slot::default();
    let pixels = core.needs_pixels();
    if awaiting.swap(false, Ordering::Relaxed) {
        slot.result = Some(
            core.begin_episode(None)
                .map(|()| (0.0, false, false, Info::at_start(core.sim.sample()))),
        );
        if pixels {
            slot.restart_poses = core.start_poses();
        }
        return;
    }
    let r = core.physics_step(action);
    let done = matches!(&r, Ok((_, terminated, truncated, _)) if *terminated || *truncated);
    if pixels {
        slot.pose = Some(core.camera_pose());
    }
    slot.result = Some(r);
    if !done {
        return;
    }
    if mode == AutoReset::NextStep {
        awaiting.store(true, Ordering::Relaxed);
        return;
    }
    if pixels {
        slot.ended_frames = Some(core.take_frames());
        slot.final_critic_state = core.critic_state();
    } else {
        slot.final_state = Some(core.observation());
    }
    match core.begin_episode(None) {
        Ok(()) => {
            if pixels {
                slot.restart_poses = core.start_poses();
            }
            slot.reset_sample = Some(core.sim.sample());
        }
        Err(e) => {
            slot.result = Some(Err(e));
            slot.ended_frames = None;
        }
    }
}

/// All `poses` in batches of the renderer's `max_batch`, back to back.
fn render_all(
    r: &mut Renderer,
    poses: &[CameraPose],
) -> Result<Vec<u8>, crate::render::RenderError> {
    let mut out = Vec::with_capacity(poses.len() * r.config.frame_bytes());
    for batch in poses.chunks(r.config.max_batch as usize) {
        out.extend_from_slice(&r.render(batch)?);
    }
    Ok(out)
}

/// The workers' (instance, result) lists in instance order.
fn gather<T>(n: usize, parts: Vec<Result<Vec<(usize, T)>>>) -> Result<Vec<T>> {
    let mut slots: Vec<Option<T>> = (0..n).map(|_| None).collect();
    for part in parts {
        for (k, v) in part? {
            slots[k] = Some(v);
        }
    }
    Ok(slots.into_iter().map(|s| s.expect("every instance answered")).collect())
}

#[cfg(test)]
mod tests {
    use super::owners;

    #[test]
    fn runs_are_contiguous_and_balanced() {
        // 24 instances, 5 of them restarting (2 views each), on 2 workers: 29 views, 14 or 15 each
        let mut w = vec![1u8; 24];
        for k in [0, 1, 2, 3, 20] {
            w[k] = 2;
        }
        let load = |o: &[usize], t: usize| {
            o.iter().zip(&w).filter(|(x, _)| **x == t).map(|(_, &v)| v as usize).sum::<usize>()
        };
        let o = owners(&w, &[1.0, 1.0]);
        assert!(o.windows(2).all(|p| p[0] <= p[1]), "contiguous: {o:?}");
        assert!(load(&o, 0).abs_diff(load(&o, 1)) <= 2, "{} vs {}", load(&o, 0), load(&o, 1));
        // a worker twice as fast takes about two thirds of the views
        let o = owners(&w, &[2.0, 1.0]);
        assert!(o.windows(2).all(|p| p[0] <= p[1]));
        assert!((18..=21).contains(&load(&o, 0)), "{}", load(&o, 0));
        // every worker gets something when there are more instances than workers
        assert_eq!(owners(&[1; 3], &[1.0; 3]), vec![0, 1, 2]);
        assert_eq!(owners(&[1; 1], &[1.0]), vec![0]);
        assert!(owners(&[2, 1, 1, 1], &[1.0, 1.0]).iter().all(|&x| x < 2));
    }
}
