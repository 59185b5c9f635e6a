#!/usr/bin/env bash
# Set-up for a fresh Debian machine: checks the Rust toolchain. The simulation core needs no
# system packages beyond a Rust toolchain (cargo, rustc >= 1.85 for edition 2024).
set -euo pipefail
if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found; install Rust (https://rustup.rs) first" >&2
  exit 1
fi
cargo --version
rustc --version
