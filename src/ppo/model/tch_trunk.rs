//! The CNN's convolutions on libtorch with libtorch's own gradients.
//!
//! burn 0.22.1 takes a convolution's gradients generically on every backend: the weight gradient
//! as a convolution of the batch-swapped input with the output gradient, the input gradient as a
//! transposed convolution. On libtorch that generic form of the paper's first layer (4 → 16
//! channels, 8x8 at stride 4, on 512 frames of 84x84) takes ~52 ms, while libtorch's own weight
//! gradient takes ~11 ms when the input lies channels-last in memory (and ~70 ms when it does not):
//! PyTorch 2.9 on this 2-core CPU (docs/training.md, "Choosing the backend").
//!
//! So on libtorch the training step runs the trunk (conv1, ReLU, conv2) with libtorch's autograd on
//! channels-last input, hands the second convolution's output to burn as a fresh leaf, lets burn's
//! autodiff do the rest of the network and the PPO loss, and pulls the leaf's gradient back through
//! libtorch's graph of the trunk. The parameters, their ids (so Adam's state and the checkpoints)
//! and the loss are the network's own; only where the convolutions' gradients are computed
//! differs, and a test checks that they equal burn's.

#![allow(deprecated)] // burn-tch is deprecated in burn 0.22.1 but is the fast backend measured here

use super::{CnnPolicy, Minibatch, PolicyNet, PpoConfig, UpdateStats, ppo_loss};
use burn::module::Param;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use burn_tch::{LibTorch, TchTensor};
use rayon::prelude::*;

/// The libtorch tensor of a tensor on the (inner) libtorch device.
fn to_tch<const D: usize>(t: Tensor<D>) -> tch::Tensor {
    t.try_into_primitive::<LibTorch>().expect("the learner's tensors live on libtorch").tensor
}

/// A burn tensor on the inner libtorch device.
fn from_tch<const D: usize>(t: tch::Tensor) -> Tensor<D> {
    Tensor::from_primitive::<LibTorch>(TchTensor::new(t))
}

/// A parameter's value as a libtorch leaf that records its gradient.
fn leaf<const D: usize>(p: &Param<Tensor<D>>) -> tch::Tensor {
    to_tch(p.val().inner()).detach().set_requires_grad(true)
}

/// `[n, c, hw]` → `[n, hw, c]`: stacked frames, channel-minor (libtorch's channels-last layout).
fn channels_last(obs: &[f32], c: usize, hw: usize, out: &mut [f32]) {
    out.par_chunks_mut(c * hw).zip(obs.par_chunks(c * hw)).for_each(|(o, x)| {
        for (p, px) in o.chunks_exact_mut(c).enumerate() {
            for (k, v) in px.iter_mut().enumerate() {
                *v = x[k * hw + p];
            }
        }
    });
}

thread_local! {
    /// The minibatch's input, kept from one gradient step to the next: a fresh 58 MB tensor per
    /// step (512 x 4 x 84 x 84 f32) costs more in page faults than filling it does.
    static INPUT: std::cell::RefCell<Option<tch::Tensor>> = const { std::cell::RefCell::new(None) };
}

/// The observations as a CPU tensor `[n, h, w, f]` (channels-last), in a buffer reused between calls
/// (the first `n` rows of one made for the largest minibatch so far).
fn input_nhwc(obs: &[f32], n: usize, f: usize, h: usize, w: usize) -> tch::Tensor {
    INPUT.with_borrow_mut(|slot| {
        let frame = [h as i64, w as i64, f as i64];
        if slot.as_ref().is_none_or(|t| t.size()[1..] != frame || t.size()[0] < n as i64) {
            *slot = Some(tch::Tensor::empty(
                [n as i64, frame[0], frame[1], frame[2]],
                (tch::Kind::Float, tch::Device::Cpu),
            ));
        }
        let t = slot.as_ref().expect("just made").narrow(0, 0, n as i64);
        // SAFETY: `t`, the first n rows of a contiguous f32 CPU tensor, is n·h·w·f contiguous elements
        // that nothing else reads while they are filled (the previous step's graph, which held them,
        // is gone).
        let buf =
            unsafe { std::slice::from_raw_parts_mut(t.data_ptr() as *mut f32, n * h * w * f) };
        channels_last(obs, f, h * w, buf);
        t
    })
}

/// [`super::PolicyNet::loss_grads`] of the CNN on libtorch (see the module docs).
pub(super) fn loss_grads(
    net: &CnnPolicy,
    mb: &Minibatch,
    cfg: &PpoConfig,
    device: &Device,
) -> (GradientsParams, UpdateStats) {
    let [f, h, w] = net.shape;
    let n = mb.rows();
    let w1 = leaf(&net.conv1.weight);
    let b1 = net.conv1.bias.as_ref().map(leaf);
    let w2 = leaf(&net.conv2.weight);
    let b2 = net.conv2.bias.as_ref().map(leaf);
    // [n, h, w, f] in memory, seen as [n, f, h, w]: libtorch picks its channels-last kernels
    let x = input_nhwc(mb.obs, n, f, h, w).permute([0, 3, 1, 2]).to_device(w1.device());
    let y2 = x.conv2d(&w1, b1.as_ref(), [4, 4], [0, 0], [1, 1], 1).relu().conv2d(
        &w2,
        b2.as_ref(),
        [2, 2],
        [0, 0],
        [1, 1],
        1,
    );

    let trunk_out = Tensor::<4>::from_inner(from_tch(y2.detach())).require_grad();
    let (mean, value) = net.head(trunk_out.clone());
    let (loss, stats) = ppo_loss(mean, net.log_std(), value, mb, cfg, device);
    let grads = loss.backward();
    let g2 = to_tch(trunk_out.grad(&grads).expect("the trunk's output is part of the loss"));
    let mut params = GradientsParams::from_grads(grads, net);

    // the vector-Jacobian product of the trunk with the leaf's gradient
    let params_tch: Vec<&tch::Tensor> =
        [Some(&w1), b1.as_ref(), Some(&w2), b2.as_ref()].into_iter().flatten().collect();
    let mut g =
        tch::Tensor::run_backward(&[(&y2 * &g2).sum(tch::Kind::Float)], &params_tch, false, false)
            .into_iter();
    let mut next = || g.next().expect("one gradient per trunk parameter");
    params.register::<4>(net.conv1.weight.id, from_tch(next()));
    if let Some(b) = &net.conv1.bias {
        params.register::<1>(b.id, from_tch(next()));
    }
    params.register::<4>(net.conv2.weight.id, from_tch(next()));
    if let Some(b) = &net.conv2.bias {
        params.register::<1>(b.id, from_tch(next()));
    }
    (params, stats)
}

#[cfg(test)]
mod tests {
    #[test]
    fn channels_last_moves_the_channel_innermost() {
        // two samples of 3 channels × 2 pixels: x[n][c][p] = 100n + 10c + p
        let x: Vec<f32> = (0..2)
            .flat_map(|n| {
                (0..3).flat_map(move |c| (0..2).map(move |p| (100 * n + 10 * c + p) as f32))
            })
            .collect();
        let mut y = vec![0f32; 12];
        super::channels_last(&x, 3, 2, &mut y);
        assert_eq!(
            y,
            vec![0.0, 10.0, 20.0, 1.0, 11.0, 21.0, 100.0, 110.0, 120.0, 101.0, 111.0, 121.0]
        );
    }
}
