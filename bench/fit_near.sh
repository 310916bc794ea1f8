#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole `ptmkit fit` of 50 JPEGs of 2048x2048 (4 MP) with near lights (--dome-radius 1.5: every
# pixel its own direction and 1/d² correction) against the directional fit of the same photos,
# measured alternately in one run (the target: near <= 1.3x directional, at
# PTMKIT_SIMD=avx2, 2 threads). Makes the photos with `bench_fit --make-jpegs` when missing.
#   bench/fit_near.sh [BUILD_DIR [PHOTO_DIR [RUNS]]]
# Defaults: build/release, /tmp/ptmkit_fit_jpegs, 5 runs; PTMKIT_SIMD defaults to avx2 here.
# Prints each run's wall and CPU seconds (user + sys) for both, the ratios and their
# min/median/max. The CPU-time ratio is the one a loaded machine disturbs less.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(cd "${1:-$ROOT/build/release}" && pwd)
DIR=${2:-/tmp/ptmkit_fit_jpegs}
RUNS=${3:-5}
export PTMKIT_SIMD=${PTMKIT_SIMD:-avx2}
PTMKIT=$BUILD/tools/ptmkit/ptmkit
BENCH_FIT=$BUILD/bench/bench_fit
[[ -x $PTMKIT ]] || { echo "$PTMKIT not built" >&2; exit 2; }
if [[ ! -f $DIR/lights.lp || ! -f $DIR/photo_49.jpg ]]; then
  [[ -x $BENCH_FIT ]] || { echo "$BENCH_FIT not built (needed to make the photos)" >&2; exit 2; }
  "$BENCH_FIT" --make-jpegs "$DIR" >/dev/null
fi
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

timed() {
  local t user sys
  t=$( { TIMEFORMAT='%R %U %S'; time "$@" >/dev/null 2>"$OUT/stderr"; } 2>&1 ) || { cat "$OUT/stderr" >&2; exit 1; }
  read -r WALL user sys <<<"$t"
  CPU=$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { print a / b }'; }
summary() {
  local sorted
  sorted=$(printf "%s\n" "$@" | sort -g)
  printf "min %.2fx  median %.2fx  max %.2fx" "$(echo "$sorted" | head -1)" \
    "$(echo "$sorted" | sed -n "$((($# + 1) / 2))p")" "$(echo "$sorted" | tail -1)"
}

echo "cpu: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
echo "ptmkit $("$PTMKIT" --version | grep simd)   PTMKIT_SIMD=$PTMKIT_SIMD"
echo "photos: $DIR ($(ls "$DIR"/photo_*.jpg | wc -l) JPEGs)   load: $(cut -d' ' -f1-3 /proc/loadavg)"
walls=() cpus=()
printf "%4s %10s %10s %10s %10s %7s %7s\n" run directional cpu near cpu wall cpu
for ((i = 1; i <= RUNS; ++i)); do
  timed "$PTMKIT" fit "$DIR" --lp "$DIR/lights.lp" --format lrgb --threads 2 --quiet -o "$OUT/directional.ptm"
  d_wall=$WALL d_cpu=$CPU
  timed "$PTMKIT" fit "$DIR" --lp "$DIR/lights.lp" --dome-radius 1.5 --format lrgb --threads 2 --quiet -o "$OUT/near.ptm"
  walls+=("$(ratio "$WALL" "$d_wall")") cpus+=("$(ratio "$CPU" "$d_cpu")")
  printf "%4d %9.3fs %9.3fs %9.3fs %9.3fs %6.2fx %6.2fx\n" "$i" "$d_wall" "$d_cpu" "$WALL" "$CPU" "${walls[-1]}" "${cpus[-1]}"
done
echo "near/directional wall: $(summary "${walls[@]}")"
echo "near/directional cpu:  $(summary "${cpus[@]}")   (load after: $(cut -d' ' -f1-3 /proc/loadavg))"
