#!/usr/bin/env bash
# dekf on a microcontroller (run by scripts/test.sh; also on its own):
#   1. simulates a double lane change with load 1 (the truth simulator) and writes it as an
#      f32 drive (embedded/src/lib.rs has the layout);
#   2. replays it through the f32 Dual EKF on the host;
#   3. builds the bare-metal firmware (embedded/src/bin/firmware.rs) for a Cortex-M4F
#      (thumbv7em-none-eabihf, hard float) with the drive compiled in, and runs it under QEMU's
#      MPS2 AN386 board;
#   4. (after the drive format's own tests) fails unless the target prints the host's `result` lines exactly: the same steps, the
#      same fingerprint of every step's estimate, the same final bits.
# Prints the firmware's section sizes, its peak stack and its instructions per step.
# EMBEDDED_OPT=s builds the firmware at opt-level s instead of 3 (benches/run.sh measures both).
# Installs what it needs itself: the Rust target (rustup) and QEMU (Debian's qemu-system-arm,
# with apt-get as root or through passwordless sudo). Elsewhere, install qemu-system-arm
# yourself (or, knowingly, skip the check with DEKF_SKIP_EMBEDDED=1; CI does not).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export PATH="$HOME/.cargo/bin:$PATH"
export CARGO_TARGET_DIR="$ROOT/target/embedded"
TARGET=thumbv7em-none-eabihf
OUT="$ROOT/target/embedded-check"
mkdir -p "$OUT"

fail() { echo "error: embedded check: $*" >&2; exit 1; }
if [ "${DEKF_SKIP_EMBEDDED:-}" = 1 ]; then
  echo "embedded check SKIPPED (DEKF_SKIP_EMBEDDED=1): the Cortex-M4F replay did not run" >&2
  exit 0
fi
retry() { # tries a command three times
  local i
  for i in 1 2 3; do
    "$@" && return 0
    echo "embedded check: '$*' failed (try $i of 3)" >&2
    sleep 5
  done
  return 1
}

if ! rustup target list --installed | grep -qx "$TARGET"; then
  retry rustup target add "$TARGET" || fail "could not install the Rust target $TARGET"
fi

if ! command -v qemu-system-arm >/dev/null 2>&1; then
  if ! command -v apt-get >/dev/null 2>&1; then
    fail "qemu-system-arm is missing and there is no apt-get to install it: install QEMU's Arm system emulator"
  elif [ "$(id -u)" -eq 0 ]; then SUDO=()
  elif sudo -n true 2>/dev/null; then SUDO=(sudo -n)
  else
    fail "qemu-system-arm is missing and this user cannot install it (Debian: sudo apt-get install qemu-system-arm)"
  fi
  apt() { "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get "$@"; }
  apt install -y -q --no-install-recommends qemu-system-arm >"$OUT/apt.log" 2>&1 \
    || { apt update -q >>"$OUT/apt.log" 2>&1 \
      && retry apt install -y -q --no-install-recommends qemu-system-arm >>"$OUT/apt.log" 2>&1; } \
    || { tail -5 "$OUT/apt.log" >&2; fail "could not install qemu-system-arm (log: $OUT/apt.log)"; }
fi

cd embedded
cargo fmt -- --check
cargo clippy --profile host --locked --features host --lib --tests --bin host -- -D warnings
cargo test --profile host --locked --features host --lib
cargo build --profile host --locked --features host --bin host
HOST="$CARGO_TARGET_DIR/host/host"
SAMPLE="$ROOT/examples/sample.mcap"
"$HOST" drive "$SAMPLE" "$OUT/drive.bin"
"$HOST" replay "$OUT/drive.bin" >"$OUT/host.txt"
"$HOST" cli "$SAMPLE" >"$OUT/cli.txt"

export DEKF_DRIVE="$OUT/drive.bin"
OPT=${EMBEDDED_OPT:-3}
case "$OPT" in
  3) ;;
  s | z | 2) export CARGO_PROFILE_RELEASE_OPT_LEVEL="$OPT" CARGO_TARGET_DIR="$CARGO_TARGET_DIR-o$OPT" ;;
  *) fail "EMBEDDED_OPT must be 3, 2, s or z, not '$OPT'" ;;
esac
cargo clippy --release --locked --target "$TARGET" --features firmware --bin firmware -- -D warnings
cargo build --release --locked --target "$TARGET" --features firmware --bin firmware
FIRMWARE="$CARGO_TARGET_DIR/$TARGET/release/firmware"

# -icount shift=0: one guest instruction per virtual nanosecond (the firmware's instruction
# count); semihosting carries its output and its exit status.
rc=0
timeout 600 qemu-system-arm -cpu cortex-m4 -machine mps2-an386 -nographic -monitor none \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$FIRMWARE" \
  >"$OUT/target.txt" 2>"$OUT/target.err" || rc=$?
[ "$rc" -eq 0 ] || { cat "$OUT/target.txt" "$OUT/target.err" >&2; fail "the firmware exited with $rc under QEMU"; }
grep '^result ' "$OUT/target.txt" >"$OUT/target.result" || true
[ -s "$OUT/host.txt" ] || fail "the host replay printed nothing"
if ! diff -u "$OUT/host.txt" "$OUT/target.result"; then
  fail "the Cortex-M4F's estimates differ from the host's (diff above)"
fi
# The f32 replay's final parameters and steps against the target's.
awk '$1 == "result" && $2 == "steps" {print "cli steps", $3}
     $1 == "result" && $(NF-1) == "bits" && $2 !~ /^state/ {print "cli", $2, "bits", $NF}' \
  "$OUT/target.result" >"$OUT/target.cli"
[ "$(wc -l <"$OUT/cli.txt")" -eq 6 ] || fail "the f32 replay printed $(wc -l <"$OUT/cli.txt") lines, not 6"
if ! diff -u "$OUT/cli.txt" "$OUT/target.cli"; then
  fail "dekf replay --filter-precision f32 differs from the Cortex-M4F (diff above)"
fi
echo "the Cortex-M4F replay (opt-level $OPT) of examples/sample.mcap matches the host's and"
echo "dekf replay --filter-precision f32's bit for bit:"
sed 's/^/  /' "$OUT/host.txt"
grep '^target ' "$OUT/target.txt" | sed 's/^target /  target: /'
size -A "$FIRMWARE" | awk '$1 ~ /^\.(vector_table|text|rodata|data|bss)$/ {printf "  firmware %s: %d bytes\n", $1, $2}'
echo "  (the drive in .rodata: $(stat -c %s "$OUT/drive.bin") bytes)"
