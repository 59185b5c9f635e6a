#!/usr/bin/env bash
# Every test, on a fresh Debian machine with a Rust toolchain: the system packages (setup.sh), the
# Rust tests, then the Python package's tests and the track studio's browser tests (Debian's
# chromium, Playwright). Where the disk has room for the PyPI torch wheel (>= 20 GB free), one build runs the Rust tests with the libtorch backend compiled in (the
# learner's tests then run on both backends, flex and libtorch) and the Python tests include
# Stable-Baselines3 and Ray on that wheel; otherwise the Rust tests run on flex alone and the
# Python tests without torch (those tests are skipped, and say so). One target folder serves every
# build: the Python extension is built in the dev profile on the crates the tests built.
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
bash scripts/setup.sh
free_gb=$(df -Pk . | awk 'NR==2 {print int($4 / 1048576)}')
if [ "$free_gb" -ge 20 ]; then
  bash scripts/setup_torch.sh
  # shellcheck source=/dev/null
  source scripts/torch_env.sh
  echo "test: torch ready at ${SECONDS} s"
  cargo test --locked --features tch
  echo "test: Rust tests done at ${SECONDS} s"
  bash scripts/setup_python.sh --dev
else
  echo "test: only ${free_gb} GB free (< 20 GB for the 6.7 GB torch wheel and its build): libtorch backend, Stable-Baselines3 and Ray tests skipped"
  cargo test --locked
  echo "test: Rust tests done at ${SECONDS} s"
  bash scripts/setup_python.sh --dev --light
fi
# the studio's browser tests drive Debian's chromium (Playwright's own browser download is not used)
if ! command -v chromium >/dev/null 2>&1; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "test: installing chromium"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi
echo "test: Python package and browser ready at ${SECONDS} s"
.venv/bin/python -m pytest -q -p no:cacheprovider python/tests tests/browser
echo "test: all done at ${SECONDS} s"
