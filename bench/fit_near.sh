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
DEFAULT_RUNS=5
source "$(dirname "$0")/lib/fit_photos.sh" "$@"
export PTMKIT_SIMD=${PTMKIT_SIMD:-avx2}

print_machine
print_simd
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
echo "near/directional cpu:  $(summary "${cpus[@]}")   (load after: $(load))"
