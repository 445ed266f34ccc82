#!/usr/bin/env bash
# Embree 3 calibration of the rt closest-hit benchmark (see README.md next to this file).
#   benches/embree/run.sh            # 1M rays, 5 passes per Embree configuration
#   RAYS=200000 REPEATS=3 benches/embree/run.sh
# Installs libembree-dev if missing (needs root), builds the C driver, dumps the rooms and rays
# with rt/examples/dump_bench_rays.rs, runs Embree on them, then our ray_throughput example
# (wide8, wide and padded, best and median of REPEATS passes) on the same rooms and rays.
set -euo pipefail
cd "$(dirname "$0")/../.."
RAYS=${RAYS:-1000000}
REPEATS=${REPEATS:-5}
OUT=target/embree

if ! dpkg -s libembree-dev >/dev/null 2>&1; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y libembree-dev
fi
mkdir -p "$OUT"
cc -O3 -march=native -Wall -Wextra -o "$OUT/embree_bench" benches/embree/embree_bench.c -lembree3 -lm
cargo build --release -q -p rt --example dump_bench_rays --example ray_throughput

echo "== machine: $(nproc) CPUs, $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%FT%TZ)"
echo "== rt measured at $(git rev-parse --short HEAD)$(git diff --quiet -- rt || echo ", uncommitted rt changes (diff sha1 $(git diff -- rt | sha1sum | cut -c1-12)):") $(git diff --stat -- rt | tail -n1)"
for room in furnished clutter; do
    cargo run --release -q -p rt --example dump_bench_rays -- "$room" "$RAYS" "$OUT"
done
for room in furnished clutter; do
    echo "== $room, Embree ($(uptime | sed 's/.*load/load/'))"
    "$OUT/embree_bench" "$OUT/$room.bin" "$OUT/$room.t.bin" "$REPEATS"
    for mode in wide8 wide padded; do
        echo "== $room, ours: ray_throughput $mode, $REPEATS passes ($(uptime | sed 's/.*load/load/'))"
        ./target/release/examples/ray_throughput "$RAYS" "$mode" "$room" "$REPEATS"
    done
done
