#!/usr/bin/env bash
# Command 2: sets everything up the same way and runs the whole test suite with ctest.
# Honours CI=true (no colour, no progress noise). Fails when any test fails.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" "$root/build"
cd "$root/build"
args=(--output-on-failure -j "$(nproc)")
if [ "${CI:-}" = "true" ]; then
  export CLICOLOR=0 GTEST_COLOR=no
  args+=(--no-tests=error)
fi
ctest "${args[@]}"
