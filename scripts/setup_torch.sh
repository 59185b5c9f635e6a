#!/usr/bin/env bash
# Optional: the libtorch backend of the learner (cargo feature `tch`), ~3.7x flex's CNN update speed
# on a 2-core CPU (docs/training.md, "Choosing the backend"). Installs the PyPI wheel torch==2.9.0 (the exact
# libtorch version tch 0.22 links against; with its CUDA libraries, ~6.8 GB, ~1.5 min) into the
# project-local virtual environment .venv. The same wheel drives a CUDA GPU when one is present.
# Then:  source scripts/torch_env.sh && cargo build --release --features tch
set -euo pipefail
cd "$(dirname "$0")/.."
if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup_torch: installing python3-venv"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
fi
[ -x .venv/bin/python ] || python3 -m venv .venv
if ! .venv/bin/python -c 'import torch, sys; sys.exit(torch.__version__.split("+")[0] != "2.9.0")' >/dev/null 2>&1; then
  echo "setup_torch: pip install torch==2.9.0 into .venv"
  .venv/bin/pip install -q torch==2.9.0
fi
.venv/bin/python -W ignore -c 'import torch; print("setup_torch: torch", torch.__version__, "cuda available:", torch.cuda.is_available())'
