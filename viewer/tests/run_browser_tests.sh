#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# CTest entry of the browser tests (label "browser"):
#   run_browser_tests.sh PTMKIT VIEWER_FIXTURE WORKDIR WEB_FIXTURE [TEST.js ...]
# (default tests: browser.test.js, the 3D mode, and browser2d.test.js, the 2D mode)
# Skips (exit 77, CTest SKIP_RETURN_CODE) when Chromium, Node or the npm registry is missing.
# playwright-core is installed from npm into WORKDIR/npm (cached there); it drives the system's
# Chromium and never downloads a browser.
set -euo pipefail
SKIP=77
PTMKIT=$1 FIXTURE=$2 WORKDIR=$3 WEB_FIXTURE=$4
shift 4
HERE=$(cd "$(dirname "$0")" && pwd)
CHROMIUM=${PTMKIT_CHROMIUM:-/usr/bin/chromium}

if [[ ! -x "$CHROMIUM" ]]; then
  echo "SKIPPED: no Chromium at $CHROMIUM (Debian: apt-get install chromium; or set PTMKIT_CHROMIUM)"
  exit $SKIP
fi
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "SKIPPED: node/npm not found (Debian: apt-get install nodejs npm)"
  exit $SKIP
fi
if ! node -e 'process.exit(parseInt(process.versions.node) >= 18 ? 0 : 1)'; then
  echo "SKIPPED: node $(node --version) is older than 18 (needs DecompressionStream and node:test)"
  exit $SKIP
fi

mkdir -p "$WORKDIR/npm"
# The browser suites share WORKDIR: one installs at a time (ctest -j).
exec 9>"$WORKDIR/npm/.lock"
flock 9
cp "$HERE/package.json" "$WORKDIR/npm/package.json"
if [[ ! -f "$WORKDIR/npm/node_modules/playwright-core/package.json" ]]; then
  echo "installing playwright-core into $WORKDIR/npm (once)"
  if ! (cd "$WORKDIR/npm" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --no-audit --no-fund --no-package-lock \
        --loglevel=error >"$WORKDIR/npm/install.log" 2>&1); then
    cat "$WORKDIR/npm/install.log"
    echo "SKIPPED: npm install playwright-core failed (is the npm registry reachable?)"
    exit $SKIP
  fi
fi

flock -u 9
export PTMKIT="$PTMKIT" VIEWER_FIXTURE="$FIXTURE" VIEWER_WEB_FIXTURE="$WEB_FIXTURE" VIEWER_WORKDIR="$WORKDIR"
export PTMKIT_CHROMIUM="$CHROMIUM" NODE_PATH="$WORKDIR/npm/node_modules"
TESTS=("$@")
[[ ${#TESTS[@]} -gt 0 ]] || TESTS=(browser.test.js browser2d.test.js)
# VIEWER_TEST_PATTERN: only the tests whose names match (the long CTest entry).
exec node --test --test-reporter=spec ${VIEWER_TEST_PATTERN:+--test-name-pattern="$VIEWER_TEST_PATTERN"} "${TESTS[@]/#/$HERE/}"
