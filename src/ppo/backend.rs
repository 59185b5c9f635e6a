//! Which burn backend trains the networks, chosen at run time among those compiled in.
//!
//! - `flex`: burn's pure-Rust CPU backend (always compiled in; rayon's global pool, all cores unless
//!   `RAYON_NUM_THREADS`). Builds from crates.io alone.
//! - `tch-cpu` / `tch-cuda`: libtorch through burn's `tch` backend (cargo feature `tch`), linked
//!   against the libtorch of the PyPI `torch==2.9.0` wheel in a project-local virtual environment
//!   (`scripts/setup_torch.sh`). The same wheel runs on a CUDA GPU when one is present.
//!
//! `auto` picks by what was measured on a 2-core CPU (docs/training.md, "Choosing the backend"): libtorch when
//! it is compiled in (CUDA when it sees a GPU), as it trains both networks faster than flex (the
//! paper's CNN about 3.7x, the state-vector MLP about 2.3x); flex otherwise.

use anyhow::{Result, bail};
use burn::tensor::Device;

/// A burn backend for the learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendKind {
    /// The fastest compiled-in backend for the network (see the module docs).
    Auto,
    /// burn's pure-Rust CPU backend.
    Flex,
    /// libtorch on the CPU (cargo feature `tch`).
    TchCpu,
    /// libtorch on CUDA device 0 (cargo feature `tch`, a GPU and the CUDA wheel of torch).
    TchCuda,
}

impl BackendKind {
    /// The backends this binary was compiled with.
    pub fn compiled() -> &'static [BackendKind] {
        if cfg!(feature = "tch") {
            &[BackendKind::Flex, BackendKind::TchCpu, BackendKind::TchCuda]
        } else {
            &[BackendKind::Flex]
        }
    }

    /// The name used on the command line and in run logs.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Auto => "auto",
            BackendKind::Flex => "flex",
            BackendKind::TchCpu => "tch-cpu",
            BackendKind::TchCuda => "tch-cuda",
        }
    }

    /// Settles `auto` and checks that an explicit choice is available in this build and on this
    /// machine.
    pub fn resolve(self) -> Result<BackendKind> {
        match self {
            BackendKind::Auto => {
                if cuda_available() {
                    Ok(BackendKind::TchCuda)
                } else if cfg!(feature = "tch") {
                    Ok(BackendKind::TchCpu)
                } else {
                    Ok(BackendKind::Flex)
                }
            }
            BackendKind::Flex => Ok(self),
            BackendKind::TchCpu | BackendKind::TchCuda => {
                if !cfg!(feature = "tch") {
                    bail!(
                        "backend {}: this binary was built without libtorch; run scripts/setup_torch.sh and build with `--features tch` (docs/training.md, \"Choosing the backend\")",
                        self.name()
                    );
                }
                if self == BackendKind::TchCuda && !cuda_available() {
                    bail!(
                        "backend tch-cuda: libtorch sees no CUDA device (no GPU, or a CPU-only torch wheel); use tch-cpu or flex"
                    );
                }
                Ok(self)
            }
        }
    }

    /// The autodiff training device (`auto` settled first); an error where [`BackendKind::resolve`]
    /// gives one.
    pub fn device(self) -> Result<Device> {
        Ok(match self.resolve()? {
            BackendKind::Auto | BackendKind::Flex => Device::flex().autodiff(),
            #[cfg(feature = "tch")]
            #[allow(deprecated)]
            // burn-tch is deprecated in 0.22 but is the fast CPU backend measured here
            BackendKind::TchCpu => Device::libtorch().autodiff(),
            #[cfg(feature = "tch")]
            #[allow(deprecated)]
            BackendKind::TchCuda => Device::libtorch_cuda(0).autodiff(),
            #[cfg(not(feature = "tch"))]
            BackendKind::TchCpu | BackendKind::TchCuda => {
                unreachable!("resolve() rejects tch backends in builds without the tch feature")
            }
        })
    }

    /// Whether the CNN's first layer runs faster as space-to-depth + 2x2 conv (measured:
    /// [`super::model::CnnPolicy::new`]).
    pub fn prefers_space_to_depth(self) -> bool {
        matches!(self, BackendKind::Auto | BackendKind::Flex)
    }

    /// Worker threads the backend uses for one operation (on libtorch's CPU backend: in the
    /// gradient steps; the rollout's forward passes use one, `BurnLearner::set_phase`).
    pub fn threads(self) -> usize {
        match self {
            // libtorch's CPU threads (for CUDA: the threads of its CPU-side work)
            #[cfg(feature = "tch")]
            BackendKind::TchCpu | BackendKind::TchCuda => tch_threads(),
            _ => rayon::current_num_threads(),
        }
    }

    /// Threads per operation for the rollout's forward passes: one on libtorch's CPU backend (its
    /// OpenMP workers would otherwise spin between the passes and take the cores from the
    /// environments' workers, or, told to sleep, be woken for every operation; docs/training.md,
    /// "Backends"), else [`BackendKind::threads`].
    pub fn rollout_threads(self) -> usize {
        if self == BackendKind::TchCpu { 1 } else { self.threads() }
    }

    /// A warning when `OMP_WAIT_POLICY` is set for libtorch's CPU backend: with `ACTIVE` idle
    /// OpenMP threads spin without end, through the rollout too, and take the cores from the
    /// environments' workers; with `PASSIVE` they are woken for every operation. libgomp's default
    /// (a short spin, then sleep) is what the trainer is tuned for.
    pub fn thread_policy_note(self) -> Option<String> {
        let policy = std::env::var("OMP_WAIT_POLICY").unwrap_or_default().to_ascii_uppercase();
        (self == BackendKind::TchCpu && !policy.is_empty()).then(|| {
            let why = if policy == "ACTIVE" {
                "libtorch's idle threads spin through the rollout and slow the environments"
            } else {
                "libtorch's threads sleep between operations and the gradient steps are slower"
            };
            format!("OMP_WAIT_POLICY={policy}: {why} (unset it for libgomp's default; docs/training.md, \"Backends\")")
        })
    }
}

/// libtorch's threads per operation as the process found them (its default: one per core, or
/// `OMP_NUM_THREADS`); the trainer lowers the count during rollouts and restores this one.
#[cfg(feature = "tch")]
fn tch_threads() -> usize {
    static THREADS: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *THREADS.get_or_init(|| tch::get_num_threads().max(1) as usize)
}

/// Whether libtorch sees a CUDA device (always false without the `tch` feature).
pub fn cuda_available() -> bool {
    #[cfg(feature = "tch")]
    {
        tch::Cuda::is_available()
    }
    #[cfg(not(feature = "tch"))]
    {
        false
    }
}
