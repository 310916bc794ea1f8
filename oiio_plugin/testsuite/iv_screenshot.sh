#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Opens a PTM in OpenImageIO's viewer `iv` on a virtual X screen (Xvfb), takes a screenshot and
# checks that it shows the relit image, pixel for pixel, as the core renders it.
#
#   iv_screenshot.sh <plugin-dir> <ptm_oiio_testtool> <work-dir> [file.ptm[?options]]
#
# Without a file, a synthetic 128x96 fixture is used (relit at light 0.5,0.3); a given file may
# carry the options light= and mode= in its name. The screenshot is
# read from Xvfb's own frame-buffer file (-fbdir), so neither xwd nor ImageMagick is needed;
# it is saved as <work-dir>/screenshot.png. Exit 0 pass, 1 fail, 77 skip (no Xvfb or iv).
# By hand:  oiio_plugin/testsuite/iv_screenshot.sh build/oiio-plugins \
#               build/oiio_plugin/testsuite/ptm_oiio_testtool /tmp/ivshot '../shared/data/ptm/tablet1.ptm?light=0.5,0.3'
set -eu
[ $# -ge 3 ] || { echo "usage: $0 <plugin-dir> <ptm_oiio_testtool> <work-dir> [file.ptm[?options]]" >&2; exit 2; }
plugins=$(cd "$1" && pwd)
testtool=$2
work=$3
here=$(cd "$(dirname "$0")" && pwd)
for tool in Xvfb iv oiiotool python3; do
  command -v "$tool" >/dev/null 2>&1 || { echo "SKIP: $tool not found"; exit 77; }
done

mkdir -p "$work/fixtures"
chmod 700 "$work"  # it is also iv's XDG_RUNTIME_DIR
rm -f "$work/display" "$work/Xvfb_screen0" "$work/screenshot.ppm" "$work/screenshot.png"
if [ $# -ge 4 ]; then
  image=$4
else
  "$testtool" fixtures "$work/fixtures"
  image="$work/fixtures/big.ptm?light=0.5,0.3"
fi
file=${image%%\?*}
option() { printf '%s' "$image" | sed -n "s/.*[?&]$1=\([^&]*\).*/\1/p"; }
light=$(option light)
mode=$(option mode)
# What the screen must show: the core's own relighting of the same file.
"$testtool" relight "$file" "${light:-0,0,1}" "${mode:-default}" "$work/expected.ppm"

xvfb_pid=
iv_pid=
cleanup() {
  [ -n "$iv_pid" ] && kill "$iv_pid" 2>/dev/null || true
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  wait 2>/dev/null || true
}
trap cleanup EXIT INT TERM

# -displayfd: Xvfb picks a free display number and writes it to fd 3 (no clash with other runs).
Xvfb -displayfd 3 -screen 0 1024x768x24 -fbdir "$work" -nolisten tcp 3>"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
i=0
while [ ! -s "$work/display" ]; do
  i=$((i + 1))
  [ $i -le 100 ] || { echo "FAIL: Xvfb did not start"; cat "$work/xvfb.log"; exit 1; }
  sleep 0.1
done
display=":$(cat "$work/display")"

OIIO_LIBRARY_PATH=$plugins DISPLAY=$display XDG_RUNTIME_DIR=$work iv -F "$image" >"$work/iv.log" 2>&1 &
iv_pid=$!

# iv needs a few seconds to start (longer on a loaded machine): poll the frame buffer.
status=1
i=0
while [ $i -lt 30 ]; do
  sleep 2
  i=$((i + 1))
  if ! kill -0 "$iv_pid" 2>/dev/null; then
    echo "FAIL: iv exited early"; cat "$work/iv.log"; exit 1
  fi
  if python3 "$here/screenshot_check.py" "$work/Xvfb_screen0" "$work/expected.ppm" "$work/screenshot.ppm" \
       >"$work/check.log" 2>&1; then
    status=0
    break
  fi
done
cat "$work/check.log"
oiiotool "$work/screenshot.ppm" -o "$work/screenshot.png" >/dev/null 2>&1 || true
[ $status -eq 0 ] && echo "PASS: iv shows $image (screenshot: $work/screenshot.png)" ||
  { echo "FAIL: the screenshot does not show the image (see $work/screenshot.png, $work/iv.log)"; cat "$work/iv.log"; }
exit $status
