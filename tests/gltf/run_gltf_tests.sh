#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# CTest entry of the glTF checks of `ptmkit material`:
#   run_gltf_tests.sh validate|three PTMKIT WORKDIR
# validate: the Khronos glTF-Validator on the material of $PTMKIT_TEST_DATA/ptm/tablet1.ptm and of a
#           tileable synthesis (.gltf and .glb): 0 errors, 0 warnings.
# three:    three.js's GLTFLoader renders them in headless Chromium; the screenshots are checked
#           against the maps (validate_three.mjs).
# Node packages come from npm into WORKDIR/npm (cached). Skips (77) without node, npm, Chromium
# (three) or the test data — unless PTMKIT_WITH_BROWSER=1 (CI), where a missing tool fails
# (and PTMKIT_REQUIRE_DATA=1, where missing data fails).
set -euo pipefail
MODE=$1 PTMKIT=$2 WORKDIR=$3
HERE=$(cd "$(dirname "$0")" && pwd)
SKIP=77
[[ "${PTMKIT_WITH_BROWSER:-0}" == 1 ]] && SKIP=1
CHROMIUM=${PTMKIT_CHROMIUM:-/usr/bin/chromium}
DATA=${PTMKIT_TEST_DATA:-$HERE/../../../shared/data}
TABLET="$DATA/ptm/tablet1.ptm"

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "SKIPPED: node/npm not found (Debian: apt-get install nodejs npm; scripts/deps with PTMKIT_WITH_BROWSER=1)"
  exit $SKIP
fi
if [[ ! -f "$TABLET" ]]; then
  echo "SKIPPED: no test data at $TABLET (set PTMKIT_TEST_DATA)"
  [[ "${PTMKIT_REQUIRE_DATA:-}" == 1 ]] && exit 1  # CI: a data test must not quietly skip
  exit 77
fi
if [[ $MODE == three && ! -x "$CHROMIUM" ]]; then
  echo "SKIPPED: no Chromium at $CHROMIUM (Debian: apt-get install chromium; or set PTMKIT_CHROMIUM)"
  exit $SKIP
fi

mkdir -p "$WORKDIR/npm"
cp "$HERE/package.json" "$WORKDIR/npm/package.json"
if [[ ! -f "$WORKDIR/npm/node_modules/gltf-validator/package.json" || ! -f "$WORKDIR/npm/node_modules/three/package.json" ]]; then
  echo "installing gltf-validator, three and playwright-core into $WORKDIR/npm (once)"
  if ! (cd "$WORKDIR/npm" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --no-audit --no-fund --no-package-lock \
        --loglevel=error >"$WORKDIR/npm/install.log" 2>&1); then
    cat "$WORKDIR/npm/install.log"
    echo "SKIPPED: npm install failed (is the npm registry reachable?)"
    exit $SKIP
  fi
fi

# The materials: the real tablet, and a tileable synthesis of it (also written by synth --material).
OUT="$WORKDIR/materials"
rm -rf "$OUT" && mkdir -p "$OUT"
"$PTMKIT" material "$TABLET" -o "$OUT/tablet.gltf" --quiet
"$PTMKIT" material "$TABLET" -o "$OUT/tablet.glb" --quiet
"$PTMKIT" synth "$TABLET" --size 160x160 --block 40 --tile --seed 3 -o "$OUT/tile.ptm" --material "$OUT/tile.gltf" --quiet
"$PTMKIT" material "$OUT/tile.ptm" --tile -o "$OUT/tile.glb" --quiet

export NODE_PATH="$WORKDIR/npm/node_modules" MATERIALS="$OUT" PTMKIT_CHROMIUM="$CHROMIUM"
if [[ $MODE == validate ]]; then
  exec node "$HERE/validate.mjs" "$OUT/tablet.gltf" "$OUT/tablet.glb" "$OUT/tile.gltf" "$OUT/tile.glb"
fi
exec node "$HERE/render_three.mjs" "$OUT/tablet.gltf" "$OUT/tile.glb"
