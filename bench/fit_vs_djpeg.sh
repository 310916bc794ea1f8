#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole `ptmkit fit` of 50 JPEGs of 2048x2048 (4 MP) against `djpeg` decoding the same photos in 2
# processes, measured alternately in one run (the target: fit <= 1.5x djpeg, at PTMKIT_SIMD=avx2,
# 2 threads). Makes the photos with `bench_fit --make-jpegs` when they are missing.
#   bench/fit_vs_djpeg.sh [BUILD_DIR [PHOTO_DIR [RUNS]]]
# Defaults: build/release, /tmp/ptmkit_fit_jpegs, 5 runs; PTMKIT_SIMD defaults to avx2 here.
# Prints each run's wall time and CPU seconds (user + sys of all its processes) for both, the
# ratios, then their min/median/max. The CPU-time ratio is the one a loaded machine disturbs less.
DEFAULT_RUNS=5
source "$(dirname "$0")/lib/fit_photos.sh" "$@"
export PTMKIT_SIMD=${PTMKIT_SIMD:-avx2}
command -v djpeg >/dev/null || { echo "djpeg not found (Debian: libjpeg-turbo-progs, scripts/deps)" >&2; exit 2; }

print_machine
print_simd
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
echo "fit/djpeg cpu:  $(summary "${cpus[@]}")   (load after: $(load))"
