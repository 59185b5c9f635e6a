//! Generalised advantage estimation (Schulman et al. 2016), as in CleanRL's `ppo.py`.

/// Advantages and returns for a rollout stored step-major: index `t * n_envs + e`.
///
/// `dones[t*n+e]` is 1 when the episode ended *at* step t (terminated), so no bootstrap from
/// `values[t+1]`; `truncated` episodes bootstrap from the value of their final observation, which the
/// caller folds into `rewards` (r += γ·V(final obs)) before calling, as Stable-Baselines does.
/// `last_values` are V(s_T) of the observations after the last step.
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[f32],
    last_values: &[f32],
    n_envs: usize,
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let steps = rewards.len() / n_envs;
    let mut adv = vec![0f32; rewards.len()];
    let mut last = vec![0f32; n_envs];
    for t in (0..steps).rev() {
        for e in 0..n_envs {
            let i = t * n_envs + e;
            let next_value = if t + 1 == steps { last_values[e] } else { values[i + n_envs] };
            let not_done = 1.0 - dones[i];
            let delta = rewards[i] + gamma * next_value * not_done - values[i];
            last[e] = delta + gamma * lambda * not_done * last[e];
            adv[i] = last[e];
        }
    }
    let ret = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, ret)
}
