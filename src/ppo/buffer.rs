//! The rollout buffer: `n_steps × instances` samples of observation, action, log-probability,
//! value, reward and done, stored in step-major order (sample `t · instances + e`).

use super::learner::Minibatch;

/// A pixel as network input, in [0, 1].
#[inline]
pub fn pixel_to_f32(v: u8) -> f32 {
    v as f32 / 255.0
}

/// The rollout's observations as the environments gave them: pixels as bytes (for the paper's 3,072
/// stacked frames of 4x84x84, 87 MB instead of 347 MB as f32), state vectors as f32, or both
/// (pixels for the policy, the state for an asymmetric critic: a row is the pixels, then the state).
pub enum ObsRows {
    Pixels(Vec<u8>),
    State(Vec<f32>),
    PixelsAndState { pixels: Vec<u8>, state: Vec<f32>, state_dim: usize },
}

impl ObsRows {
    /// Rows `rows` as network input (pixels scaled by [`pixel_to_f32`]) into `out`, one row per
    /// thread task.
    pub fn gather(&self, rows: &[usize], dim: usize, out: &mut Vec<f32>) {
        use rayon::prelude::*;
        out.resize(rows.len() * dim, 0.0);
        let dst = out.par_chunks_mut(dim).zip(rows.par_iter());
        match self {
            ObsRows::Pixels(b) => dst.for_each(|(o, &i)| {
                o.iter_mut()
                    .zip(&b[i * dim..(i + 1) * dim])
                    .for_each(|(o, &v)| *o = pixel_to_f32(v))
            }),
            ObsRows::State(b) => {
                dst.for_each(|(o, &i)| o.copy_from_slice(&b[i * dim..(i + 1) * dim]))
            }
            ObsRows::PixelsAndState { pixels, state, state_dim } => {
                let (sd, pd) = (*state_dim, dim - *state_dim);
                dst.for_each(|(o, &i)| {
                    let (op, os) = o.split_at_mut(pd);
                    op.iter_mut()
                        .zip(&pixels[i * pd..(i + 1) * pd])
                        .for_each(|(o, &v)| *o = pixel_to_f32(v));
                    os.copy_from_slice(&state[i * sd..(i + 1) * sd]);
                })
            }
        }
    }
}

/// One rollout.
pub struct RolloutBuffer {
    /// Values per observation.
    pub obs_dim: usize,
    pub obs: ObsRows,
    pub actions: Vec<[f32; 2]>,
    pub logp: Vec<f32>,
    pub values: Vec<f32>,
    /// Rewards, with γ·V(final observation) added where an episode was truncated.
    pub rewards: Vec<f32>,
    /// 1 where the step ended an episode (terminated or truncated).
    pub dones: Vec<f32>,
    /// Environments stepped together (sample `t · instances + e`).
    pub instances: usize,
}

impl RolloutBuffer {
    /// A buffer of `len` samples of `pixels` pixels and `state` reals each (a row is the pixels,
    /// then the reals), from `instances` environments.
    pub fn new(pixels: usize, state: usize, len: usize, instances: usize) -> Self {
        let obs = match (pixels, state) {
            (p, 0) if p > 0 => ObsRows::Pixels(vec![0; len * p]),
            (0, s) => ObsRows::State(vec![0.0; len * s]),
            (p, s) => ObsRows::PixelsAndState {
                pixels: vec![0; len * p],
                state: vec![0.0; len * s],
                state_dim: s,
            },
        };
        let obs_dim = pixels + state;
        Self {
            obs_dim,
            obs,
            actions: vec![[0.0; 2]; len],
            logp: vec![0.0; len],
            values: vec![0.0; len],
            rewards: vec![0.0; len],
            dones: vec![0.0; len],
            instances,
        }
    }

    pub fn len(&self) -> usize {
        self.actions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Stores pixel observation `p` as row `i`.
    pub fn store_pixels(&mut self, i: usize, p: &[u8]) {
        let d = self.obs_dim;
        match &mut self.obs {
            ObsRows::Pixels(b) => b[i * d..(i + 1) * d].copy_from_slice(p),
            _ => unreachable!("a pixel observation in another kind of buffer"),
        }
    }

    /// Stores the pixels `p` and the critic's state `v` as row `i`.
    pub fn store_pixels_and_state(&mut self, i: usize, p: &[u8], v: &[f32]) {
        match &mut self.obs {
            ObsRows::PixelsAndState { pixels, state, state_dim } => {
                let pd = self.obs_dim - *state_dim;
                pixels[i * pd..(i + 1) * pd].copy_from_slice(p);
                state[i * *state_dim..(i + 1) * *state_dim].copy_from_slice(v);
            }
            _ => unreachable!("pixels and a state in another kind of buffer"),
        }
    }

    /// Stores state-vector observation `v` as row `i`.
    pub fn store_state(&mut self, i: usize, v: &[f32]) {
        let d = self.obs_dim;
        match &mut self.obs {
            ObsRows::State(b) => b[i * d..(i + 1) * d].copy_from_slice(v),
            _ => unreachable!("a state vector in another kind of buffer"),
        }
    }

    /// The minibatch of samples `rows`, with their advantages and returns; `obs` is filled with
    /// the rows' network input and borrowed by the result, as are the other gathered columns.
    /// With `follow` the observation rows go on with the observation that followed each sample in
    /// its environment, where the rollout holds it (not after the rollout's last step, nor across
    /// an episode's end).
    pub fn minibatch<'a>(
        &self,
        rows: &[usize],
        adv: &[f32],
        ret: &[f32],
        follow: bool,
        cols: &'a mut MinibatchColumns,
    ) -> Minibatch<'a> {
        cols.next_of.clear();
        cols.rows.clear();
        cols.rows.extend_from_slice(rows);
        if follow {
            let e = self.instances;
            for (j, &i) in rows.iter().enumerate() {
                if i + e < self.len() && self.dones[i] == 0.0 {
                    cols.next_of.push(j as u32);
                    cols.rows.push(i + e);
                }
            }
        }
        self.obs.gather(&cols.rows, self.obs_dim, &mut cols.obs);
        let pick = |v: &[f32]| rows.iter().map(|&i| v[i]).collect::<Vec<f32>>();
        cols.actions = rows.iter().map(|&i| self.actions[i]).collect();
        cols.logp = pick(&self.logp);
        cols.advantages = pick(adv);
        cols.returns = pick(ret);
        cols.values = pick(&self.values);
        Minibatch {
            obs: &cols.obs,
            n: rows.len(),
            actions: &cols.actions,
            old_logp: &cols.logp,
            advantages: &cols.advantages,
            returns: &cols.returns,
            old_values: &cols.values,
            next_of: &cols.next_of,
        }
    }
}

/// The gathered columns a [`Minibatch`] borrows (reused from one minibatch to the next).
#[derive(Default)]
pub struct MinibatchColumns {
    obs: Vec<f32>,
    actions: Vec<[f32; 2]>,
    logp: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    values: Vec<f32>,
    next_of: Vec<u32>,
    /// The rollout rows of the observations: the samples', then the ones that followed.
    rows: Vec<usize>,
}
