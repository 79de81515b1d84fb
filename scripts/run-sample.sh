#!/usr/bin/env bash
# The main job (README.md): replay the bundled sample log through the Dual EKF.
# The sample is simulated (the dekf truth simulator: ISO 3888-1 double lane change at
# 70 km/h, thesis van with load 1, seed 1, with wheel torques; regenerate with
# `dekf simulate --maneuver dlc --load load1 --seed 1 -o examples/sample.mcap`), so the
# summary ends with errors against truth.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
cargo build --release --locked -p dekf-cli
exec ./target/release/dekf replay examples/sample.mcap \
    -o target/sample.dekf.mcap --summary-json target/sample.summary.json "$@"
