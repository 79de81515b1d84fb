#!/usr/bin/env bash
# The dekf benchmark suite: criterion micro-benchmarks and peers, callgrind instruction
# counts, the no_std code size, the end-to-end replay throughput and the Python peer; writes
# benches/RESULTS.md. About 5-8 minutes on 2 cores (less when the builds are warm).
#
#   bash benches/run.sh            # everything
#   MEASURE_S=1 bash benches/run.sh  # shorter criterion measurement (default 2 s per bench)
#   SKIP_HOUR=1 bash benches/run.sh  # skip the one-hour replay
#   HOUR_RUNS=1 bash benches/run.sh  # one run of each one-hour replay (default 3, median)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export PATH="$HOME/.cargo/bin:$PATH"
OUT="$ROOT/target/bench-results"
DATA="$ROOT/target/bench"
mkdir -p "$OUT" "$DATA"
MEASURE_S=${MEASURE_S:-2}
step() { printf '\n== %s\n' "$*" >&2; }

step "machine"
{
  echo "nproc=$(nproc)"
  echo "cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "date=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "rustc=$(rustc --version)"
  echo "commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo '+dirty')"
  echo "load=$(cut -d' ' -f1-3 /proc/loadavg)"
} >"$OUT/machine.env"
cat "$OUT/machine.env" >&2

step "build (release: dekf, bench examples)"
cargo build --release --locked -p dekf-cli -p dekf-benches --examples --bins

step "criterion (warm-up 0.5 s, measurement ${MEASURE_S} s per benchmark)"
rm -rf "$ROOT/target/criterion/tire" "$ROOT/target/criterion/model" \
  "$ROOT/target/criterion/dual_step" "$ROOT/target/criterion/state_step"
cargo bench --locked -p dekf-benches -- --warm-up-time 0.5 --measurement-time "$MEASURE_S" \
  >"$OUT/criterion.log" 2>&1 || { tail -20 "$OUT/criterion.log" >&2; exit 1; }
grep -E 'time:|^[a-z_]+/' "$OUT/criterion.log" >&2 || true

step "callgrind: instructions per unit, (I(N2) - I(N1)) / (N2 - N1)"
CG="$OUT/callgrind"
rm -rf "$CG" && mkdir -p "$CG"
BIN="$ROOT/target/release/examples/instructions"
: >"$OUT/instructions.tsv"
count() { # precision case n -> instructions collected inside run_steps
  local f="$CG/$2.$1.$3.out"
  valgrind --tool=callgrind --toggle-collect='*run_steps*' --callgrind-out-file="$f" \
    "$BIN" "$1" "$2" "$3" >"$f.stdout" 2>"$f.log"
  grep -m1 '^summary:' "$f" | awk '{print $2}'
}
for prec in f32 f64; do
  for spec in dual_coupled:200:1200 dual_coupled_shared:200:1200 dual_independent:200:1200 \
    estimator_frozen:200:1200 \
    ekf:200:1200 typed_kalman:200:1200 typed_kalman_reuse:200:1200 naive_nalgebra:200:1200 \
    model_eval:1000:3000 linearize:500:1500 step_linearized:500:1500 \
    tire_pure:4000:12000 tire_combined:4000:12000; do
    IFS=: read -r name n1 n2 <<<"$spec"
    i1=$(count "$prec" "$name" "$n1")
    i2=$(count "$prec" "$name" "$n2")
    fails=$(awk '{print $4}' "$CG/$name.$prec.$n2.out.stdout")
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$prec" "$n1" "$i1" "$n2" "$i2" "$fails" \
      | tee -a "$OUT/instructions.tsv" >&2
  done
  callgrind_annotate --inclusive=no --threshold=99 "$CG/dual_coupled.$prec.1200.out" \
    >"$OUT/profile_dual_$prec.self.txt" 2>/dev/null || true
  callgrind_annotate --inclusive=yes --threshold=99 "$CG/dual_coupled.$prec.1200.out" \
    >"$OUT/profile_dual_$prec.inclusive.txt" 2>/dev/null || true
done

step "no_std code size (benches/nostd-size, f32: x86_64 and Cortex-M4F)"
: >"$OUT/size.tsv"
NSD="$ROOT/target/nostd-size"
# The Cortex-M4F's standard library (scripts/embedded.sh installs it too).
rustup target list --installed | grep -qx thumbv7em-none-eabihf \
  || rustup target add thumbv7em-none-eabihf >&2
for target in x86_64-unknown-linux-gnu thumbv7em-none-eabihf; do
  for profile in release release-size; do
    for feat in estimator model; do
      CARGO_TARGET_DIR="$NSD" cargo build --quiet --manifest-path benches/nostd-size/Cargo.toml \
        --target "$target" --profile "$profile" --no-default-features --features "$feat"
      lib="$NSD/$target/$profile/libdekf_nostd_size.a"
      tmp=$(mktemp -d)
      member=$(ar t "$lib" | grep '^dekf_nostd_size' | head -1)
      (cd "$tmp" && ar x "$lib" "$member")
      read -r text rodata < <(size -A "$tmp/$member" \
        | awk '$1 ~ /^\.text/ {t+=$2} $1 ~ /^\.rodata/ {r+=$2} END {print t+0, r+0}')
      nm -C --size-sort --defined-only "$tmp/$member" | grep -i ' [tT] ' \
        >"$OUT/size_${target}_${profile}_${feat}.nm.txt" || true
      printf '%s\t%s\t%s\t%s\t%s\n' "$target" "$profile" "$feat" "$text" "$rodata" \
        | tee -a "$OUT/size.tsv" >&2
      rm -rf "$tmp"
    done
  done
done

step "microcontroller: the estimator on a Cortex-M4F under QEMU (scripts/embedded.sh)"
bash scripts/embedded.sh >"$OUT/embedded_3.txt"
EMBEDDED_OPT=s bash scripts/embedded.sh >"$OUT/embedded_s.txt"
grep -h 'instructions_per_step\|stack_peak' "$OUT"/embedded_*.txt >&2

step "end to end: dekf replay"
DEKF="$ROOT/target/release/dekf"
SAMPLE="$ROOT/examples/sample.mcap"
SAMPLE_NOTE="bundled examples/sample.mcap"
if [ ! -f "$SAMPLE" ]; then
  SAMPLE="$DATA/dlc.mcap"
  SAMPLE_NOTE="no bundled examples/sample.mcap yet: a simulated DLC (dekf simulate --maneuver dlc --load load1)"
  "$DEKF" simulate --maneuver dlc --load load1 -o "$SAMPLE" >&2
fi
echo "$SAMPLE_NOTE" >"$OUT/sample_note.txt"
HOUR="$DATA/hour.mcap"
HOUR_BIN="$ROOT/target/release/examples/hour_log"
# Regenerated when missing or older than its generator (a changed simulator or log format).
if [ -z "${SKIP_HOUR:-}" ] && { [ ! -f "$HOUR" ] || [ "$HOUR_BIN" -nt "$HOUR" ]; }; then
  "$HOUR_BIN" "$HOUR" 3600 >&2
fi
: >"$OUT/replay.tsv"
replay() { # label log extra-args...
  local label=$1 log=$2
  shift 2
  local sum="$OUT/replay_$label.summary.json" tv="$OUT/replay_$label.time.txt"
  if [ -x /usr/bin/time ]; then
    /usr/bin/time -v "$DEKF" replay "$log" -o "$DATA/$label.out.mcap" --quiet \
      --summary-json "$sum" "$@" 2>"$tv"
    rss=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$tv")
    wall=$(awk '/Elapsed \(wall clock\)/ {print $NF}' "$tv")
  else
    "$DEKF" replay "$log" -o "$DATA/$label.out.mcap" --quiet --summary-json "$sum" "$@" &
    local pid=$! peak=0
    while kill -0 "$pid" 2>/dev/null; do
      v=$(awk '/VmHWM/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
      [ "${v:-0}" -gt "$peak" ] && peak=$v
      sleep 0.05
    done
    wait "$pid"
    rss=$peak
    wall=""
  fi
  printf '%s\t%s\t%s\t%s\t%s\n' "$label" "$log" "$rss" "$wall" "$sum" | tee -a "$OUT/replay.tsv" >&2
}
replay sample "$SAMPLE"
replay sample_outputs_only "$SAMPLE" --outputs-only
if [ -z "${SKIP_HOUR:-}" ]; then
  # The same with two model linearisations per step ([filter] linearization = "separate"; the
  # default is "shared").
  "$DEKF" config | sed 's/^linearization = "[a-z]*"/linearization = "separate"/' >"$OUT/separate.toml"
  grep -q '^linearization = "separate"' "$OUT/separate.toml"
  # The wall time of a replay varies by ~20 % between runs on a shared 2-core machine:
  # HOUR_RUNS runs of each, interleaved, and the report takes the median.
  for _ in $(seq "${HOUR_RUNS:-3}"); do
    replay hour "$HOUR"
    replay hour_separate "$HOUR" --vehicle "$OUT/separate.toml"
    # Without output compression (4x the disk).
    replay hour_nocomp "$HOUR" --compression none
  done
fi

step "Python peer (python/bench/speed.py)"
rm -f "$OUT/python_speed.json" "$OUT/python_speed.txt"
if [ -x "$ROOT/.venv/bin/python" ] && [ -f "$ROOT/python/bench/speed.py" ]; then
  if "$ROOT/.venv/bin/python" "$ROOT/python/bench/speed.py" --json "$OUT/python_speed.json" \
    >"$OUT/python_speed.txt" 2>"$OUT/python_speed.log"; then
    echo "python speed script done" >&2
  else
    echo "python speed script failed (see $OUT/python_speed.log)" >&2
  fi
else
  echo "skipped: .venv/bin/python or python/bench/speed.py missing" >&2
fi

step "RESULTS.md"
python3 benches/report.py "$OUT" "$ROOT/target/criterion" >benches/RESULTS.md
echo "wrote benches/RESULTS.md" >&2
