#!/usr/bin/env bash
# Command 1: sets everything up and runs the main job (the default scene) into runs/<name>.
# Extra arguments go to `demfe run`, e.g. --output DIR or --set "Section/name=value".
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" "$root/build"
cd "$root"
exec "$root/build/apps/demfe" run "$root/apps/scenes/triaxial_default.prm" "$@"
