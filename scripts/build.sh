#!/usr/bin/env bash
# Installs missing Debian packages, configures (Release, or $DEMFE_BUILD_TYPE) and builds.
# Usage: scripts/build.sh [BUILD_DIR]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${1:-$root/build}"
"$root/scripts/install_deps.sh"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE="${DEMFE_BUILD_TYPE:-Release}" \
  -DDEMFE_BUILD_TESTS=ON -DDEMFE_BUILD_BENCHMARKS=ON
cmake --build "$build_dir" -j "$(nproc)"
