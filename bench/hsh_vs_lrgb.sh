#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole `ptmkit fit --format hsh` (order 2 and 3) of 50 JPEGs of 2048x2048 (4 MP) against the LRGB
# PTM fit of the same photos, measured alternately in one run, at each SIMD level asked for (the
# #30 targets: HSH wall <= 2.5x LRGB and <= 900 MB peak, 2 threads, at avx2 and at the best level).
# Makes the photos with `bench_fit --make-jpegs` when they are missing.
#   bench/hsh_vs_lrgb.sh [BUILD_DIR [PHOTO_DIR [RUNS [LEVELS]]]]
# Defaults: build/release, /tmp/ptmkit_fit_jpegs, 3 runs, "avx2 best" (best = PTMKIT_SIMD unset).
# Prints each run's wall time, CPU seconds (user + sys) and peak resident memory (GNU time's
# maximum RSS) for the three fits, the HSH/LRGB ratios, then their medians per level. The CPU-time
# ratio is the one a loaded machine disturbs less.
DEFAULT_RUNS=3
source "$(dirname "$0")/lib/fit_photos.sh" "$@"
LEVELS=${4:-avx2 best}

# A fit of the photos under GNU time: WALL, CPU seconds, PEAK MB.
fit() { timed_peak "$PTMKIT" fit "$DIR" --lp "$DIR/lights.lp" --threads 2 --quiet "$@"; }

print_machine
for level in $LEVELS; do
  if [[ $level == best ]]; then unset PTMKIT_SIMD; else export PTMKIT_SIMD=$level; fi
  print_simd
  printf "%4s %22s %22s %22s %13s %13s\n" run "lrgb wall/cpu/MB" "hsh2 wall/cpu/MB" "hsh3 wall/cpu/MB" "hsh2/lrgb" "hsh3/lrgb"
  w2=() c2=() w3=() c3=() m2=() m3=()
  for ((i = 1; i <= RUNS; ++i)); do
    fit --format lrgb -o "$OUT/out.ptm"; lw=$WALL lc=$CPU lm=$PEAK
    fit --format hsh --order 2 -o "$OUT/out2.rti"; hw2=$WALL hc2=$CPU hm2=$PEAK
    fit --format hsh --order 3 -o "$OUT/out3.rti"; hw3=$WALL hc3=$CPU hm3=$PEAK
    w2+=("$(ratio "$hw2" "$lw")") c2+=("$(ratio "$hc2" "$lc")") w3+=("$(ratio "$hw3" "$lw")") c3+=("$(ratio "$hc3" "$lc")")
    m2+=("$hm2") m3+=("$hm3")
    printf "%4d %8.2fs %6.2fs %5dM %8.2fs %6.2fs %5dM %8.2fs %6.2fs %5dM %5sx %5sx %5sx %5sx\n" "$i" "$lw" "$lc" "$lm" \
      "$hw2" "$hc2" "$hm2" "$hw3" "$hc3" "$hm3" "${w2[-1]}" "${c2[-1]}" "${w3[-1]}" "${c3[-1]}"
  done
  echo "median hsh2/lrgb: wall $(median "${w2[@]}")x cpu $(median "${c2[@]}")x peak $(median "${m2[@]}") MB;" \
       "hsh3/lrgb: wall $(median "${w3[@]}")x cpu $(median "${c3[@]}")x peak $(median "${m3[@]}") MB" \
       "  (load after: $(load))"
done
