//! The burn learner: the clipped losses against hand-computed values, a checkpoint round trip, and
//! PPO solving a small continuous-control task within a test's time.

use burn::tensor::{Tensor, TensorData};
use chacha20::ChaCha8Rng;
use griplimit::config::Validate;
use griplimit::ppo::gae::gae;
use griplimit::ppo::model::{BurnLearner, MlpPolicy, gaussian_logp, ppo_loss};
use griplimit::ppo::{BackendKind, LrAfterFirstLap, PpoConfig};
use griplimit::ppo::{Learner, Minibatch};
use griplimit::train::RunFile;
use rand::SeedableRng;
use std::path::Path;

/// The text of `configs/train/paper.toml`.
fn paper_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/train/paper.toml"))
        .unwrap()
}

fn cfg() -> PpoConfig {
    let text = paper_text();
    RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap().ppo
}

fn clipped_losses_match_hand_computed_values(bk: BackendKind) {
    let mut c = cfg();
    c.normalize_advantages = false;
    let dev = bk.device().unwrap();
    // two samples; mean 0, log_std 0 (σ = 1), values given
    let mean = Tensor::<2>::from_data(TensorData::new(vec![0.0f32, 0.0, 0.0, 0.0], [2, 2]), &dev);
    let log_std = Tensor::<1>::from_data(TensorData::new(vec![0.0f32, 0.0], [2]), &dev);
    let value = Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0.0], [2, 1]), &dev);
    let actions = [[0.5f32, 0.0], [0.0, 0.0]];
    // new log-probs: −0.125 − ln 2π and −ln 2π; old ones chosen so the ratios are e^0.5 and e^−0.1
    let lp0 = -0.125 - 1.837_877_1f32;
    let lp1 = -1.837_877_1f32;
    let old = [lp0 - 0.5, lp1 + 0.1];
    let adv = [1.0f32, -2.0];
    let ret = [0.0f32, 1.0];
    let old_v = [0.5f32, 0.5];
    let mb = Minibatch {
        obs: &[],
        n: 2,
        actions: &actions,
        old_logp: &old,
        advantages: &adv,
        returns: &ret,
        old_values: &old_v,
        next_of: &[],
    };
    let (loss, st) = ppo_loss(mean, log_std, value, &mb, &c, &dev);
    // policy: sample 0 ratio 1.6487 clipped to 1.2 (A > 0): max(−1.6487, −1.2) = −1.2
    //         sample 1 ratio 0.9048 (inside): max(1.8097, 1.8097) = 1.8097 → mean 0.30484
    let r1 = (-0.1f64).exp();
    let pg = 0.5 * (-1.2 + 2.0 * r1);
    assert!((st.policy_loss - pg).abs() < 1e-5, "pg {} vs {pg}", st.policy_loss);
    // value: sample 0 V = 1 (clipped to 0.7): max(1, 0.49) = 1; sample 1 V = 0 (clipped 0.3): max(1, 0.49) = 1
    assert!((st.value_loss - 0.5).abs() < 1e-6, "v {}", st.value_loss);
    // entropy of a unit Gaussian in 2-D: 2·(0.5 + 0.5·ln 2π)
    let h = 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln());
    assert!((st.entropy - h).abs() < 1e-5);
    let total = pg - 0.01 * h + 0.5 * 0.5;
    assert!((loss.into_scalar::<f32>() as f64 - total).abs() < 1e-5);
    // clip fraction: one of two ratios is outside 1 ± 0.2
    assert!((st.clip_frac - 0.5).abs() < 1e-12);
    // approx KL = mean((r − 1) − ln r)
    let kl = 0.5 * ((0.5f64.exp() - 1.0 - 0.5) + (r1 - 1.0 + 0.1));
    assert!((st.approx_kl - kl).abs() < 1e-5);
    // the CPU log-probability the rollout uses agrees
    assert!((gaussian_logp([0.5, 0.0], [0.0, 0.0], [0.0, 0.0]) - lp0).abs() < 1e-6);
}

fn checkpoint_round_trip_gives_the_same_actions(bk: BackendKind) {
    let c = cfg();
    let mut a = BurnLearner::new(&c, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap();
    let obs: Vec<f32> = (0..15).map(|i| (i as f32 * 0.37).sin()).collect();
    // train a little so the state is not the initial one
    let acts = vec![[0.3f32, -0.2]; 3];
    let mb = Minibatch {
        obs: &obs,
        n: 3,
        actions: &acts,
        old_logp: &[-2.0; 3],
        advantages: &[1.0, -1.0, 0.5],
        returns: &[1.0, 0.0, 0.5],
        old_values: &[0.0; 3],
        next_of: &[],
    };
    a.update(&mb, 1e-3);
    let dir =
        std::env::temp_dir().join(format!("griplimit-ck-{}-{}", bk.name(), std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    a.save(&dir).unwrap();
    let mut c2 = c.clone();
    c2.seed = 99; // a differently initialised network
    let mut b = BurnLearner::new(&c2, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap();
    let rng = |seed| ChaCha8Rng::seed_from_u64(seed);
    assert_ne!(
        a.act(&obs, 3, &mut rng(1), true).actions,
        b.act(&obs, 3, &mut rng(1), true).actions
    );
    b.load(&dir).unwrap();
    // flex gives the same bits; libtorch's CPU kernels (MKL) pick their vector path by the memory
    // alignment of the tensors, so a loaded network may differ from the saved one in the last bit
    let same = |p: &[[f32; 2]], q: &[[f32; 2]]| {
        let tol = if bk == BackendKind::Flex { 0.0 } else { 1e-6 };
        p.len() == q.len()
            && p.iter().flatten().zip(q.iter().flatten()).all(|(u, v)| (u - v).abs() <= tol)
    };
    let (x, y) = (a.act(&obs, 3, &mut rng(1), false), b.act(&obs, 3, &mut rng(1), false));
    assert!(same(&x.actions, &y.actions), "{:?} vs {:?}", x.actions, y.actions);
    let vals = |v: &[f32]| v.iter().map(|&u| [u, 0.0]).collect::<Vec<_>>();
    assert!(same(&vals(&x.values), &vals(&y.values)), "{:?} vs {:?}", x.values, y.values);
    // and the optimiser state came along: one more identical step gives identical networks
    a.update(&mb, 1e-3);
    b.update(&mb, 1e-3);
    let (x, y) = (a.act(&obs, 3, &mut rng(2), true), b.act(&obs, 3, &mut rng(2), true));
    assert!(same(&x.actions, &y.actions), "{:?} vs {:?}", x.actions, y.actions);
    // a missing checkpoint is an error naming the file
    let e = b.load(&dir.join("nothing")).unwrap_err().to_string();
    assert!(e.contains("model.bpk"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A point mass on a line: x' = x + 0.1·clip(a₀); reward −|x|; 40 steps from x₀ ∈ [−1, 1].
struct PointMass {
    x: Vec<f32>,
    t: Vec<u32>,
}

fn ppo_solves_a_small_continuous_control_task(bk: BackendKind) {
    let mut c = cfg();
    c.lr_start = 3e-3;
    c.lr_end = 3e-3;
    c.ent_coef = 0.0;
    c.minibatch_size = 256;
    let n_envs = 16;
    let n_steps = 64;
    let mut learner =
        BurnLearner::new(&c, bk, 2, |d| MlpPolicy::new(2, &[32, 32], -0.5, d)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    use rand::RngExt;
    let mut env = PointMass {
        x: (0..n_envs).map(|_| rng.random_range(-1.0..1.0)).collect(),
        t: vec![0; n_envs],
    };
    let obs_of = |e: &PointMass| -> Vec<f32> {
        e.x.iter().zip(&e.t).flat_map(|(&x, &t)| [x, t as f32 / 40.0]).collect()
    };
    let eval = |l: &mut BurnLearner<MlpPolicy>| {
        // mean |x| over the second half of deterministic episodes from ±1
        let mut total = 0.0;
        for x0 in [-1.0f32, -0.5, 0.5, 1.0] {
            let mut x = x0;
            let mut r = ChaCha8Rng::seed_from_u64(0);
            for t in 0..40 {
                let a = l.act(&[x, t as f32 / 40.0], 1, &mut r, true).actions[0][0];
                x += 0.1 * a.clamp(-1.0, 1.0);
                if t >= 20 {
                    total += x.abs();
                }
            }
        }
        total / 80.0
    };
    let before = eval(&mut learner);
    for _update in 0..40 {
        let (mut b_obs, mut b_act, mut b_logp, mut b_val, mut b_rew, mut b_done) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n_steps {
            let o = obs_of(&env);
            let a = learner.act(&o, n_envs, &mut rng, false);
            b_obs.extend_from_slice(&o);
            for e in 0..n_envs {
                env.x[e] += 0.1 * a.actions[e][0].clamp(-1.0, 1.0);
                env.t[e] += 1;
                b_rew.push(-env.x[e].abs());
                let done = env.t[e] >= 40;
                b_done.push(if done { 1.0 } else { 0.0 });
                if done {
                    env.x[e] = rng.random_range(-1.0..1.0);
                    env.t[e] = 0;
                }
            }
            b_act.extend(a.actions);
            b_logp.extend(a.logp);
            b_val.extend(a.values);
        }
        let last = learner.act(&obs_of(&env), n_envs, &mut rng, true).values;
        let (adv, ret) = gae(&b_rew, &b_val, &b_done, &last, n_envs, 0.99, 0.95);
        let batch = n_envs * n_steps;
        let mut idx: Vec<usize> = (0..batch).collect();
        for _ in 0..4 {
            use rand::seq::SliceRandom;
            idx.shuffle(&mut rng);
            for chunk in idx.chunks(c.minibatch_size) {
                let obs: Vec<f32> =
                    chunk.iter().flat_map(|&i| [b_obs[2 * i], b_obs[2 * i + 1]]).collect();
                let pick = |v: &[f32]| chunk.iter().map(|&i| v[i]).collect::<Vec<f32>>();
                let acts: Vec<[f32; 2]> = chunk.iter().map(|&i| b_act[i]).collect();
                let mb = Minibatch {
                    obs: &obs,
                    n: chunk.len(),
                    actions: &acts,
                    old_logp: &pick(&b_logp),
                    advantages: &pick(&adv),
                    returns: &pick(&ret),
                    old_values: &pick(&b_val),
                    next_of: &[],
                };
                learner.update(&mb, c.lr_start);
            }
        }
    }
    let after = eval(&mut learner);
    assert!(
        after < 0.1 && after < 0.3 * before,
        "mean |x| in the second half: before {before}, after {after}"
    );
}

fn the_paper_cnn_maps_stacked_frames_to_two_means_and_a_value(bk: BackendKind) {
    use griplimit::ppo::model::{CnnPolicy, PolicyNet};
    let c = cfg();
    let mut l = BurnLearner::new(&c, bk, 4 * 84 * 84, |d| {
        CnnPolicy::new(4, 84, 84, 0.0, bk.prefers_space_to_depth(), d)
    })
    .unwrap();
    let obs: Vec<f32> = (0..2 * 4 * 84 * 84).map(|i| ((i * 7919) % 255) as f32 / 255.0).collect();
    let mut r = ChaCha8Rng::seed_from_u64(0);
    let a = l.act(&obs, 2, &mut r, true);
    assert_eq!(a.actions.len(), 2);
    assert_eq!(a.values.len(), 2);
    // deterministic and different for different frames
    let b = l.act(&obs, 2, &mut r, true);
    assert_eq!(a.actions, b.actions);
    assert_ne!(a.values[0], a.values[1]);
    // one update runs and changes the policy
    let mb = one_step_on(&obs);
    l.update(&mb, 1e-3);
    assert_ne!(l.act(&obs, 2, &mut r, true).actions, a.actions);
    let _ = l.model.log_std();
}

fn the_asymmetric_critic_reads_only_the_state_and_the_policy_only_the_pixels(bk: BackendKind) {
    use griplimit::ppo::model::{CnnPolicy, CnnStateCritic};
    let c = cfg();
    let (px, sd) = (4 * 84 * 84, 28);
    let mut l = BurnLearner::new(&c, bk, px + sd, |d| {
        let cnn = CnnPolicy::new(4, 84, 84, 0.0, bk.prefers_space_to_depth(), d);
        CnnStateCritic::new(cnn, sd, &[64, 64], d)
    })
    .unwrap();
    let row = |pix: f32, st: f32| -> Vec<f32> {
        (0..px)
            .map(|i| ((i * 7919) % 255) as f32 / 255.0 * pix)
            .chain((0..sd).map(|i| (i as f32 * 0.1 - 1.0) * st))
            .collect()
    };
    let mut r = ChaCha8Rng::seed_from_u64(0);
    let base = l.act(&row(1.0, 1.0), 1, &mut r, true);
    let other_state = l.act(&row(1.0, -2.0), 1, &mut r, true);
    let other_pixels = l.act(&row(0.3, 1.0), 1, &mut r, true);
    assert_eq!(base.actions, other_state.actions, "the policy must not see the state");
    assert_ne!(base.values, other_state.values);
    assert_eq!(base.values, other_pixels.values, "the critic reads only the state");
    assert_ne!(base.actions, other_pixels.actions);
    // a value-only update (zero advantages) moves the value and leaves the policy's mean alone
    let obs = row(1.0, 1.0);
    let acts = vec![base.actions[0]];
    let mb = Minibatch {
        obs: &obs,
        n: 1,
        actions: &acts,
        old_logp: &base.logp,
        advantages: &[0.0],
        returns: &[5.0],
        old_values: &base.values,
        next_of: &[],
    };
    l.update(&mb, 1e-3);
    let after = l.act(&obs, 1, &mut r, true);
    assert_ne!(after.values, base.values);
    assert_eq!(after.actions, base.actions, "the value loss reached the policy's CNN");
}

/// One update's minibatch on two observations `obs`: the action (0.5, −0.5) in both, advantages
/// +1 and −1, returns 1 and 0 against values of 0, so a step moves the policy and the value.
fn one_step_on(obs: &[f32]) -> Minibatch<'_> {
    Minibatch {
        obs,
        n: 2,
        actions: &[[0.5, -0.5], [0.5, -0.5]],
        old_logp: &[-2.0, -2.0],
        advantages: &[1.0, -1.0],
        returns: &[1.0, 0.0],
        old_values: &[0.0, 0.0],
        next_of: &[],
    }
}

/// Two samples with their old log-probabilities, advantages, returns and values, for the tests of
/// the loss's extra terms (which leave the clipped losses of these samples alone).
fn two_samples() -> Minibatch<'static> {
    Minibatch {
        obs: &[],
        n: 2,
        actions: &[[0.1, 0.0], [0.0, 0.2]],
        old_logp: &[-2.0, -2.0],
        advantages: &[1.0, -1.0],
        returns: &[0.0, 1.0],
        old_values: &[0.5, 0.5],
        next_of: &[],
    }
}

/// The smoothness term (CAPS's temporal one): the mean squared change of the mean action from a
/// sample to the observation after it, weighted into the loss; training on it alone brings the
/// means of consecutive observations together, and without it they do not move.
fn the_smoothness_term_is_the_mean_squared_change_of_the_mean_and_smooths_the_policy(
    bk: BackendKind,
) {
    let mut c = cfg();
    c.smoothness_coef = 2.0;
    let dev = bk.device().unwrap();
    let t2 =
        |v: Vec<f32>, r: usize, k: usize| Tensor::<2>::from_data(TensorData::new(v, [r, k]), &dev);
    let log_std = || Tensor::<1>::from_data(TensorData::new(vec![0.0f32, 0.0], [2]), &dev);
    let base = two_samples();
    let (l0, s0) = ppo_loss(
        t2(vec![0.0, 0.0, 0.2, -0.1], 2, 2),
        log_std(),
        t2(vec![1.0, 0.0], 2, 1),
        &base,
        &c,
        &dev,
    );
    // one more row: the observation after sample 1, whose mean is (0.5, 0.3)
    let with = Minibatch { next_of: &[1], ..base };
    let (l1, s1) = ppo_loss(
        t2(vec![0.0, 0.0, 0.2, -0.1, 0.5, 0.3], 3, 2),
        log_std(),
        t2(vec![1.0, 0.0, 9.0], 3, 1),
        &with,
        &c,
        &dev,
    );
    // (0.5 − 0.2)² + (0.3 + 0.1)² = 0.25, weighted by 2; the other terms are the samples' alone
    assert_eq!(s0.smoothness_loss, 0.0);
    assert!((s1.smoothness_loss - 0.25).abs() < 1e-6, "{}", s1.smoothness_loss);
    assert_eq!((s1.policy_loss, s1.value_loss), (s0.policy_loss, s0.value_loss));
    let (l0, l1) = (l0.into_scalar::<f32>() as f64, l1.into_scalar::<f32>() as f64);
    assert!((l1 - l0 - 0.5).abs() < 1e-5, "{l1} − {l0}");

    // training: 8 samples and the 8 observations after them; zero advantages, so only the
    // smoothness term moves the policy's mean
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let obs: Vec<f32> =
        (0..16 * 5).map(|_| rand::RngExt::random_range(&mut rng, -1.0..1.0)).collect();
    let next_of: Vec<u32> = (0..8).collect();
    let acts = vec![[0.0f32, 0.0]; 8];
    let mb = Minibatch {
        obs: &obs,
        n: 8,
        actions: &acts,
        old_logp: &[-2.0; 8],
        advantages: &[0.0; 8],
        returns: &[0.0; 8],
        old_values: &[0.0; 8],
        next_of: &next_of,
    };
    let gap = |l: &mut BurnLearner<MlpPolicy>| {
        let m = l.act(&obs, 16, &mut ChaCha8Rng::seed_from_u64(0), true).actions;
        (0..8).map(|i| (0..2).map(|k| (m[i + 8][k] - m[i][k]).powi(2)).sum::<f32>()).sum::<f32>()
            / 8.0
    };
    for coef in [1.0, 0.0] {
        let mut c = cfg();
        c.smoothness_coef = coef;
        let mut l = BurnLearner::new(&c, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap();
        let before = l.act(&obs, 16, &mut ChaCha8Rng::seed_from_u64(0), true).actions;
        let g0 = gap(&mut l);
        for _ in 0..60 {
            l.update(&mb, 3e-3);
        }
        let g1 = gap(&mut l);
        if coef > 0.0 {
            assert!(g1 < 0.5 * g0, "gap {g0} -> {g1}");
        } else {
            let after = l.act(&obs, 16, &mut ChaCha8Rng::seed_from_u64(0), true).actions;
            assert_eq!(before, after, "without the term nothing moves the mean");
        }
    }
}

fn the_bounds_loss_penalises_only_the_mean_beyond_the_bound_and_pulls_it_in(bk: BackendKind) {
    let dev = bk.device().unwrap();
    let t2 =
        |v: Vec<f32>, r: usize, k: usize| Tensor::<2>::from_data(TensorData::new(v, [r, k]), &dev);
    let log_std = || Tensor::<1>::from_data(TensorData::new(vec![0.0f32, 0.0], [2]), &dev);
    let mb = two_samples();
    let loss = |coef: f64, mean: Vec<f32>| {
        let mut c = cfg();
        c.mean_bound_coef = coef;
        let (l, s) = ppo_loss(t2(mean, 2, 2), log_std(), t2(vec![1.0, 0.0], 2, 1), &mb, &c, &dev);
        (l.into_scalar::<f32>() as f64, s)
    };
    // means (1.5, -0.5) and (0.0, -2.0) against b = 1.1: beyond it by 0.4 and 0.9, so
    // L_b = (0.16 + 0.81) / 2 = 0.485, weighted by 2; the other terms are unchanged
    let m = vec![1.5f32, -0.5, 0.0, -2.0];
    let ((l0, s0), (l1, s1)) = (loss(0.0, m.clone()), loss(2.0, m));
    assert!((l1 - l0 - 2.0 * 0.485).abs() < 1e-5, "{l1} − {l0}");
    assert_eq!((s1.policy_loss, s1.value_loss), (s0.policy_loss, s0.value_loss));
    // inside the bound the term is 0
    let inside = vec![1.05f32, -1.0, 0.3, 0.0];
    assert_eq!(loss(2.0, inside.clone()).0, loss(0.0, inside).0);

    // training that pushes the mean towards (2, -2) (every sample that action, advantage 1):
    // without the term it runs past the bound, with it it is held near it
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let obs: Vec<f32> =
        (0..8 * 5).map(|_| rand::RngExt::random_range(&mut rng, -1.0..1.0)).collect();
    let acts = vec![[2.0f32, -2.0]; 8];
    let mb = Minibatch {
        obs: &obs,
        n: 8,
        actions: &acts,
        old_logp: &[-2.0; 8],
        advantages: &[1.0; 8],
        returns: &[0.0; 8],
        old_values: &[0.0; 8],
        next_of: &[],
    };
    let beyond = |coef: f64| {
        let mut c = cfg();
        (c.mean_bound_coef, c.normalize_advantages) = (coef, false);
        let mut l = BurnLearner::new(&c, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap();
        for _ in 0..100 {
            l.update(&mb, 3e-2);
        }
        let m = l.act(&obs, 8, &mut ChaCha8Rng::seed_from_u64(0), true).actions;
        m.iter().flat_map(|a| a.iter()).map(|x| (x.abs() - 1.1).max(0.0).powi(2)).sum::<f32>() / 8.0
    };
    let (free, held) = (beyond(0.0), beyond(10.0));
    assert!(free > 0.1 && held < 0.25 * free, "beyond the bound: {free} free, {held} held");
}

/// The minibatch's following observations: the same instance's next step, not across an episode's
/// end nor past the rollout.
#[test]
fn a_minibatch_takes_the_observation_after_each_sample_within_its_episode() {
    use griplimit::ppo::buffer::{MinibatchColumns, RolloutBuffer};
    // 3 steps of 2 instances (sample t·2 + e), a 1-value state; instance 0's episode ends at step 1
    let mut buf = RolloutBuffer::new(0, 1, 6, 2);
    for i in 0..6 {
        buf.store_state(i, &[i as f32]);
    }
    buf.dones[2] = 1.0;
    let (adv, ret) = ([0.0f32; 6], [0.0f32; 6]);
    let mut cols = MinibatchColumns::default();
    let rows = [4, 0, 2, 3, 1, 5];
    let mb = buf.minibatch(&rows, &adv, &ret, true, &mut cols);
    // 4 and 5 are the last step, 2 ended its episode
    assert_eq!(mb.next_of, &[1, 3, 4]);
    assert_eq!(mb.obs, &[4.0, 0.0, 2.0, 3.0, 1.0, 5.0, 2.0, 5.0, 3.0]);
    assert_eq!(mb.rows(), 9);
    let mb = buf.minibatch(&rows, &adv, &ret, false, &mut cols);
    assert_eq!((mb.rows(), mb.obs.len()), (6, 6));
}

/// While the policy is frozen (`ppo.critic_warmup_steps`) an update with advantages that would
/// move it trains the critic alone: the means and the log-std stay bit for bit, the values move;
/// unfrozen, the same update moves the policy. On the state MLPs, the asymmetric critic and the
/// shared CNN (whose value head alone learns).
fn a_frozen_policy_leaves_the_policy_and_trains_the_critic(bk: BackendKind) {
    use griplimit::ppo::model::{CnnPolicy, CnnStateCritic};
    let c = cfg();
    let (px, sd) = (4 * 84 * 84, 6);
    let frames = |n: usize, extra: usize| -> Vec<f32> {
        (0..n)
            .flat_map(|k| {
                (0..px)
                    .map(move |i| ((i * 7919 + k * 31) % 255) as f32 / 255.0)
                    .chain((0..extra).map(move |i| (i as f32 * 0.3 - 0.5) * (k as f32 + 1.0)))
            })
            .collect()
    };
    fn check<M: griplimit::ppo::model::PolicyNet>(mut l: BurnLearner<M>, obs: &[f32], what: &str) {
        let mut r = ChaCha8Rng::seed_from_u64(0);
        let before = l.act(obs, 2, &mut r, true);
        let acts = vec![[0.5f32, -0.5]; 2];
        let mb = Minibatch {
            obs,
            n: 2,
            actions: &acts,
            old_logp: &[-2.0, -2.0],
            advantages: &[1.0, -1.0],
            returns: &[3.0, -2.0],
            old_values: &before.values,
            next_of: &[],
        };
        l.set_policy_frozen(true);
        l.update(&mb, 1e-3);
        let frozen = l.act(obs, 2, &mut r, true);
        assert_eq!(frozen.actions, before.actions, "{what}: the frozen policy's mean moved");
        assert_eq!(frozen.log_std, before.log_std, "{what}: the frozen log-std moved");
        assert_ne!(frozen.values, before.values, "{what}: the critic did not learn");
        l.set_policy_frozen(false);
        l.update(&mb, 1e-3);
        let after = l.act(obs, 2, &mut r, true);
        assert_ne!(after.actions, frozen.actions, "{what}: the policy did not learn once unfrozen");
        assert_ne!(
            after.log_std, frozen.log_std,
            "{what}: the log-std did not learn once unfrozen"
        );
    }
    let state: Vec<f32> = (0..10).map(|i| (i as f32 * 0.37).sin()).collect();
    check(
        BurnLearner::new(&c, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap(),
        &state,
        "mlp",
    );
    let s2d = bk.prefers_space_to_depth();
    let asym = BurnLearner::new(&c, bk, px + sd, |d| {
        CnnStateCritic::new(CnnPolicy::new(4, 84, 84, 0.0, s2d, d), sd, &[16], d)
    })
    .unwrap();
    check(asym, &frames(2, sd), "asymmetric critic");
    let shared = BurnLearner::new(&c, bk, px, |d| CnnPolicy::new(4, 84, 84, 0.0, s2d, d)).unwrap();
    check(shared, &frames(2, 0), "shared critic");
}

/// `train --init-from` a pixel network with its critic on the CNN (an imitation run's) into a run
/// with the asymmetric critic: the policy comes along (the same means for the same frames), the
/// critic keeps its own initialisation; a network of neither kind is an error naming the file.
fn the_asymmetric_critic_takes_the_policy_of_a_shared_critic_network(bk: BackendKind) {
    use griplimit::ppo::model::{CnnPolicy, CnnStateCritic};
    let c = cfg();
    let (px, sd) = (4 * 84 * 84, 6);
    let s2d = bk.prefers_space_to_depth();
    let mut shared =
        BurnLearner::new(&c, bk, px, |d| CnnPolicy::new(4, 84, 84, -1.0, s2d, d)).unwrap();
    let obs: Vec<f32> = (0..2 * px).map(|i| ((i * 7919) % 255) as f32 / 255.0).collect();
    let mb = one_step_on(&obs);
    shared.update(&mb, 1e-3);
    let dir = std::env::temp_dir().join(format!(
        "griplimit-init-asym-{}-{}",
        bk.name(),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    shared.save(&dir).unwrap();
    let mut c2 = c.clone();
    c2.seed = 5;
    let new_asym = || {
        BurnLearner::new(&c2, bk, px + sd, |d| {
            CnnStateCritic::new(CnnPolicy::new(4, 84, 84, 0.0, s2d, d), sd, &[16], d)
        })
        .unwrap()
    };
    let mut asym = new_asym();
    let with_state: Vec<f32> = obs
        .chunks(px)
        .flat_map(|f| f.iter().copied().chain((0..sd).map(|i| i as f32 * 0.2)))
        .collect();
    let mut r = ChaCha8Rng::seed_from_u64(0);
    let fresh = asym.act(&with_state, 2, &mut r, true);
    asym.load_model(&dir).unwrap();
    let (x, y) = (shared.act(&obs, 2, &mut r, true), asym.act(&with_state, 2, &mut r, true));
    let tol = if bk == BackendKind::Flex { 0.0 } else { 1e-6 };
    for (p, q) in x.actions.iter().flatten().zip(y.actions.iter().flatten()) {
        assert!((p - q).abs() <= tol, "the policy did not come along: {p} vs {q}");
    }
    assert_eq!(x.log_std, y.log_std);
    assert_eq!(y.values, fresh.values, "the critic must keep its initialisation");
    // a state-vector network fits neither
    let mlp = BurnLearner::new(&c, bk, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d)).unwrap();
    let other = dir.join("mlp");
    std::fs::create_dir_all(&other).unwrap();
    mlp.save(&other).unwrap();
    let e = format!("{:#}", new_asym().load_model(&other).unwrap_err());
    assert!(e.contains("model.bpk") && e.contains("critic on the CNN"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every check above, on each backend compiled in: flex always, libtorch on the CPU with `--features tch`.
macro_rules! on_backend {
    ($modname:ident, $b:expr) => {
        on_backend!(
            $modname,
            $b,
            [
                clipped_losses_match_hand_computed_values,
                checkpoint_round_trip_gives_the_same_actions,
                ppo_solves_a_small_continuous_control_task,
                the_asymmetric_critic_reads_only_the_state_and_the_policy_only_the_pixels,
                the_smoothness_term_is_the_mean_squared_change_of_the_mean_and_smooths_the_policy,
                the_bounds_loss_penalises_only_the_mean_beyond_the_bound_and_pulls_it_in,
                a_frozen_policy_leaves_the_policy_and_trains_the_critic,
                the_asymmetric_critic_takes_the_policy_of_a_shared_critic_network,
                the_paper_cnn_maps_stacked_frames_to_two_means_and_a_value,
            ]
        );
    };
    ($modname:ident, $b:expr, [$($check:ident),* $(,)?]) => {
        mod $modname {
            use super::*;
            $(
                #[test]
                fn $check() {
                    super::$check($b)
                }
            )*
        }
    };
}

on_backend!(flex, BackendKind::Flex);
#[cfg(feature = "tch")]
on_backend!(tch_cpu, BackendKind::TchCpu);

/// A checkpoint is backend-neutral: a CNN trained a step on libtorch, loaded on flex, acts the same
/// (to float rounding: the two backends order their sums differently).
#[cfg(feature = "tch")]
#[test]
fn a_libtorch_checkpoint_loads_on_flex() {
    use griplimit::ppo::model::CnnPolicy;
    let c = cfg();
    let mut a = BurnLearner::new(&c, BackendKind::TchCpu, 4 * 84 * 84, |d| {
        CnnPolicy::new(4, 84, 84, 0.0, false, d)
    })
    .unwrap();
    let obs: Vec<f32> = (0..2 * 4 * 84 * 84).map(|i| ((i * 7919) % 255) as f32 / 255.0).collect();
    let mb = one_step_on(&obs);
    a.update(&mb, 1e-3);
    let dir = std::env::temp_dir().join(format!("griplimit-ck-cross-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    a.save(&dir).unwrap();
    let mut c2 = c.clone();
    c2.seed = 7;
    let mut f = BurnLearner::new(&c2, BackendKind::Flex, 4 * 84 * 84, |d| {
        CnnPolicy::new(4, 84, 84, 0.0, true, d)
    })
    .unwrap();
    f.load(&dir).unwrap();
    let rng = || ChaCha8Rng::seed_from_u64(0);
    let (x, y) = (a.act(&obs, 2, &mut rng(), true), f.act(&obs, 2, &mut rng(), true));
    for (p, q) in x
        .actions
        .iter()
        .flatten()
        .zip(y.actions.iter().flatten())
        .chain(x.values.iter().zip(&y.values))
    {
        assert!((p - q).abs() < 1e-4, "libtorch {p} vs flex {q}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// On libtorch the CNN's convolutions take libtorch's own gradients (src/ppo/model/tch_trunk.rs):
/// every parameter's gradient and the loss's diagnostics equal those of burn's autodiff through the
/// whole network, to float rounding, on a minibatch that is not a multiple of anything convenient.
#[cfg(feature = "tch")]
#[test]
fn libtorch_trunk_gradients_equal_burn_autodiff() {
    use burn::module::{Module, ModuleVisitor, Param};
    use burn::optim::GradientsParams;
    use griplimit::ppo::model::CnnPolicy;
    use rand::RngExt;
    /// Every parameter's gradient, in the module's order (ids differ between two networks).
    struct Collect<'a>(&'a GradientsParams, Vec<Vec<f32>>);
    impl ModuleVisitor for Collect<'_> {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            let g = self
                .0
                .get::<D>(p.id)
                .unwrap_or_else(|| panic!("no gradient for the parameter {:?}", p.id));
            self.1.push(g.into_data().try_into_vec::<f32>().unwrap());
        }
    }
    let c = cfg();
    let n = 37;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let obs: Vec<f32> = (0..n * 4 * 84 * 84).map(|_| rng.random::<u8>() as f32 / 255.0).collect();
    let acts: Vec<[f32; 2]> =
        (0..n).map(|_| [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)]).collect();
    let col = |rng: &mut ChaCha8Rng, lo: f32, hi: f32| {
        (0..n).map(|_| rng.random_range(lo..hi)).collect::<Vec<f32>>()
    };
    let (logp, adv, ret, val) = (
        col(&mut rng, -3.0, -1.0),
        col(&mut rng, -2.0, 2.0),
        col(&mut rng, -1.0, 1.0),
        col(&mut rng, -1.0, 1.0),
    );
    let mb = Minibatch {
        obs: &obs,
        n,
        actions: &acts,
        old_logp: &logp,
        advantages: &adv,
        returns: &ret,
        old_values: &val,
        next_of: &[],
    };
    let mut smooth = c.clone();
    smooth.smoothness_coef = 0.7;
    let make_with = |c: &PpoConfig, native: bool| {
        BurnLearner::new(c, BackendKind::TchCpu, 4 * 84 * 84, |d| {
            CnnPolicy::new(4, 84, 84, 0.0, false, d).with_native_trunk(native)
        })
        .unwrap()
    };
    let make = |native: bool| make_with(&c, native);
    // the device's random stream is shared by the tests that run at the same time, so the second
    // and third network take the first one's parameters from a checkpoint instead of from the seed
    let dir = std::env::temp_dir().join(format!("griplimit-trunk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = make(true);
    a.save(&dir).unwrap();
    let copy_with = |c: &PpoConfig, native: bool| {
        let mut l = make_with(c, native);
        l.load(&dir).unwrap();
        l
    };
    let copy = |native: bool| copy_with(&c, native);
    let (b, mut c) = (copy(false), copy(true));
    let compare_on = |a: &BurnLearner<CnnPolicy>, b: &BurnLearner<CnnPolicy>, mb: &Minibatch| {
        let ((ga, sa), (gb, sb)) = (a.gradients(mb), b.gradients(mb));
        let (mut ca, mut cb) = (Collect(&ga, Vec::new()), Collect(&gb, Vec::new()));
        a.model.visit(&mut ca);
        b.model.visit(&mut cb);
        // conv1, conv2, fc, pi, v (weight and bias each) and log_std
        assert_eq!((ca.1.len(), cb.1.len()), (11, 11));
        for (k, (x, y)) in ca.1.iter().zip(&cb.1).enumerate() {
            assert_eq!(x.len(), y.len());
            let scale = y.iter().fold(0f32, |m, v| m.max(v.abs()));
            assert!(scale > 0.0, "parameter {k}: an all-zero gradient proves nothing");
            let err = x.iter().zip(y).fold(0f32, |m, (p, q)| m.max((p - q).abs())) / scale;
            assert!(
                err < 1e-4,
                "parameter {k}: largest difference {err} of its largest gradient {scale}"
            );
        }
        for (x, y) in [
            (sa.policy_loss, sb.policy_loss),
            (sa.value_loss, sb.value_loss),
            (sa.entropy, sb.entropy),
            (sa.approx_kl, sb.approx_kl),
            (sa.smoothness_loss, sb.smoothness_loss),
        ] {
            assert!((x - y).abs() <= 1e-5 * (1.0 + y.abs()), "{x} vs {y}");
        }
        sa.smoothness_loss
    };
    let compare = |mb: &Minibatch| compare_on(&a, &b, mb);
    assert_eq!(compare(&mb), 0.0);
    // with the smoothness term: 30 samples, the last 7 rows the observations after samples 0..7
    let next_of: Vec<u32> = (0..7).collect();
    let k = 30;
    let smooth_mb = Minibatch {
        obs: &obs,
        n: k,
        actions: &acts[..k],
        old_logp: &logp[..k],
        advantages: &adv[..k],
        returns: &ret[..k],
        old_values: &val[..k],
        next_of: &next_of,
    };
    assert!(compare_on(&copy_with(&smooth, true), &copy_with(&smooth, false), &smooth_mb) > 0.0);
    // a smaller minibatch after a larger one (the input buffer is reused in part)
    let k = 20;
    compare(&Minibatch {
        obs: &obs[..k * 4 * 84 * 84],
        n: k,
        actions: &acts[..k],
        old_logp: &logp[..k],
        advantages: &adv[..k],
        returns: &ret[..k],
        old_values: &val[..k],
        next_of: &[],
    });
    // and training through it is reproducible bit for bit: two equal learners, two steps each
    let mut a = a;
    for l in [&mut a, &mut c] {
        l.update(&mb, 1e-3);
        l.update(&mb, 1e-3);
    }
    let rng = || ChaCha8Rng::seed_from_u64(0);
    let (x, y) = (a.act(&obs, n, &mut rng(), false), c.act(&obs, n, &mut rng(), false));
    assert_eq!((x.actions, x.values), (y.actions, y.values));
    std::fs::remove_dir_all(&dir).ok();
}

/// The first layer computed as space-to-depth + 2x2 conv is the 8x8/4 convolution: same parameters,
/// same outputs (to float rounding), and also on a size that does not divide by 4.
#[test]
fn space_to_depth_computes_the_same_first_layer() {
    use griplimit::ppo::model::{CnnPolicy, PolicyNet};
    let dev = BackendKind::Flex.device().unwrap();
    dev.seed(4);
    for (h, w) in [(84, 84), (64, 48)] {
        let net = CnnPolicy::new(4, h, w, 0.0, true, &dev);
        let obs: Vec<f32> = (0..3 * 4 * h * w).map(|i| ((i * 7919) % 255) as f32 / 255.0).collect();
        let x = || Tensor::<2>::from_data(TensorData::new(obs.clone(), [3, 4 * h * w]), &dev);
        let (m1, v1) = net.forward(x());
        let (m2, v2) = net.clone().with_space_to_depth(false).forward(x());
        let flat = |t: Tensor<2>| t.into_data().try_into_vec::<f32>().unwrap();
        let (a, b) = ([flat(m1), flat(v1)].concat(), [flat(m2), flat(v2)].concat());
        assert!(
            a.iter().zip(&b).all(|(p, q)| (p - q).abs() <= 1e-5 * (1.0 + q.abs())),
            "{a:?} vs {b:?}"
        );
        assert!(a.iter().any(|v| v.abs() > 1e-4), "outputs are not all zero");
    }
}

#[test]
fn backends_not_in_this_build_are_clear_errors() {
    assert_eq!(BackendKind::Flex.resolve().unwrap(), BackendKind::Flex);
    if cfg!(feature = "tch") {
        assert_eq!(BackendKind::TchCpu.resolve().unwrap(), BackendKind::TchCpu);
        if !griplimit::ppo::backend::cuda_available() {
            assert_eq!(BackendKind::Auto.resolve().unwrap(), BackendKind::TchCpu);
            let e = BackendKind::TchCuda.resolve().unwrap_err().to_string();
            assert!(e.contains("no CUDA device"), "{e}");
        }
    } else {
        for b in [BackendKind::TchCpu, BackendKind::TchCuda] {
            let e = b.resolve().unwrap_err().to_string();
            assert!(e.contains("--features tch") && e.contains("setup_torch.sh"), "{e}");
        }
        assert_eq!(BackendKind::Auto.resolve().unwrap(), BackendKind::Flex);
    }
}

#[test]
fn reward_scaling_divides_by_the_running_std_of_the_discounted_return() {
    use griplimit::ppo::reward_scale::{RewardScaler, RunningMeanStd};
    // batch updates give the statistics of the whole stream (starting count 1e-4 at mean 0, var 1)
    let mut s = RunningMeanStd::default();
    s.update(&[1.0, 3.0]);
    s.update(&[5.0]);
    let (n, sum) = (3.0 + 1e-4, 9.0);
    let mean = sum / n;
    let m2 = 1e-4 * (1.0 + mean * mean)
        + [1.0f64, 3.0, 5.0].iter().map(|x| (x - mean).powi(2)).sum::<f64>();
    assert!((s.mean - mean).abs() < 1e-12 && (s.var - m2 / n).abs() < 1e-9, "{s:?}");
    // two instances, γ = 0.5: returns after step 1 are (2, 4), after step 2 (1 + 1, 0.5·4 + 4);
    // instance 0's episode ends at step 2, so its return starts again from 0
    let mut sc = RewardScaler::new(2, 0.5, 10.0);
    let r1 = sc.scale(&[2.0, 4.0], &[false, false]);
    let mut st = RunningMeanStd::default();
    st.update(&[2.0, 4.0]);
    assert_eq!(r1, vec![2.0 / (st.var + 1e-8).sqrt(), 4.0 / (st.var + 1e-8).sqrt()]);
    let r2 = sc.scale(&[1.0, 4.0], &[true, false]);
    st.update(&[2.0, 6.0]);
    assert_eq!(r2[0], 1.0 / (st.var + 1e-8).sqrt());
    assert_eq!(sc.returns, vec![0.0, 6.0]);
    // clipped to ±clip
    let mut big = RewardScaler::new(1, 0.99, 3.0);
    assert_eq!(big.scale(&[-1e6], &[false]), vec![-3.0]);
}

#[test]
fn the_learning_rate_decays_over_lr_decay_steps_then_holds() {
    let mut c = cfg();
    (c.total_steps, c.lr_start, c.lr_end) = (10_000, 1e-3, 1e-4);
    let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert_eq!(c.lr_decay_steps, None, "paper.toml decays over the whole run");
    assert!(near(c.learning_rate(0, None), 1e-3) && near(c.learning_rate(10_000, None), 1e-4));
    assert!(near(c.learning_rate(5_000, None), 5.5e-4));
    c.lr_decay_steps = Some(2_000);
    assert!(near(c.learning_rate(0, None), 1e-3) && near(c.learning_rate(1_000, None), 5.5e-4));
    assert!(near(c.learning_rate(2_000, None), 1e-4) && near(c.learning_rate(7_000, None), 1e-4));
    assert!(c.learning_rate(1_999, None) > c.learning_rate(2_000, None));
    let text = paper_text().replace("lr_end", "lr_decay_steps = 0\nlr_end");
    let e = RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap_err().to_string();
    assert!(e.contains("paper.toml") && e.contains("ppo.lr_decay_steps"), "{e}");
}

/// A run file `text` (read as paper.toml) is refused with an error naming the file and `key`.
fn assert_refused(text: &str, key: &str) {
    let e = RunFile::from_toml_str(text, Path::new("paper.toml")).unwrap_err().to_string();
    assert!(e.contains("paper.toml") && e.contains(key), "{key}: {e}");
}

#[test]
fn the_learning_rate_anneals_again_from_lr_anneal_from_steps() {
    let mut c = cfg();
    (c.total_steps, c.lr_start, c.lr_end) = (10_000, 1e-3, 4e-4);
    (c.lr_decay_steps, c.lr_anneal_from_steps, c.lr_final) = (Some(2_000), Some(6_000), Some(0.0));
    let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(near(c.learning_rate(1_000, None), 7e-4) && near(c.learning_rate(2_000, None), 4e-4));
    // held until the anneal begins, the same rates as without it
    assert!(near(c.learning_rate(6_000, None), 4e-4));
    assert!(near(c.learning_rate(8_000, None), 2e-4) && near(c.learning_rate(9_000, None), 1e-4));
    assert!(near(c.learning_rate(10_000, None), 0.0) && near(c.learning_rate(12_000, None), 0.0));
    // begun inside the first decay: from the rate reached there (7e-4 at 1,000 steps)
    c.lr_anneal_from_steps = Some(1_000);
    assert!(near(c.learning_rate(1_000, None), 7e-4) && near(c.learning_rate(5_500, None), 3.5e-4));
    let paper = paper_text();
    let with = |extra: &str| {
        paper.replace("lr_end", &format!("lr_decay_steps = 2_000_000\n{extra}\nlr_end"))
    };
    let ok = RunFile::from_toml_str(
        &with("lr_anneal_from_steps = 5_000_000\nlr_final = 1e-5"),
        Path::new("paper.toml"),
    );
    assert!(ok.is_ok(), "{:?}", ok.err());
    for (extra, key) in [
        ("lr_final = 1e-5", "ppo.lr_anneal_from_steps / lr_final"),
        ("lr_anneal_from_steps = 5_000_000", "ppo.lr_anneal_from_steps / lr_final"),
        ("lr_anneal_from_steps = 20_000_000\nlr_final = 1e-5", "ppo.lr_anneal_from_steps"),
        ("lr_anneal_from_steps = 5_000_000\nlr_final = -1.0", "ppo.lr_final"),
    ] {
        assert_refused(&with(extra), key);
    }
}

#[test]
fn the_learning_rate_follows_lr_after_first_lap_from_the_first_test_lap() {
    let mut c = cfg();
    (c.total_steps, c.lr_start, c.lr_end) = (10_000, 1e-3, 5e-4);
    c.lr_after_first_lap =
        Some(LrAfterFirstLap { lr_start: 2e-4, lr_end: 2e-5, decay_steps: 2_000 });
    let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
    // before any lap, and before the lap's step: the run's own schedule
    assert!(near(c.learning_rate(4_000, None), 8e-4));
    assert!(near(c.learning_rate(2_999, Some(3_000)), c.learning_rate(2_999, None)));
    // from the lap: its schedule, then held at its end
    assert!(near(c.learning_rate(3_000, Some(3_000)), 2e-4));
    assert!(near(c.learning_rate(4_000, Some(3_000)), 1.1e-4));
    assert!(near(c.learning_rate(5_000, Some(3_000)), 2e-5));
    assert!(near(c.learning_rate(9_000, Some(3_000)), 2e-5));
    let paper = paper_text();
    let with = |table: &str| format!("{paper}\n[ppo.lr_after_first_lap]\n{table}\n");
    let ok = RunFile::from_toml_str(
        &with("lr_start = 1e-4\nlr_end = 1e-5\ndecay_steps = 2_000_000"),
        Path::new("paper.toml"),
    )
    .unwrap();
    assert_eq!(
        ok.ppo.lr_after_first_lap,
        Some(LrAfterFirstLap { lr_start: 1e-4, lr_end: 1e-5, decay_steps: 2_000_000 })
    );
    for (table, key) in [
        ("lr_start = 1e-4\nlr_end = 1e-5\ndecay_steps = 0", "ppo.lr_after_first_lap.decay_steps"),
        ("lr_start = 0.0\nlr_end = 1e-5\ndecay_steps = 10", "ppo.lr_after_first_lap.lr_start"),
        ("lr_start = 1e-4\nlr_end = 1e-5", "decay_steps"),
        ("lr_start = 1e-4\nlr_end = 1e-5\ndecay_steps = 10\nlr = 1", "lr"),
    ] {
        assert_refused(&with(table), key);
    }
    let both = paper.replace("lr_end", "lr_anneal_from_steps = 5_000_000\nlr_final = 1e-5\nlr_end");
    let both = format!(
        "{both}\n[ppo.lr_after_first_lap]\nlr_start = 1e-4\nlr_end = 1e-5\ndecay_steps = 10\n"
    );
    let e = RunFile::from_toml_str(&both, Path::new("paper.toml")).unwrap_err().to_string();
    assert!(e.contains("ppo.lr_after_first_lap") && e.contains("lr_anneal_from_steps"), "{e}");
}

/// `ppo.critic_warmup_steps`: off by default; the updates that begin before that step train the
/// critic alone; as many steps as the run has or more is refused by name.
#[test]
fn the_critic_warmup_covers_the_updates_before_its_step() {
    let paper = paper_text();
    let c = cfg();
    assert_eq!(c.critic_warmup_steps, 0);
    assert!(!c.policy_frozen(0));
    let with = |n: &str| paper.replace("adam_eps", &format!("critic_warmup_steps = {n}\nadam_eps"));
    let c = RunFile::from_toml_str(&with("50_000"), Path::new("paper.toml")).unwrap().ppo;
    assert!(c.policy_frozen(0) && c.policy_frozen(49_999));
    assert!(!c.policy_frozen(50_000) && !c.policy_frozen(1_000_000));
    assert_refused(&with("10_000_000"), "ppo.critic_warmup_steps");
    assert_refused(&with("-1"), "critic_warmup_steps");
}

#[test]
fn the_entropy_coefficient_follows_its_schedule_and_the_learner_uses_it() {
    let mut c = cfg();
    c.ent_coef = 0.01;
    assert_eq!(c.ent_coef_end, None, "paper.toml keeps the coefficient constant");
    assert_eq!((c.entropy_coef(0), c.entropy_coef(c.total_steps)), (0.01, 0.01));
    c.ent_coef_end = Some(0.0);
    assert_eq!(c.entropy_coef(0), 0.01);
    assert!((c.entropy_coef(c.total_steps / 2) - 0.005).abs() < 1e-12);
    assert_eq!(c.entropy_coef(2 * c.total_steps), 0.0);
    // one step on actions at the policy's mean with positive advantages: the policy loss narrows
    // the action noise; a large entropy coefficient widens it instead (the means move alike)
    c.normalize_advantages = false;
    let obs: Vec<f32> = (0..15).map(|i| (i as f32 * 0.37).sin()).collect();
    let rng = |seed| ChaCha8Rng::seed_from_u64(seed);
    let new = || {
        BurnLearner::new(&c, BackendKind::Flex, 5, |d| MlpPolicy::new(5, &[16, 16], 0.0, d))
            .unwrap()
    };
    let (mut a, mut b) = (new(), new());
    let at_mean = a.act(&obs, 3, &mut rng(1), true);
    let mb = Minibatch {
        obs: &obs,
        n: 3,
        actions: &at_mean.actions,
        old_logp: &at_mean.logp,
        advantages: &[1.0, 1.0, 1.0],
        returns: &[0.0; 3],
        old_values: &at_mean.values,
        next_of: &[],
    };
    a.set_ent_coef(0.0);
    b.set_ent_coef(100.0);
    a.update(&mb, 1e-2);
    b.update(&mb, 1e-2);
    let spread = |l: &mut BurnLearner<MlpPolicy>| {
        let (m, x) = (l.act(&obs, 3, &mut rng(2), true), l.act(&obs, 3, &mut rng(2), false));
        m.actions
            .iter()
            .flatten()
            .zip(x.actions.iter().flatten())
            .map(|(p, q)| (p - q).abs())
            .sum::<f32>()
    };
    let (sa, sb) = (spread(&mut a), spread(&mut b));
    assert!(sb > 1.01 * sa, "noise with a large entropy coefficient {sb} vs none {sa}");
    assert_eq!(
        a.act(&obs, 3, &mut rng(3), true).actions,
        b.act(&obs, 3, &mut rng(3), true).actions
    );
    // a negative end value is refused by name
    let text = paper_text().replace("ent_coef = 0.01", "ent_coef = 0.01\nent_coef_end = -0.5");
    let e = RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap_err().to_string();
    assert!(e.contains("paper.toml") && e.contains("ppo.ent_coef_end"), "{e}");
}

#[test]
fn the_expected_pedals_are_each_pedals_average_under_the_noise() {
    use griplimit::ppo::TestAction;
    use griplimit::ppo::test_action::{expected_clipped, expected_clipped_to};
    use rand::RngExt;
    // against Monte Carlo averages of the throttle clip(X, 0, 1) and brake clip(-X, 0, 1)
    let mut r = ChaCha8Rng::seed_from_u64(11);
    let z: Vec<f64> = (0..400_000).map(|_| r.sample(rand_distr::StandardNormal)).collect();
    for (mu, sigma) in [(-0.19f64, 0.3f64), (0.0, 0.3), (0.7, 0.2), (-1.2, 0.5), (0.3, 0.01)] {
        let n = z.len() as f64;
        let thr = z.iter().map(|z| (mu + sigma * z).clamp(0.0, 1.0)).sum::<f64>() / n;
        let brk = z.iter().map(|z| (-(mu + sigma * z)).clamp(0.0, 1.0)).sum::<f64>() / n;
        let c = TestAction::ExpectedPedals
            .pedals([mu as f32, 0.1], [(sigma as f32).ln(), 0.2f32.ln()])
            .unwrap();
        assert!(
            (c.throttle - thr).abs() < 3e-3,
            "μ {mu} σ {sigma}: throttle {} vs {thr}",
            c.throttle
        );
        assert!((c.brake - brk).abs() < 3e-3, "μ {mu} σ {sigma}: brake {} vs {brk}", c.brake);
        // their difference is the expected action, the steering the expected steering
        assert!((c.throttle_brake() - expected_clipped(mu, sigma)).abs() < 1e-5);
        assert!((c.steer - expected_clipped(0.1, 0.2)).abs() < 1e-6);
    }
    // the module doc's figures: at μ = -0.19, σ = 0.3 the brake averages 0.24, the throttle 0.05
    let (t, b) =
        (expected_clipped_to(-0.19, 0.3, 0.0, 1.0), -expected_clipped_to(-0.19, 0.3, -1.0, 0.0));
    assert!((t - 0.048).abs() < 0.001 && (b - 0.238).abs() < 0.001, "throttle {t}, brake {b}");
    // without noise the pedals are the mean's: one of them, clipped
    assert_eq!(
        (expected_clipped_to(-0.4, 0.0, 0.0, 1.0), expected_clipped_to(-0.4, 0.0, -1.0, 0.0)),
        (0.0, -0.4)
    );
    assert_eq!(expected_clipped_to(1.7, 0.0, 0.0, 1.0), 1.0);
}

#[test]
fn the_expected_test_action_is_the_average_of_the_clipped_noisy_actions() {
    use griplimit::ppo::TestAction;
    use griplimit::ppo::test_action::expected_clipped;
    use rand::RngExt;
    // against a Monte Carlo average of clip(μ + σ·z) (400 k draws: standard error < 0.001)
    let mut r = ChaCha8Rng::seed_from_u64(7);
    let z: Vec<f64> = (0..400_000).map(|_| r.sample(rand_distr::StandardNormal)).collect();
    for (mu, sigma) in [(0.0, 0.3), (0.5, 0.3), (1.1, 0.3), (-1.3, 0.5), (0.9, 0.05), (2.5, 1.0)] {
        let mc = z.iter().map(|z| (mu + sigma * z).clamp(-1.0, 1.0)).sum::<f64>() / z.len() as f64;
        let e = expected_clipped(mu, sigma);
        assert!((e - mc).abs() < 3e-3, "μ {mu} σ {sigma}: {e} vs Monte Carlo {mc}");
    }
    // the module doc's figure, and the limits: no noise gives clip(μ), the middle is untouched
    assert!((expected_clipped(1.1, 0.3) - 0.924).abs() < 0.001, "{}", expected_clipped(1.1, 0.3));
    assert_eq!((expected_clipped(1.4, 0.0), expected_clipped(-0.2, 0.0)), (1.0, -0.2));
    assert!((expected_clipped(0.2, 0.01) - 0.2).abs() < 1e-9);
    // the three modes: the mean as it is, the expected action pulled inside, draws seeded
    let (m, ls) = ([1.1f32, -0.4], [0.3f32.ln(), 0.3f32.ln()]);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert_eq!(TestAction::Mean.pick(m, ls, &mut rng), m);
    let e = TestAction::Expected.pick(m, ls, &mut rng);
    assert!((e[0] - 0.924).abs() < 0.001 && (e[1] + 0.4).abs() < 0.01, "{e:?}");
    let s1 = TestAction::Sampled.pick(m, ls, &mut ChaCha8Rng::seed_from_u64(2));
    let s2 = TestAction::Sampled.pick(m, ls, &mut ChaCha8Rng::seed_from_u64(2));
    assert_eq!(s1, s2);
    assert_ne!(s1, m);
    // no pedals but for the expected-pedals action, whose pick is the expected action
    for a in [TestAction::Mean, TestAction::Expected, TestAction::Sampled] {
        assert_eq!(a.pedals(m, ls), None);
    }
    assert_eq!(
        TestAction::ExpectedPedals.pick(m, ls, &mut rng),
        TestAction::Expected.pick(m, ls, &mut rng)
    );
    // a run file's unknown test action is refused by name
    let text =
        paper_text().replace("test_every_steps", "test_action = \"median\"\ntest_every_steps");
    let e = RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap_err().to_string();
    assert!(e.contains("paper.toml") && e.contains("test_action") && e.contains("expected"), "{e}");
}

/// `ppo.action_noise_correlation`: the rollout's noise is an AR(1) process with unit variance
/// and lag-one correlation ρ, the actions μ + σ·ε with their Gaussian log-probabilities.
#[test]
fn correlated_noise_is_an_ar1_process_with_unit_variance() {
    use griplimit::train::trainer::correlated_actions;
    let c = cfg();
    let mut learner =
        BurnLearner::new(&c, BackendKind::Flex, 2, |d| MlpPolicy::new(2, &[8], -1.0, d)).unwrap();
    let obs = vec![0.3f32, -0.2];
    let mean = learner.act(&obs, 1, &mut ChaCha8Rng::seed_from_u64(0), true);
    let (m, ls) = (mean.actions[0], mean.log_std);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let eps_of = |rho: [f32; 2], rng: &mut ChaCha8Rng, learner: &mut BurnLearner<MlpPolicy>| {
        let mut noise = Vec::new();
        (0..20_000)
            .map(|_| {
                let out = correlated_actions(learner, &obs, 1, rng, rho, &mut noise);
                let a = out.actions[0];
                assert_eq!(out.logp[0], gaussian_logp(a, m, ls));
                assert_eq!(out.values[0], mean.values[0]);
                [(a[0] - m[0]) / ls[0].exp(), (a[1] - m[1]) / ls[1].exp()]
            })
            .collect::<Vec<_>>()
    };
    let stats = |e: &[[f32; 2]], k: usize| {
        let n = e.len() as f64;
        let x: Vec<f64> = e.iter().map(|v| f64::from(v[k])).collect();
        let mu = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / n;
        let lag = x.windows(2).map(|w| (w[0] - mu) * (w[1] - mu)).sum::<f64>() / (n - 1.0);
        (mu, var, lag / var)
    };
    for rho in [[0.9f32, 0.0], [0.0, 0.5]] {
        let e = eps_of(rho, &mut rng, &mut learner);
        for k in 0..2 {
            let (mu, var, r1) = stats(&e, k);
            // 20,000 draws of an AR(1) with rho 0.9: the mean's standard error is ~0.03
            assert!(
                mu.abs() < 0.15 && (var - 1.0).abs() < 0.1,
                "rho {rho:?}: mean {mu}, var {var}"
            );
            let want = f64::from(rho[k]);
            assert!((r1 - want).abs() < 0.03, "rho {rho:?}[{k}]: lag-one correlation {r1}");
        }
    }
}

#[test]
fn the_bounds_loss_settings_default_off_and_bad_ones_are_refused_by_name() {
    let paper = paper_text();
    let c = RunFile::from_toml_str(&paper, Path::new("paper.toml")).unwrap().ppo;
    assert_eq!((c.mean_bound_coef, c.mean_bound), (0.0, 1.1));
    for (line, key) in
        [("mean_bound_coef = -1.0", "ppo.mean_bound_coef"), ("mean_bound = 0.0", "ppo.mean_bound")]
    {
        let text = paper.replace("test_every_steps", &format!("{line}\ntest_every_steps"));
        let e = RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap_err().to_string();
        assert!(e.contains("paper.toml") && e.contains(key), "{e}");
    }
}

#[test]
fn the_action_bound_diagnostics_count_and_penalise_the_raw_actions() {
    use griplimit::train::trainer::ActionBoundStats;
    let text = paper_text();
    let reward = RunFile::from_toml_str(&text, Path::new("paper.toml")).unwrap().reward;
    // paper.toml: bound 1.2, scale 15; beyond it: -1.5 (by 0.3) and 2.0 (by 0.8) of 4 components
    assert_eq!((reward.action_bound, reward.action_scale), (1.2, 15.0));
    let s = ActionBoundStats::of(&[[0.5, -1.5], [2.0, 0.0]], &reward);
    assert_eq!(s.out_of_bound_share, 0.5);
    let by_hand = (15.0 * 0.3 * 0.3 + 15.0 * 0.8 * 0.8) / 2.0;
    assert!(
        (s.penalty_per_step - by_hand).abs() < 1e-9,
        "{} against {by_hand}",
        s.penalty_per_step
    );
    // inside the bound: neither counted nor penalised
    let at = ActionBoundStats::of(&[[1.0, -1.1]], &reward);
    assert_eq!((at.out_of_bound_share, at.penalty_per_step), (0.0, 0.0));
}
