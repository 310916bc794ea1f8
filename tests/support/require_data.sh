#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Usage: require_data.sh FILE COMMAND [ARGS...]
# Runs COMMAND when the real-data FILE exists; otherwise exits 77 (CTest's SKIP_RETURN_CODE), or 1
# when PTMKIT_REQUIRE_DATA=1 (CI: a data test must not quietly skip).
file=$1; shift
if [ ! -e "$file" ]; then
  echo "real test data '$file' not found: set PTMKIT_TEST_DATA to the shared data folder"
  [ "${PTMKIT_REQUIRE_DATA:-}" = 1 ] && exit 1
  exit 77
fi
exec "$@"
