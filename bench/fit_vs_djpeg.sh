#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole `ptmkit fit` of 50 JPEGs of 2048x2048 (4 MP) against `djpeg` decoding the same photos in 2
# processes, measured alternately in one run (the target: fit <= 1.5x djpeg, at PTMKIT_SIMD=avx2,
# 2 threads). Makes the photos with `bench_fit --make-jpegs` when they are missing.
#   bench/fit_vs_djpeg.sh [BUILD_DIR [PHOTO_DIR [RUNS]]]
# Defaults: build/release, /tmp/ptmkit_fit_jpegs, 5 runs; PTMKIT_SIMD defaults to avx2 here.
# Prints each run's wall time and CPU seconds (user + sys of all its processes) for both, the
# ratios, then their min/median/max. The CPU-time ratio is the one a loaded machine disturbs less.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(cd "${1:-$ROOT/build/release}" && pwd)
DIR=${2:-/tmp/ptmkit_fit_jpegs}
RUNS=${3:-5}
export PTMKIT_SIMD=${PTMKIT_SIMD:-avx2}
PTMKIT=$BUILD/tools/ptmkit/ptmkit
BENCH_FIT=$BUILD/bench/bench_fit
command -v djpeg >/dev/null || { echo "djpeg not found (Debian: libjpeg-turbo-progs, scripts/deps)" >&2; exit 2; }
[[ -x $PTMKIT ]] || { echo "$PTMKIT not built" >&2; exit 2; }
if [[ ! -f $DIR/lights.lp || ! -f $DIR/photo_49.jpg ]]; then
  [[ -x $BENCH_FIT ]] || { echo "$BENCH_FIT not built (needed to make the photos)" >&2; exit 2; }
  "$BENCH_FIT" --make-jpegs "$DIR" >/dev/null
fi
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

# Times a command with bash's `time`: WALL seconds, CPU = user + sys of its process tree.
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
echo "photos: $DIR ($(ls "$DIR"/photo_*.jpg | wc -l) JPEGs, $(du -sh "$DIR" | cut -f1))   load: $(cut -d' ' -f1-3 /proc/loadavg)"
cd "$DIR"
walls=() cpus=()
printf "%4s %10s %10s %10s %10s %7s %7s\n" run "djpeg -P2" cpu fit cpu wall cpu
for ((i = 1; i <= RUNS; ++i)); do
  timed sh -c 'ls photo_*.jpg | xargs -P2 -n1 sh -c '\''djpeg "$0" > /dev/null'\'''
  djpeg_wall=$WALL djpeg_cpu=$CPU
  timed "$PTMKIT" fit "$DIR" --lp "$DIR/lights.lp" --format lrgb --threads 2 --quiet -o "$OUT/out.ptm"
  walls+=("$(ratio "$WALL" "$djpeg_wall")") cpus+=("$(ratio "$CPU" "$djpeg_cpu")")
  printf "%4d %9.3fs %9.3fs %9.3fs %9.3fs %6.2fx %6.2fx\n" "$i" "$djpeg_wall" "$djpeg_cpu" "$WALL" "$CPU" \
    "${walls[-1]}" "${cpus[-1]}"
done
echo "fit/djpeg wall: $(summary "${walls[@]}")"
echo "fit/djpeg cpu:  $(summary "${cpus[@]}")   (load after: $(cut -d' ' -f1-3 /proc/loadavg))"
