#!/usr/bin/env bash
# The main job: build; drive the baseline and racing drivers around Brondehach with telemetry, plot
# the baseline lap in the paper's layout and both laps overlaid, render the camera views and the
# lap, run the physics-fidelity studies; a short
# PPO training run on Brondehach (state vectors) with its learning and test-lap plots; then the
# benchmarks. Output under runs/main/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --release --locked
g=./target/release/griplimit
mkdir -p runs/main
$g track --track tracks/brondehach.toml
$g drive --track tracks/brondehach.toml --car configs/cars/155-dtm.toml \
  --driver baseline --laps 1 --telemetry runs/main/brondehach_baseline.csv
$g drive --track tracks/brondehach.toml --car configs/cars/155-dtm.toml \
  --driver racing --laps 1 --telemetry runs/main/brondehach_racing.csv
$g plot compare --telemetry runs/main/brondehach_baseline.csv --telemetry runs/main/brondehach_racing.csv \
  --name baseline --name racing --qss --track tracks/brondehach.toml --out runs/main/baseline_vs_racing.png
$g render --track tracks/brondehach.toml --at 20 --at 600 --at 1200 --at 2000 --out runs/main/frames
$g render --track tracks/brondehach.toml --episode runs/main/brondehach_baseline.csv --every 10 --out runs/main/frames
$g plot episode --telemetry runs/main/brondehach_baseline.csv --track tracks/brondehach.toml --out runs/main/brondehach_baseline.png
for s in tire skidpad braking acceleration step-steer bumps lap; do
  $g study "$s" --out "runs/main/study/$s" > /dev/null
done
# a short training run on the default track: the state-vector PPO agent on Brondehach
rm -rf runs/main/train_brondehach_state
$g train --config configs/train/brondehach_state.toml --out runs/main/train_brondehach_state --max-steps 150000
# benchmarks last
$g bench physics --steps 1000
$g bench render --views 640
$g bench env --steps 100
$g bench ppo --steps 3 --updates 1
echo "main job done: runs/main/ (training run with learning.png, test_lap.png and best_test_lap.png, baseline and racing telemetry, lap plots, camera frames, studies/*/summary.md)"
