#!/usr/bin/env python3
"""Byte-mutation fuzzing of `dekf replay` (or `dekf info`, `dekf calibrate-imu`) on a log:
never a panic, an abort, a hang or an output left behind by a failed run.

Each case mutates a copy of LOG in one of five ways (bit flips, random bytes, truncation, a run
of zero bytes, a run of bytes repeated in place, which shifts every record after it so that
lengths are read from the middle of data), runs the command on it with a 60 s limit and checks:
exit 0 or 1, no "panicked" on stderr, and after exit 1 no output file. A failing mutant is
kept next to the output directory as `bad-SEED-CASE.mcap` for a test to be written from it.
Deterministic for a seed. Standard library only.

    python3 tools/fuzz_replay.py LOG.mcap --seed 1 --cases 300 [--command info|calibrate-imu]
        [--dekf PATH] [--extra "--time-source header --csv /tmp/out.csv"]

Session 18 ran it on the bundled sample (JSON form, zstd), on an uncompressed copy (the JSON in
the clear), and on a ROS 2 log, compressed and not: 150 cases found 9 aborts (a corrupt record
length allocated; fixed in `dekf_cli::log::read`), then 2,100 cases none.
"""
import argparse
import os
import random
import subprocess
import sys
import tempfile


def mutate(data: bytes, rng: random.Random) -> tuple[str, bytes]:
    d = bytearray(data)
    kind = rng.choice(["flip", "byte", "trunc", "zero", "dup"])
    off = rng.randrange(len(d))
    if kind == "flip":
        for _ in range(rng.randint(1, 8)):
            o = rng.randrange(len(d))
            d[o] ^= 1 << rng.randrange(8)
    elif kind == "byte":
        for _ in range(rng.randint(1, 4)):
            d[rng.randrange(len(d))] = rng.randrange(256)
    elif kind == "trunc":
        d = d[:off]
    elif kind == "zero":
        n = rng.randint(1, 64)
        d[off:off + n] = bytes(min(n, len(d) - off))
    else:
        n = rng.randint(1, 200)
        d[off:off] = d[off:off + n]
    return f"{kind} at {off}", bytes(d)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=100)
    ap.add_argument("--command", choices=["replay", "info", "calibrate-imu"], default="replay")
    ap.add_argument("--dekf", default="target/release/dekf")
    ap.add_argument("--extra", default="", help="more arguments for the command, one string")
    a = ap.parse_args()
    src = open(a.log, "rb").read()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="dekf-fuzz-")
    bad = 0
    for case in range(a.cases):
        what, data = mutate(src, rng)
        inp, out = os.path.join(work, "in.mcap"), os.path.join(work, "out.mcap")
        open(inp, "wb").write(data)
        if os.path.exists(out):
            os.remove(out)
        cmd = {
            "info": [a.dekf, "info", inp],
            "calibrate-imu": [a.dekf, "calibrate-imu", inp, "--json", out, "--quiet"],
        }.get(a.command, [a.dekf, "replay", inp, "-o", out, "--quiet"])
        cmd += a.extra.split()
        try:
            r = subprocess.run(cmd, capture_output=True, timeout=60)
            err = r.stderr.decode(errors="replace")
            if r.returncode not in (0, 1) or "panicked" in err:
                problem = f"exit {r.returncode}: {err.strip().splitlines()[:1]}"
            elif r.returncode == 1 and os.path.exists(out):
                problem = "an output left behind by a failed run"
            else:
                problem = None
        except subprocess.TimeoutExpired:
            problem = "no exit within 60 s"
        if problem:
            bad += 1
            keep = os.path.join(work, f"bad-{a.seed}-{case}.mcap")
            open(keep, "wb").write(data)
            print(f"case {case} ({what}): {problem}; kept as {keep}")
    print(f"{a.cases} cases, {bad} bad ({a.command} on {a.log}, seed {a.seed})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
