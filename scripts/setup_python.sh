#!/usr/bin/env bash
# The Python package (python/): installs it and what its tests and examples use into the
# project-local virtual environment .venv: gymnasium, stable-baselines3 (with the PyPI torch 2.9.0
# wheel, the one the libtorch backend also uses: scripts/setup_torch.sh), ray[rllib], matplotlib,
# pytest, maturin; then builds the extension (PyO3, maturin) and installs it.
#   bash scripts/setup_python.sh           # release build (what users run)
#   bash scripts/setup_python.sh --dev     # dev profile: reuses the `cargo test` build (CI)
#   ... --light                            # without torch, SB3 and Ray (their tests are skipped)
# Then:  .venv/bin/python -m pytest python/tests
set -euo pipefail
cd "$(dirname "$0")/.."
profile=release
light=0
for a in "$@"; do
  case "$a" in
    --dev) profile=dev ;;
    --light) light=1 ;;
    *) echo "setup_python: unknown option $a (expected --dev, --light)" >&2; exit 2 ;;
  esac
done
if [ "$light" = 1 ]; then
  if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq python3-venv >/dev/null
  fi
  [ -x .venv/bin/python ] || python3 -m venv .venv
  echo "setup_python: pip install gymnasium pytest playwright maturin into .venv"
  .venv/bin/pip install -q -r python/requirements-light.txt
else
  bash scripts/setup_torch.sh
  echo "setup_python: pip install gymnasium stable-baselines3 ray[rllib] matplotlib pytest playwright maturin into .venv"
  .venv/bin/pip install -q -r python/requirements-dev.txt
fi
echo "setup_python: building the extension ($profile profile)"
# maturin develop builds with cargo into the one target folder and installs into .venv
VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop -q --manifest-path python/Cargo.toml \
  $([ "$profile" = release ] && echo --release)
.venv/bin/python -c 'import griplimit, gymnasium; print("setup_python: griplimit", gymnasium.spec("griplimit/Brondehach-v0").id, "registered")'
