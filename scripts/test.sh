#!/usr/bin/env bash
# The one test command (README.md, .ci/run): formatting, clippy (warnings are errors), the
# workspace tests, the no_std proof, the microcontroller check (scripts/embedded.sh: the
# estimator on an emulated Cortex-M4F; installs the Rust target and QEMU), and the Python
# package's tests (scripts/python-tests.sh: a virtual environment under .venv with maturin,
# numpy, pytest, filterpy, mcap, mypy).
# Installs what it needs itself.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"

if ! command -v cargo >/dev/null 2>&1; then
    echo "error: cargo not found; install Rust (https://rustup.rs) first" >&2
    exit 1
fi
rustup component add rustfmt clippy >/dev/null 2>&1 || true

step() { printf '\n==> %s\n' "$*"; }

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo test --workspace"
cargo test --workspace --locked

step "validation against the truth simulator (issue 4's targets; release build)"
cargo test --release --locked -p dekf-core --features sim --test validation -- --nocapture

step "no_std proof: nostd-check (#![no_std] staticlib, own panic handler, dekf-core without std)"
CARGO_TARGET_DIR="$PWD/target/nostd" cargo build --release --locked --manifest-path nostd-check/Cargo.toml

step "microcontroller: the f32 Dual EKF on a Cortex-M4F under QEMU, bit for bit the host's (scripts/embedded.sh)"
bash scripts/embedded.sh

step "Python package: build into .venv, pytest, stubtest"
bash scripts/python-tests.sh

step "all checks passed"
