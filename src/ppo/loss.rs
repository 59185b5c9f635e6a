//! The PPO loss on one minibatch: the clipped surrogate, the clipped value loss and the entropy
//! bonus (Schulman et al. 2017, eq. 7 and 9; CleanRL's `ppo_continuous_action.py`), and
//! optionally a temporal smoothness term on the policy's mean (CAPS: Mysore et al. 2021,
//! "Regularizing Action Policies for Smooth Control with Reinforcement Learning", L_T), and a
//! bounds loss on the mean (rl_games' PPO).

use super::PpoConfig;
use super::learner::{Minibatch, UpdateStats};
use burn::tensor::{Device, Tensor, TensorData};

/// ln(2π).
pub const LOG_2PI: f32 = 1.837_877_1;

/// The PPO losses on one minibatch (CleanRL `ppo_continuous_action.py`):
/// ratio = exp(log π(a|s) − log π_old(a|s)); L_pg = mean(max(−A·ratio, −A·clip(ratio, 1±ε)));
/// L_v = ½·mean(max((V − R)², (V_old + clip(V − V_old, ±ε_v) − R)²)) (unclipped when ε_v = 0);
/// loss = L_pg − c_ent·H + c_v·L_v + c_s·L_s + c_b·L_b, where L_s = mean_j ‖μ(s′_j) − μ(s_j)‖²
/// over the minibatch's pairs of a sample s_j and the observation s′_j that followed it
/// (`mb.next_of`; none unless `smoothness_coef` > 0) and L_b = mean_i Σ_k max(|μ_ik| − b, 0)²
/// with b = `mean_bound` (computed only when `mean_bound_coef` > 0). `mean` and `value` hold a
/// row per observation row of the minibatch ([`Minibatch::rows`]). Returns the loss tensor and
/// the diagnostics.
pub fn ppo_loss(
    mean: Tensor<2>,
    log_std: Tensor<1>,
    value: Tensor<2>,
    mb: &Minibatch,
    cfg: &PpoConfig,
    device: &Device,
) -> (Tensor<1>, UpdateStats) {
    let b = mb.n;
    let rows = mb.rows();
    let (mean, smoothness) = if rows > b {
        let (m, all) = (rows - b, mean);
        let mean = all.clone().slice([0..b, 0..2]);
        // the sample each following observation came after, as a selection matrix [m, b]
        let mut sel = vec![0f32; m * b];
        for (j, &i) in mb.next_of.iter().enumerate() {
            sel[j * b + i as usize] = 1.0;
        }
        let sel = Tensor::<2>::from_data(TensorData::new(sel, [m, b]), device);
        let before = sel.matmul(mean.clone());
        let d = all.slice([b..rows, 0..2]) - before;
        (mean, Some(d.square().sum_dim(1).mean()))
    } else {
        (mean, None)
    };
    let bounds = (cfg.mean_bound_coef > 0.0).then(|| {
        let over = mean.clone().abs().sub_scalar(cfg.mean_bound as f32).clamp_min(0.0);
        over.square().sum_dim(1).mean()
    });
    let value = if rows > b { value.slice([0..b, 0..1]) } else { value };
    let t1 = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [b]), device);
    let actions: Vec<f32> = mb.actions.iter().flat_map(|a| [a[0], a[1]]).collect();
    let actions = Tensor::<2>::from_data(TensorData::new(actions, [b, 2]), device);
    let mut adv: Vec<f32> = mb.advantages.to_vec();
    if cfg.normalize_advantages && b > 1 {
        let m = adv.iter().map(|&x| x as f64).sum::<f64>() / b as f64;
        let sd = (adv.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / (b - 1) as f64).sqrt();
        for a in &mut adv {
            *a = ((*a as f64 - m) / (sd + 1e-8)) as f32;
        }
    }
    let adv = t1(&adv);
    let ls2: Tensor<2> = log_std.clone().unsqueeze::<2>();
    let z = (actions - mean) / ls2.clone().exp();
    let logp: Tensor<1> =
        (z.square().mul_scalar(-0.5) - ls2 - 0.5 * LOG_2PI).sum_dim(1).reshape([b]);
    let log_ratio = logp - t1(mb.old_logp);
    let ratio = log_ratio.clone().exp();
    let eps = cfg.clip_range as f32;
    let pg1 = adv.clone().neg() * ratio.clone();
    let pg2 = adv.neg() * ratio.clone().clamp(1.0 - eps, 1.0 + eps);
    let pg_loss = pg1.max_pair(pg2).mean();
    let value: Tensor<1> = value.reshape([b]);
    let ret = t1(mb.returns);
    let v_loss = if cfg.vf_clip_range > 0.0 {
        let old = t1(mb.old_values);
        let c = cfg.vf_clip_range as f32;
        let clipped = old.clone() + (value.clone() - old).clamp(-c, c);
        (value - ret.clone()).square().max_pair((clipped - ret).square()).mean().mul_scalar(0.5)
    } else {
        (value - ret).square().mean().mul_scalar(0.5)
    };
    let entropy = log_std.add_scalar(0.5 * (1.0 + LOG_2PI)).sum();
    let lr = log_ratio.detach();
    let r = ratio.detach();
    let approx_kl = (lr.clone().exp().sub_scalar(1.0) - lr).mean().into_scalar::<f32>() as f64;
    let rv: Vec<f32> = r.into_data().try_into_vec::<f32>().unwrap_or_default();
    let clip_frac = rv.iter().filter(|x| (*x - 1.0).abs() > eps).count() as f64 / b as f64;
    let smoothness_loss =
        smoothness.as_ref().map_or(0.0, |s| s.clone().into_scalar::<f32>() as f64);
    let stats = UpdateStats {
        policy_loss: pg_loss.clone().into_scalar::<f32>() as f64,
        value_loss: v_loss.clone().into_scalar::<f32>() as f64,
        entropy: entropy.clone().into_scalar::<f32>() as f64,
        approx_kl,
        clip_frac,
        smoothness_loss,
    };
    let loss =
        pg_loss - entropy.mul_scalar(cfg.ent_coef as f32) + v_loss.mul_scalar(cfg.vf_coef as f32);
    let loss = match smoothness {
        Some(s) => loss + s.mul_scalar(cfg.smoothness_coef as f32),
        None => loss,
    };
    let loss = match bounds {
        Some(l) => loss + l.mul_scalar(cfg.mean_bound_coef as f32),
        None => loss,
    };
    (loss, stats)
}
