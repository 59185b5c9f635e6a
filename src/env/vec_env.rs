//! N instances stepped in parallel on one worker thread per core. A step has two phases: physics,
//! where the workers take instances one at a time from a shared counter (so an instance that costs
//! more — a crash, a reset — does not leave the other core idle), then the camera, where each worker
//! draws the views of its own instances with its own renderer in one batch. Auto-reset: when an
//! episode ends, `info` keeps its final observation and summary and the returned observation is the
//! first of the next episode (the Stable-Baselines convention, which the paper used).
//!
//! Results do not depend on the number of workers or on which worker steps an instance: each
//! instance has its own physics world and random generator, and a view's pixels do not depend on
//! the batch it is drawn in.

use super::env::{EnvCore, Info, Observation, Shared, StepResult};
use super::observation::BoxSpace;
use crate::render::Renderer;
use anyhow::Result;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Barrier, Mutex, MutexGuard};

/// One worker's instances and its renderer.
struct Group {
    /// Indices of this group's instances in the VecEnv.
    index: Vec<usize>,
    renderer: Option<Renderer>,
}

/// The outcome of one instance's physics step.
type PhysicsOut = std::io::Result<(f64, bool, bool, Info)>;

fn lock(core: &Mutex<EnvCore>) -> MutexGuard<'_, EnvCore> {
    // a worker that panicked poisons nothing we rely on: its panic is re-raised at the join
    core.lock().unwrap_or_else(|e| e.into_inner())
}

impl Group {
    fn reset(&mut self, cores: &[Mutex<EnvCore>], seed: u64) -> Result<Vec<(Observation, Info)>> {
        let mut mine: Vec<MutexGuard<EnvCore>> = self.index.iter().map(|&i| lock(&cores[i])).collect();
        for (c, &i) in mine.iter_mut().zip(&self.index) {
            c.begin_episode(Some(seed + i as u64))?;
        }
        if let Some(r) = self.renderer.as_mut() {
            let poses: Vec<_> = mine.iter().map(|c| c.camera_pose()).collect();
            let frames = r.render(&poses)?;
            let size = frames.len() / poses.len();
            for (j, c) in mine.iter_mut().enumerate() {
                c.push_frame(&frames[j * size..(j + 1) * size]);
            }
        }
        Ok(mine
            .iter()
            .map(|c| {
                let info = Info { sample: c.sim.sample(), progress_m: 0.0, action_penalty: 0.0, termination: None, episode: None, final_observation: None };
                (c.observation(), info)
            })
            .collect())
    }

    /// After the physics phase: this group's views in one batch (for a finished episode its last
    /// view, then the first view of the episode that restarts), the auto-resets, the results.
    fn finish(&mut self, cores: &[Mutex<EnvCore>], physics: &[Mutex<Option<PhysicsOut>>]) -> Result<Vec<StepResult>> {
        let mut mine: Vec<MutexGuard<EnvCore>> = self.index.iter().map(|&i| lock(&cores[i])).collect();
        let mut out = Vec::with_capacity(mine.len());
        for &i in &self.index {
            let r = physics[i].lock().unwrap_or_else(|e| e.into_inner()).take().expect("every instance was stepped");
            out.push(r?);
        }
        let done: Vec<usize> = out.iter().enumerate().filter(|(_, o)| o.1 || o.2).map(|(k, _)| k).collect();
        let n = mine.len();
        let mut finals: Vec<Option<Observation>> = vec![None; n];
        let Some(r) = self.renderer.as_mut() else {
            for &k in &done {
                finals[k] = Some(mine[k].observation());
                mine[k].begin_episode(None)?;
            }
            return Ok(results(&mine, out, finals));
        };
        let mut poses: Vec<_> = mine.iter().map(|c| c.camera_pose()).collect();
        let mut ended = Vec::with_capacity(done.len());
        for &k in &done {
            ended.push(mine[k].take_frames());
            mine[k].begin_episode(None)?;
            poses.push(mine[k].camera_pose());
        }
        let frames = r.render(&poses)?;
        let size = frames.len() / poses.len();
        let frame = |j: usize| &frames[j * size..(j + 1) * size];
        for (k, c) in mine.iter_mut().enumerate() {
            if !done.contains(&k) {
                c.push_frame(frame(k));
            }
        }
        for (j, (&k, stack)) in done.iter().zip(ended).enumerate() {
            // the finished episode's final observation: its stack moved on by its last view
            finals[k] = Some(Observation::Pixels(super::env::stack_with(stack, frame(k))));
            mine[k].push_frame(frame(n + j));
        }
        Ok(results(&mine, out, finals))
    }
}

fn results(cores: &[MutexGuard<EnvCore>], out: Vec<(f64, bool, bool, Info)>, mut finals: Vec<Option<Observation>>) -> Vec<StepResult> {
    out.into_iter()
        .enumerate()
        .map(|(k, (reward, terminated, truncated, mut info))| {
            info.final_observation = finals[k].take();
            StepResult { observation: cores[k].observation(), reward, terminated, truncated, info }
        })
        .collect()
}

/// A vector of environments with auto-reset.
pub struct VecEnv {
    pub shared: Arc<Shared>,
    cores: Vec<Mutex<EnvCore>>,
    groups: Vec<Group>,
}

impl VecEnv {
    /// `n` instances on `threads` worker threads (for the camera, instances dealt out round-robin).
    pub fn new(shared: Arc<Shared>, n: usize, threads: usize) -> Result<Self> {
        let threads = threads.clamp(1, n.max(1));
        let cores: Vec<Mutex<EnvCore>> = (0..n).map(|i| Mutex::new(EnvCore::new(shared.clone(), i as u64))).collect();
        let mut groups: Vec<Group> = (0..threads).map(|t| Group { index: (t..n).step_by(threads).collect(), renderer: None }).collect();
        for g in &mut groups {
            if g.index.first().is_some_and(|&i| lock(&cores[i]).needs_pixels()) {
                // room for every instance's view plus the first view of each episode that restarts
                g.renderer = Some(Renderer::new(&shared.track, shared.render_config(2 * g.index.len() as u32))?);
            }
        }
        Ok(Self { shared, cores, groups })
    }

    pub fn len(&self) -> usize {
        self.cores.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cores.is_empty()
    }

    /// Resets every instance; instance i is seeded with `seed + i`.
    pub fn reset(&mut self, seed: u64) -> Result<Vec<(Observation, Info)>> {
        let cores = &self.cores;
        let results: Vec<Result<Vec<(Observation, Info)>>> = std::thread::scope(|scope| {
            let hs: Vec<_> = self.groups.iter_mut().map(|g| scope.spawn(move || g.reset(cores, seed))).collect();
            hs.into_iter().map(|h| h.join().expect("env worker panicked")).collect()
        });
        self.gather(results)
    }

    /// Steps every instance with its action (index order).
    pub fn step(&mut self, actions: &[[f64; 2]]) -> Result<Vec<StepResult>> {
        let n = self.cores.len();
        anyhow::ensure!(actions.len() == n, "expected {n} actions, got {}", actions.len());
        let cores = &self.cores;
        let next = AtomicUsize::new(0);
        let physics: Vec<Mutex<Option<PhysicsOut>>> = (0..n).map(|_| Mutex::new(None)).collect();
        let barrier = Barrier::new(self.groups.len());
        let results: Vec<Result<Vec<StepResult>>> = std::thread::scope(|scope| {
            let hs: Vec<_> = self
                .groups
                .iter_mut()
                .map(|g| {
                    let (next, physics, barrier) = (&next, &physics, &barrier);
                    scope.spawn(move || {
                        // a panic must still reach the barrier, or the other workers wait forever
                        let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| loop {
                            let i = next.fetch_add(1, Ordering::Relaxed);
                            if i >= n {
                                break;
                            }
                            let r = lock(&cores[i]).physics_step(actions[i]);
                            *physics[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                        }));
                        barrier.wait();
                        if let Err(panic) = stepped {
                            std::panic::resume_unwind(panic);
                        }
                        g.finish(cores, physics)
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().expect("env worker panicked")).collect()
        });
        self.gather(results)
    }

    fn gather<T>(&self, results: Vec<Result<Vec<T>>>) -> Result<Vec<T>> {
        let mut slots: Vec<Option<T>> = (0..self.cores.len()).map(|_| None).collect();
        for (g, r) in self.groups.iter().zip(results) {
            for (&i, v) in g.index.iter().zip(r?) {
                slots[i] = Some(v);
            }
        }
        Ok(slots.into_iter().map(|s| s.expect("every instance answered")).collect())
    }

    pub fn observation_space(&self) -> BoxSpace {
        self.shared.observation_space()
    }

    pub fn action_space(&self) -> BoxSpace {
        self.shared.action_space()
    }
}
