# Source this (`source scripts/torch_env.sh`) to build and run with `--features tch`: it points
# tch's build at the torch wheel in .venv (scripts/setup_torch.sh), puts its libraries on the
# loader path (libtorch has no rpath), and keeps the tch build in its own target folder
# (target/tch, unless CARGO_TARGET_DIR is set already) so that switching features does not rebuild
# burn each time.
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
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$_gl_root/target/tch}"
# OMP_WAIT_POLICY is left to libgomp's default (a short spin, then sleep): the trainer runs
# libtorch on one thread during the rollout, so no idle thread spins beside the environments'
# workers, and all threads during the gradient steps (docs/training.md, "Choosing the backend").
unset _gl_root _gl_torch_lib
