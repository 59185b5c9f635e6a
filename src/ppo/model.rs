//! The paper's networks in burn with their Adam optimiser, behind the trainer's [`Learner`]
//! interface.
//!
//! - Pixels: the Mnih et al. (2013) CNN: conv 16 8x8 stride 4, conv 32 4x4 stride 2, linear 256,
//!   ReLU, shared by a linear policy-mean head and a linear value head (Stable Baselines' CnnPolicy).
//! - State vectors: separate actor and critic MLPs with tanh (CleanRL's continuous-action PPO).
//!
//! Both output a diagonal Gaussian (state-independent learnable log-std) and a value. The backend
//! (flex, or libtorch on the CPU or CUDA) is chosen at run time: [`super::backend::BackendKind`].

use super::PpoConfig;
use super::backend::BackendKind;
use super::learner::{ActOut, Learner, Minibatch, Phase, UpdateStats};
pub use super::loss::{LOG_2PI, ppo_loss};
use anyhow::{Context, Result};
use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Initializer, Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use chacha20::ChaCha8Rng;
use rand::RngExt;
use std::path::Path;

/// A network from flattened observations [B, obs_dim] to (mean [B, 2], value [B, 1]).
pub trait PolicyNet: Module + Clone + std::fmt::Debug {
    fn forward(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>);
    fn log_std(&self) -> Tensor<1>;
    /// The network with its log standard deviation set to `log_std` (same parameter id, so the
    /// optimiser's state and the records follow it).
    fn with_log_std(mut self, log_std: f32) -> Self {
        self.set_log_std_components([log_std, log_std]);
        self
    }
    /// Raises each component of the log standard deviation to at least `floor` (same parameter
    /// id); one below none leaves the network untouched.
    fn raise_log_std_to(&mut self, floor: f32) {
        let ls = self.log_std().into_data().try_into_vec::<f32>().expect("f32 log_std");
        if ls.iter().any(|&l| l < floor) {
            self.set_log_std_components([ls[0].max(floor), ls[1].max(floor)]);
        }
    }
    /// Sets both components of the log standard deviation (same parameter id, so the optimiser's
    /// state and the records follow it).
    fn set_log_std_components(&mut self, log_std: [f32; 2]);
    /// Removes from `grads` the gradient of every parameter the policy's mean and log-std depend
    /// on, so a step with what is left trains the critic alone (`ppo.critic_warmup_steps`); with a
    /// value head on the policy's CNN only that head keeps its gradient.
    fn drop_policy_grads(&self, grads: &mut GradientsParams);
    /// This network with its policy (the CNN and its mean head, with the log-std) read from
    /// `path`, a network of another kind, where this kind can take it (`train --init-from` of a
    /// shared-critic pixel network into the asymmetric critic's; the critic keeps its
    /// initialisation); `None` where it cannot.
    fn with_policy_from(&self, path: &Path) -> Option<Result<Self>> {
        let _ = path;
        None
    }
    /// The PPO loss's parameter gradients and diagnostics on one minibatch (`obs_dim` values per
    /// observation): burn's autodiff through [`PolicyNet::forward`], unless the network has a
    /// faster way on `backend` that gives the same gradients.
    fn loss_grads(
        &self,
        mb: &Minibatch,
        obs_dim: usize,
        cfg: &PpoConfig,
        device: &Device,
        backend: BackendKind,
    ) -> (GradientsParams, UpdateStats) {
        let _ = backend;
        autodiff_loss_grads(self, mb, obs_dim, cfg, device)
    }
}

/// [`PolicyNet::loss_grads`] by burn's autodiff.
pub fn autodiff_loss_grads<M: PolicyNet>(
    net: &M,
    mb: &Minibatch,
    obs_dim: usize,
    cfg: &PpoConfig,
    device: &Device,
) -> (GradientsParams, UpdateStats) {
    let x = Tensor::<2>::from_data(TensorData::new(mb.obs.to_vec(), [mb.rows(), obs_dim]), device);
    let (mean, value) = net.forward(x);
    let (loss, stats) = ppo_loss(mean, net.log_std(), value, mb, cfg, device);
    (GradientsParams::from_grads(loss.backward(), net), stats)
}

/// `p` set to `values`, keeping its id and whether it takes gradients.
fn set_log_std_components_param(p: Param<Tensor<1>>, values: [f32; 2]) -> Param<Tensor<1>> {
    p.map(|t| {
        let grad = t.is_require_grad();
        Tensor::<1>::from_data(TensorData::new(values.to_vec(), [2]), &t.device())
            .set_require_grad(grad)
    })
}

fn ortho(d_in: usize, d_out: usize, gain: f64, device: &Device) -> Linear {
    let mut l = LinearConfig::new(d_in, d_out).init(device);
    l.weight =
        Initializer::Orthogonal { gain }.init_with([d_in, d_out], Some(d_in), Some(d_out), device);
    l.bias = Some(Initializer::Zeros.init([d_out], device));
    l
}

/// The Mnih et al. 2013 CNN on `frames` × 84 × 84 inputs.
#[derive(Module, Debug)]
pub struct CnnPolicy {
    /// conv 16 8x8 stride 4: its parameters are always the standard `[16, frames, 8, 8]` weight, so
    /// checkpoints are the same whichever way it is computed.
    conv1: Conv2d,
    conv2: Conv2d,
    fc: Linear,
    pi: Linear,
    v: Linear,
    log_std: Param<Tensor<1>>,
    #[module(skip)]
    shape: [usize; 3],
    /// Compute the first layer as space-to-depth by 4 then a 2x2 conv on 16·frames channels.
    #[module(skip)]
    space_to_depth: bool,
    /// On libtorch, train the two convolutions with libtorch's own gradients ([`tch_trunk`]).
    #[module(skip)]
    native_trunk: bool,
}

impl CnnPolicy {
    /// `space_to_depth` chooses how the first layer is computed, not what it computes: an 8x8
    /// convolution at stride 4 equals a 2x2 convolution at stride 1 on the input rearranged into
    /// 4x4 blocks, with the weight rearranged the same way. flex runs the rearranged form through its
    /// fast path instead of the direct loop it uses for ≤ 4 input channels (+45 % on the update);
    /// libtorch is faster with the plain convolution. Ignored unless height and width divide by 4.
    pub fn new(
        frames: usize,
        height: usize,
        width: usize,
        init_log_std: f64,
        space_to_depth: bool,
        device: &Device,
    ) -> Self {
        let h1 = (height - 8) / 4 + 1;
        let w1 = (width - 8) / 4 + 1;
        let (h2, w2) = ((h1 - 4) / 2 + 1, (w1 - 4) / 2 + 1);
        Self {
            conv1: Conv2dConfig::new([frames, 16], [8, 8]).with_stride([4, 4]).init(device),
            conv2: Conv2dConfig::new([16, 32], [4, 4]).with_stride([2, 2]).init(device),
            fc: ortho(32 * h2 * w2, 256, 2f64.sqrt(), device),
            pi: ortho(256, 2, 0.01, device),
            v: ortho(256, 1, 1.0, device),
            log_std: Param::from_tensor(Tensor::full([2], init_log_std as f32, device)),
            shape: [frames, height, width],
            space_to_depth: space_to_depth && height.is_multiple_of(4) && width.is_multiple_of(4),
            native_trunk: true,
        }
    }

    /// The first layer's pre-activation, [B, 16, (h−8)/4+1, (w−8)/4+1].
    fn conv1(&self, obs: Tensor<2>) -> Tensor<4> {
        let b = obs.dims()[0];
        let [f, h, w] = self.shape;
        if !self.space_to_depth {
            return self.conv1.forward(obs.reshape([b, f, h, w]));
        }
        // x2[b, c·16 + u·4 + v, Y, X] = x[b, c, 4Y + u, 4X + v];  w2[o, c·16 + u·4 + v, i, j] = w[o, c, 4i + u, 4j + v]
        let x: Tensor<6> = obs.reshape([b, f, h / 4, 4, w / 4, 4]);
        let x: Tensor<4> = x.permute([0, 1, 3, 5, 2, 4]).reshape([b, f * 16, h / 4, w / 4]);
        let wt: Tensor<6> = self.conv1.weight.val().reshape([16, f, 2, 4, 2, 4]);
        let wt: Tensor<4> = wt.permute([0, 1, 3, 5, 2, 4]).reshape([16, f * 16, 2, 2]);
        let bias = self.conv1.bias.as_ref().map(|p| p.val());
        // h/4 blocks give h/4 − 1 = (h − 8)/4 + 1 outputs: the same size as the 8x8/4 convolution
        burn::tensor::module::conv2d(
            x,
            wt,
            bias,
            burn::tensor::ops::ConvOptions::new([1, 1], [0, 0], [1, 1], 1),
        )
    }

    /// The same network computing its first layer the other way (see [`CnnPolicy::new`]).
    pub fn with_space_to_depth(mut self, on: bool) -> Self {
        let [_, h, w] = self.shape;
        self.space_to_depth = on && h % 4 == 0 && w % 4 == 0;
        self
    }

    /// The same network with its gradients on libtorch taken by burn's autodiff throughout
    /// (`false`) or, the default, by libtorch for the two convolutions ([`tch_trunk`]); other
    /// backends always use burn's autodiff.
    pub fn with_native_trunk(mut self, on: bool) -> Self {
        self.native_trunk = on;
        self
    }

    /// From the second convolution's pre-activation [B, 32, h2, w2] to (mean, value).
    fn head(&self, conv2_out: Tensor<4>) -> (Tensor<2>, Tensor<2>) {
        let x: Tensor<2> = burn::tensor::activation::relu(conv2_out).flatten(1, 3);
        let x = burn::tensor::activation::relu(self.fc.forward(x));
        (self.pi.forward(x.clone()), self.v.forward(x))
    }
}

impl PolicyNet for CnnPolicy {
    fn forward(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = burn::tensor::activation::relu(self.conv1(obs));
        self.head(self.conv2.forward(x))
    }
    fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }
    fn set_log_std_components(&mut self, log_std: [f32; 2]) {
        self.log_std = set_log_std_components_param(self.log_std.clone(), log_std);
    }
    fn drop_policy_grads(&self, grads: &mut GradientsParams) {
        let mut drop = DropGrads { grads };
        self.conv1.visit(&mut drop);
        self.conv2.visit(&mut drop);
        self.fc.visit(&mut drop);
        self.pi.visit(&mut drop);
        self.log_std.visit(&mut drop);
    }
    fn loss_grads(
        &self,
        mb: &Minibatch,
        obs_dim: usize,
        cfg: &PpoConfig,
        device: &Device,
        backend: BackendKind,
    ) -> (GradientsParams, UpdateStats) {
        #[cfg(feature = "tch")]
        if self.native_trunk
            && !self.space_to_depth
            && matches!(backend, BackendKind::TchCpu | BackendKind::TchCuda)
        {
            return tch_trunk::loss_grads(self, mb, cfg, device);
        }
        let _ = backend;
        autodiff_loss_grads(self, mb, obs_dim, cfg, device)
    }
}

#[cfg(feature = "tch")]
mod tch_trunk;

/// A pixel policy with an asymmetric critic (Pinto et al. 2017, "Asymmetric Actor Critic for
/// Image-Based Robot Learning"): the policy mean from the paper's CNN on the frames, the value from
/// a tanh MLP on the privileged state vector. An observation row is the frames, then the state; the
/// CNN reads only the frames, so the policy (at training and at test time) sees only pixels, and
/// the value loss never reaches the CNN.
#[derive(Module, Debug)]
pub struct CnnStateCritic {
    /// The CNN and its policy-mean head (its own value head is not used).
    cnn: CnnPolicy,
    critic: Vec<Linear>,
    #[module(skip)]
    state_dim: usize,
}

impl CnnStateCritic {
    pub fn new(cnn: CnnPolicy, state_dim: usize, hidden: &[usize], device: &Device) -> Self {
        let mut critic = Vec::new();
        let mut d = state_dim;
        for &h in hidden {
            critic.push(ortho(d, h, 2f64.sqrt(), device));
            d = h;
        }
        critic.push(ortho(d, 1, 1.0, device));
        Self { cnn, critic, state_dim }
    }
}

impl PolicyNet for CnnStateCritic {
    fn forward(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let [b, d] = obs.dims();
        let pixels = obs.clone().slice([0..b, 0..d - self.state_dim]);
        let state = obs.slice([0..b, d - self.state_dim..d]);
        let x = burn::tensor::activation::relu(self.cnn.conv1(pixels));
        let (mean, _) = self.cnn.head(self.cnn.conv2.forward(x));
        (mean, mlp(&self.critic, state))
    }
    fn log_std(&self) -> Tensor<1> {
        self.cnn.log_std.val()
    }
    fn set_log_std_components(&mut self, log_std: [f32; 2]) {
        self.cnn.log_std = set_log_std_components_param(self.cnn.log_std.clone(), log_std);
    }
    fn drop_policy_grads(&self, grads: &mut GradientsParams) {
        self.cnn.visit(&mut DropGrads { grads });
    }
    fn with_policy_from(&self, path: &Path) -> Option<Result<Self>> {
        Some(
            self.cnn
                .clone()
                .try_load_file(path)
                .map(|cnn| Self { cnn, ..self.clone() })
                .map_err(|e| anyhow::anyhow!("{e:?}")),
        )
    }
}

/// Separate actor and critic MLPs with tanh hidden layers.
#[derive(Module, Debug)]
pub struct MlpPolicy {
    actor: Vec<Linear>,
    critic: Vec<Linear>,
    log_std: Param<Tensor<1>>,
}

impl MlpPolicy {
    pub fn new(obs_dim: usize, hidden: &[usize], init_log_std: f64, device: &Device) -> Self {
        let stack = |out: usize, last_gain: f64| {
            let mut v = Vec::new();
            let mut d = obs_dim;
            for &h in hidden {
                v.push(ortho(d, h, 2f64.sqrt(), device));
                d = h;
            }
            v.push(ortho(d, out, last_gain, device));
            v
        };
        Self {
            actor: stack(2, 0.01),
            critic: stack(1, 1.0),
            log_std: Param::from_tensor(Tensor::full([2], init_log_std as f32, device)),
        }
    }
}

fn mlp(layers: &[Linear], x: Tensor<2>) -> Tensor<2> {
    let n = layers.len();
    let mut x = x;
    for (i, l) in layers.iter().enumerate() {
        x = l.forward(x);
        if i + 1 < n {
            x = x.tanh();
        }
    }
    x
}

impl PolicyNet for MlpPolicy {
    fn forward(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        (mlp(&self.actor, obs.clone()), mlp(&self.critic, obs))
    }
    fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }
    fn set_log_std_components(&mut self, log_std: [f32; 2]) {
        self.log_std = set_log_std_components_param(self.log_std.clone(), log_std);
    }
    fn drop_policy_grads(&self, grads: &mut GradientsParams) {
        let mut drop = DropGrads { grads };
        self.actor.visit(&mut drop);
        self.log_std.visit(&mut drop);
    }
}

/// Removes the gradients of the parameters it visits.
struct DropGrads<'a> {
    grads: &'a mut GradientsParams,
}
impl ModuleVisitor for DropGrads<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = self.grads.remove::<D>(param.id);
    }
}

/// Forces burn's lazily created parameters to be drawn now, in field order (determinism).
struct ForceInit;
impl ModuleVisitor for ForceInit {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let _ = param.val();
    }
}

/// Numbers the parameters 1, 2, … in field order instead of burn's random ids, so two runs of one
/// seed write byte-identical checkpoints (the optimiser's state is keyed by these ids).
struct SequentialIds(u64);
impl ModuleMapper for SequentialIds {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        self.0 += 1;
        let (_, value, mapper) = param.consume();
        Param::from_mapped_value(ParamId::from(self.0), value, mapper)
    }
}

/// Global gradient-norm clipping (PyTorch's `clip_grad_norm_`; burn's own clips each tensor).
struct GradSqNorm<'a> {
    grads: &'a GradientsParams,
    acc: f64,
}
impl ModuleVisitor for GradSqNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            self.acc += g.square().sum().into_scalar::<f32>() as f64;
        }
    }
}
struct GradScale<'a> {
    grads: &'a mut GradientsParams,
    scale: f32,
}
impl ModuleVisitor for GradScale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let id: ParamId = param.id;
        if let Some(g) = self.grads.remove::<D>(id) {
            self.grads.register::<D>(id, g.mul_scalar(self.scale));
        }
    }
}

fn clip_grad_norm<M: Module>(m: &M, grads: &mut GradientsParams, max_norm: f64) -> f64 {
    let mut v = GradSqNorm { grads, acc: 0.0 };
    m.visit(&mut v);
    let norm = v.acc.sqrt();
    if norm > max_norm {
        m.visit(&mut GradScale { grads, scale: (max_norm / (norm + 1e-6)) as f32 });
    }
    norm
}

/// A burn network with its Adam optimiser.
pub struct BurnLearner<M: PolicyNet> {
    pub model: M,
    optim: ModuleOptimizer,
    adam: AdamConfig,
    device: Device,
    backend: BackendKind,
    cfg: PpoConfig,
    obs_dim: usize,
    /// Gradient steps train the critic alone ([`Learner::set_policy_frozen`]).
    policy_frozen: bool,
}

impl<M: PolicyNet> BurnLearner<M> {
    /// `build(device)` makes the network on `backend` (`auto` settled, an error if it is not in this
    /// build or on this machine); it is seeded with `cfg.seed` and initialised at once.
    pub fn new(
        cfg: &PpoConfig,
        backend: BackendKind,
        obs_dim: usize,
        build: impl Fn(&Device) -> M,
    ) -> Result<Self> {
        let backend = backend.resolve()?;
        let device = backend.device()?;
        device.seed(cfg.seed);
        let model = build(&device);
        model.visit(&mut ForceInit);
        let model = model.map(&mut SequentialIds(0));
        let adam = AdamConfig::new().with_epsilon(cfg.adam_eps as f32);
        Ok(Self {
            model,
            optim: adam.init(),
            adam,
            device,
            backend,
            cfg: cfg.clone(),
            obs_dim,
            policy_frozen: false,
        })
    }

    /// The PPO loss's gradients on one minibatch (before clipping) and its diagnostics.
    pub fn gradients(&self, mb: &Minibatch) -> (GradientsParams, UpdateStats) {
        self.model.loss_grads(mb, self.obs_dim, &self.cfg, &self.device, self.backend)
    }

    /// The network `save` wrote into `dir`.
    fn read_model(&self, dir: &Path) -> Result<M> {
        self.model.clone().try_load_file(dir.join("model.bpk")).map_err(|e| {
            anyhow::anyhow!("{}: cannot load the model: {e:?}", dir.join("model.bpk").display())
        })
    }

    /// Mean and value on the inference device (no autodiff tape).
    pub fn infer(&self, obs: &[f32], n: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let infer = self.model.valid();
        let dev = self.device.clone().inner();
        let x = Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [n, self.obs_dim]), &dev);
        let (mean, value) = infer.forward(x);
        let mean = mean.into_data().try_into_vec::<f32>().expect("f32 mean");
        let value = value.into_data().try_into_vec::<f32>().expect("f32 value");
        let ls = infer.log_std().into_data().try_into_vec::<f32>().expect("f32 log_std");
        (mean, value, ls)
    }
}

/// log N(a; μ, σ) summed over the two action components.
pub fn gaussian_logp(a: [f32; 2], mean: [f32; 2], log_std: [f32; 2]) -> f32 {
    (0..2)
        .map(|k| {
            let z = (a[k] - mean[k]) / log_std[k].exp();
            -0.5 * z * z - log_std[k] - 0.5 * LOG_2PI
        })
        .sum()
}

/// A standard normal draw (rand_distr's ziggurat sampler): the policy's noise, here and in the
/// trainer's correlated noise.
pub fn normal(rng: &mut ChaCha8Rng) -> f32 {
    rng.sample(rand_distr::StandardNormal)
}

impl<M: PolicyNet> Learner for BurnLearner<M> {
    fn act(&mut self, obs: &[f32], n: usize, rng: &mut ChaCha8Rng, deterministic: bool) -> ActOut {
        let (mean, values, ls) = self.infer(obs, n);
        let mut actions = Vec::with_capacity(n);
        let mut logp = Vec::with_capacity(n);
        for i in 0..n {
            let m = [mean[2 * i], mean[2 * i + 1]];
            let a = if deterministic {
                m
            } else {
                [m[0] + ls[0].exp() * normal(rng), m[1] + ls[1].exp() * normal(rng)]
            };
            logp.push(gaussian_logp(a, m, [ls[0], ls[1]]));
            actions.push(a);
        }
        ActOut { actions, logp, values, log_std: [ls[0], ls[1]] }
    }

    fn update(&mut self, mb: &Minibatch, lr: f64) -> UpdateStats {
        let (mut grads, stats) = self.gradients(mb);
        if self.policy_frozen {
            self.model.drop_policy_grads(&mut grads);
        }
        clip_grad_norm(&self.model, &mut grads, self.cfg.max_grad_norm);
        self.model = self.optim.step(lr, self.model.clone(), grads);
        if let Some(floor) = self.cfg.log_std_min {
            self.model.raise_log_std_to(floor as f32);
        }
        stats
    }

    fn set_ent_coef(&mut self, ent_coef: f64) {
        self.cfg.ent_coef = ent_coef;
    }

    fn set_log_std(&mut self, log_std: f64) {
        self.model = self.model.clone().with_log_std(log_std as f32);
    }

    fn set_policy_frozen(&mut self, frozen: bool) {
        self.policy_frozen = frozen;
    }

    fn imitate(
        &mut self,
        obs: &[f32],
        n: usize,
        targets: &[[f32; 2]],
        weights: [f32; 2],
        lr: f64,
    ) -> f64 {
        let x =
            Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [n, self.obs_dim]), &self.device);
        let t: Vec<f32> = targets.iter().flat_map(|a| [a[0], a[1]]).collect();
        let t = Tensor::<2>::from_data(TensorData::new(t, [n, 2]), &self.device);
        let w = Tensor::<2>::from_data(TensorData::new(weights.to_vec(), [1, 2]), &self.device);
        let (mean, value_head) = self.model.forward(x);
        // the value head is not trained here, but its branch of the tape goes through the
        // backward pass with a zero weight: a branch left out stays in burn's autodiff graph as an
        // orphan that every later backward pass walks, so each gradient step got slower than the
        // one before (a 10-round state-vector run spent minutes per round in that cleanup)
        let loss = ((mean - t).square() * w).mean() + value_head.mean() * 0.0;
        let value = loss.clone().into_scalar::<f32>() as f64;
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.model);
        clip_grad_norm(&self.model, &mut grads, self.cfg.max_grad_norm);
        self.model = self.optim.step(lr, self.model.clone(), grads);
        value
    }

    fn backend(&self) -> BackendKind {
        self.backend
    }

    /// On libtorch's CPU backend the rollout's forward passes run on
    /// [`BackendKind::rollout_threads`] and the gradient steps on [`BackendKind::threads`].
    fn set_phase(&mut self, phase: Phase) {
        #[cfg(feature = "tch")]
        if self.backend == BackendKind::TchCpu {
            tch::set_num_threads(match phase {
                Phase::Rollout => self.backend.rollout_threads(),
                Phase::Learn => self.backend.threads(),
            } as i32);
        }
        let _ = phase;
    }

    fn save(&self, dir: &Path) -> Result<()> {
        self.model
            .clone()
            .save_file(dir.join("model.bpk"))
            .map_err(|e| anyhow::anyhow!("saving the model: {e:?}"))?;
        self.optim
            .save(dir.join("optim.bpk"))
            .map_err(|e| anyhow::anyhow!("saving the optimiser: {e:?}"))?;
        Ok(())
    }

    fn load_model(&mut self, dir: &Path) -> Result<()> {
        self.model = match self.read_model(dir) {
            Ok(m) => m,
            Err(whole) => match self.model.with_policy_from(&dir.join("model.bpk")) {
                Some(Ok(m)) => m,
                Some(Err(part)) => {
                    return Err(anyhow::anyhow!(
                        "{whole:#}; nor as the policy of a network with its critic on the CNN: {part}"
                    ));
                }
                None => return Err(whole),
            },
        };
        self.optim = self.adam.init();
        Ok(())
    }

    fn load(&mut self, dir: &Path) -> Result<()> {
        let m = self.read_model(dir)?;
        let o = self
            .adam
            .init()
            .load(dir.join("optim.bpk"))
            .map_err(|e| {
                anyhow::anyhow!(
                    "{}: cannot load the optimiser: {e:?}",
                    dir.join("optim.bpk").display()
                )
            })
            .context("checkpoint")?;
        self.model = m;
        self.optim = o;
        Ok(())
    }
}
