# SPDX-License-Identifier: Apache-2.0
# Sourced by the whole-`ptmkit fit` benchmarks (bench/fit_vs_djpeg.sh, fit_near.sh, hsh_vs_lrgb.sh):
# their arguments, the photos, the timing helpers and the header lines, in one place.
#   source "$(dirname "$0")/lib/fit_photos.sh" "$@"   (BUILD_DIR PHOTO_DIR RUNS; DEFAULT_RUNS first)
# Sets ROOT, BUILD, DIR (default /tmp/ptmkit_fit_jpegs), RUNS, PTMKIT, OUT (a scratch folder removed
# at exit); makes the 50 JPEGs of 2048x2048 with `bench_fit --make-jpegs` when they are missing.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=$(cd "${1:-$ROOT/build/release}" && pwd)
DIR=${2:-/tmp/ptmkit_fit_jpegs}
RUNS=${3:-${DEFAULT_RUNS:-5}}
PTMKIT=$BUILD/tools/ptmkit/ptmkit
BENCH_FIT=$BUILD/bench/bench_fit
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
# As timed, under GNU time, adding PEAK: the maximum resident memory in MB.
timed_peak() {
  [[ -x /usr/bin/time ]] || { echo "/usr/bin/time not found (Debian: time)" >&2; exit 2; }
  local user sys kb
  /usr/bin/time -f '%e %U %S %M' -o "$OUT/time" "$@" >/dev/null 2>"$OUT/stderr" || { cat "$OUT/stderr" >&2; exit 1; }
  read -r WALL user sys kb <"$OUT/time"
  CPU=$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')
  PEAK=$((kb / 1024))
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
median() { printf "%s\n" "$@" | sort -g | sed -n "$((($# + 1) / 2))p"; }
# "min Ax  median Bx  max Cx" of the ratios given.
summary() {
  local sorted
  sorted=$(printf "%s\n" "$@" | sort -g)
  printf "min %.2fx  median %.2fx  max %.2fx" "$(echo "$sorted" | head -1)" \
    "$(echo "$sorted" | sed -n "$((($# + 1) / 2))p")" "$(echo "$sorted" | tail -1)"
}
load() { cut -d' ' -f1-3 /proc/loadavg; }
print_machine() {
  echo "cpu: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"
  echo "photos: $DIR ($(ls "$DIR"/photo_*.jpg | wc -l) JPEGs, $(du -sh "$DIR" | cut -f1))   load: $(load)"
}
print_simd() { echo "ptmkit $("$PTMKIT" --version | grep simd)   PTMKIT_SIMD=${PTMKIT_SIMD:-(unset)}"; }
