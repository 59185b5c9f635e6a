#!/usr/bin/env bash
# Set-up for a fresh Debian machine: the Rust toolchain must be there (cargo, rustc >= 1.85 for
# edition 2024); this installs the system packages the tests and the main job need:
#   mesa-vulkan-drivers libvulkan1 — Mesa's lavapipe, a Vulkan driver on the CPU, for the camera
#   on machines without a GPU (with a GPU, its own Vulkan driver is used instead).
set -euo pipefail
if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found; install Rust (https://rustup.rs) first" >&2
  exit 1
fi
need=()
for p in mesa-vulkan-drivers libvulkan1; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${need[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need[@]}" >/dev/null
fi
cargo --version
rustc --version
