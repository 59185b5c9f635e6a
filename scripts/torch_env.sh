# Source this (`source scripts/torch_env.sh`) to build and run with `--features tch`: it points
# tch's build at the torch wheel in .venv (scripts/setup_torch.sh) and puts its libraries on the
# loader path (libtorch has no rpath). The build shares the one target folder: Cargo.toml's feature
# pins keep the crates below burn's top ones identical with and without `--features tch`, so
# switching features rebuilds only those, libtorch's bindings and griplimit.
_gl_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -x "$_gl_root/.venv/bin/python" ]; then
  echo "torch_env: $_gl_root/.venv missing; run scripts/setup_torch.sh first" >&2
  return 1 2>/dev/null || exit 1
fi
export VIRTUAL_ENV="$_gl_root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
export LIBTORCH_USE_PYTORCH=1
_gl_torch_lib="$("$VIRTUAL_ENV/bin/python" -W ignore -c 'import torch, os; print(os.path.join(os.path.dirname(torch.__file__), "lib"))')"
export LD_LIBRARY_PATH="$_gl_torch_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# OMP_WAIT_POLICY is left to libgomp's default (a short spin, then sleep): the trainer runs
# libtorch on one thread during the rollout, so no idle thread spins beside the environments'
# workers, and all threads during the gradient steps (docs/training.md, "Choosing the backend").
unset _gl_root _gl_torch_lib
