#!/usr/bin/env bash
# The main job: build, drive the baseline driver around Brondehach with telemetry, benchmark the
# physics. Output under runs/main/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release --locked
mkdir -p runs/main
./target/release/griplimit track --track tracks/brondehach.toml
./target/release/griplimit drive --track tracks/brondehach.toml --car configs/cars/155-dtm.toml \
  --driver baseline --laps 1 --telemetry runs/main/brondehach_baseline.csv
./target/release/griplimit bench physics --steps 1000
