//! N instances stepped in parallel: one worker thread per core, each with its own renderer that
//! draws its instances' views in one batch. Auto-reset: when an episode ends, `info` keeps its final
//! observation and summary and the returned observation is the first of the next episode (the
//! Stable-Baselines convention, which the paper used).

use super::env::{EnvCore, Info, Observation, Shared, StepResult};
use super::observation::BoxSpace;
use crate::render::Renderer;
use anyhow::Result;
use std::sync::Arc;

struct Group {
    /// Indices of this group's instances in the VecEnv.
    index: Vec<usize>,
    cores: Vec<EnvCore>,
    renderer: Option<Renderer>,
}

impl Group {
    /// Renders the listed instances (all when `only` is None) and pushes their frames.
    fn render(&mut self, only: Option<&[usize]>) -> Result<()> {
        let Some(r) = self.renderer.as_mut() else { return Ok(()) };
        let which: Vec<usize> = match only {
            Some(o) => o.to_vec(),
            None => (0..self.cores.len()).collect(),
        };
        if which.is_empty() {
            return Ok(());
        }
        let poses: Vec<_> = which.iter().map(|&k| self.cores[k].camera_pose()).collect();
        let frames = r.render(&poses)?;
        let size = frames.len() / which.len();
        for (j, &k) in which.iter().enumerate() {
            self.cores[k].push_frame(&frames[j * size..(j + 1) * size]);
        }
        Ok(())
    }

    fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<(Observation, Info)>> {
        for (c, s) in self.cores.iter_mut().zip(seeds) {
            c.begin_episode(*s)?;
        }
        self.render(None)?;
        Ok(self
            .cores
            .iter()
            .map(|c| {
                let info = Info { sample: c.sim.sample(), progress_m: 0.0, action_penalty: 0.0, termination: None, episode: None, final_observation: None };
                (c.observation(), info)
            })
            .collect())
    }

    fn step(&mut self, actions: &[[f64; 2]]) -> Result<Vec<StepResult>> {
        let mut out = Vec::with_capacity(self.cores.len());
        for (c, a) in self.cores.iter_mut().zip(actions) {
            let (reward, terminated, truncated, info) = c.physics_step(*a)?;
            out.push((reward, terminated, truncated, info));
        }
        let done: Vec<usize> = out.iter().enumerate().filter(|(_, o)| o.1 || o.2).map(|(k, _)| k).collect();
        let n = self.cores.len();
        let mut finals: Vec<Option<Observation>> = vec![None; n];
        let Some(r) = self.renderer.as_mut() else {
            for &k in &done {
                finals[k] = Some(self.cores[k].observation());
                self.cores[k].begin_episode(None)?;
            }
            return Ok(Self::results(&self.cores, out, finals));
        };
        // one batch: every instance's view after the step (for a finished episode: its last view),
        // then the first view of each episode that starts now
        let mut poses: Vec<_> = self.cores.iter().map(|c| c.camera_pose()).collect();
        let mut ended = Vec::with_capacity(done.len());
        for &k in &done {
            ended.push(self.cores[k].take_frames());
            self.cores[k].begin_episode(None)?;
            poses.push(self.cores[k].camera_pose());
        }
        let frames = r.render(&poses)?;
        let size = frames.len() / poses.len();
        let frame = |j: usize| &frames[j * size..(j + 1) * size];
        for (k, c) in self.cores.iter_mut().enumerate() {
            if !done.contains(&k) {
                c.push_frame(frame(k));
            }
        }
        for (j, (&k, stack)) in done.iter().zip(ended).enumerate() {
            // the finished episode's final observation: its stack moved on by its last view
            finals[k] = Some(Observation::Pixels(super::env::stack_with(stack, frame(k))));
            self.cores[k].push_frame(frame(n + j));
        }
        Ok(Self::results(&self.cores, out, finals))
    }

    fn results(cores: &[EnvCore], out: Vec<(f64, bool, bool, Info)>, mut finals: Vec<Option<Observation>>) -> Vec<StepResult> {
        out.into_iter()
            .enumerate()
            .map(|(k, (reward, terminated, truncated, mut info))| {
                info.final_observation = finals[k].take();
                StepResult { observation: cores[k].observation(), reward, terminated, truncated, info }
            })
            .collect()
    }
}

/// A vector of environments with auto-reset.
pub struct VecEnv {
    pub shared: Arc<Shared>,
    groups: Vec<Group>,
    n: usize,
}

impl VecEnv {
    /// `n` instances on `threads` worker threads (instances dealt out round-robin).
    pub fn new(shared: Arc<Shared>, n: usize, threads: usize) -> Result<Self> {
        let threads = threads.clamp(1, n.max(1));
        let mut groups: Vec<Group> = (0..threads).map(|_| Group { index: Vec::new(), cores: Vec::new(), renderer: None }).collect();
        for i in 0..n {
            let g = &mut groups[i % threads];
            g.index.push(i);
            g.cores.push(EnvCore::new(shared.clone(), i as u64));
        }
        for g in &mut groups {
            if g.cores.first().is_some_and(|c| c.needs_pixels()) {
                // room for every instance's view plus the first view of each episode that restarts
                g.renderer = Some(Renderer::new(&shared.track, shared.render_config(2 * g.cores.len() as u32))?);
            }
        }
        Ok(Self { shared, groups, n })
    }

    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Resets every instance; instance i is seeded with `seed + i`.
    pub fn reset(&mut self, seed: u64) -> Result<Vec<(Observation, Info)>> {
        let results: Vec<Result<Vec<(Observation, Info)>>> = std::thread::scope(|scope| {
            let hs: Vec<_> = self
                .groups
                .iter_mut()
                .map(|g| {
                    let seeds: Vec<Option<u64>> = g.index.iter().map(|&i| Some(seed + i as u64)).collect();
                    scope.spawn(move || g.reset(&seeds))
                })
                .collect();
            hs.into_iter().map(|h| h.join().expect("env worker panicked")).collect()
        });
        self.gather(results)
    }

    /// Steps every instance with its action (index order).
    pub fn step(&mut self, actions: &[[f64; 2]]) -> Result<Vec<StepResult>> {
        anyhow::ensure!(actions.len() == self.n, "expected {} actions, got {}", self.n, actions.len());
        let results: Vec<Result<Vec<StepResult>>> = std::thread::scope(|scope| {
            let hs: Vec<_> = self
                .groups
                .iter_mut()
                .map(|g| {
                    let acts: Vec<[f64; 2]> = g.index.iter().map(|&i| actions[i]).collect();
                    scope.spawn(move || g.step(&acts))
                })
                .collect();
            hs.into_iter().map(|h| h.join().expect("env worker panicked")).collect()
        });
        self.gather(results)
    }

    fn gather<T>(&self, results: Vec<Result<Vec<T>>>) -> Result<Vec<T>> {
        let mut slots: Vec<Option<T>> = (0..self.n).map(|_| None).collect();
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
