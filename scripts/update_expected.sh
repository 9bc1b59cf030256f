#!/usr/bin/env bash
# Regenerates the expected outputs of the app regression tests from the current build.
# Use only after an intended change of the numerics (DEM trajectories are chaotic: any change
# of round-off changes the history), and check the new values before committing them.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
demfe="$root/build/apps/demfe"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for name in compression_short oedometer_short triaxial_hydrostatic_short triaxial_hydrostatic_1MPa_short \
    triaxial_mesh_file_short triaxial_shear_short triaxial_crushing_increments_short triaxial_servo_cylinder_short triaxial_bonded_ball_short triaxial_cemented_short \
    oedometer_crushing_short creep_short \
    oedometer_cemented_short; do
  "$demfe" run "$root/tests/app/$name.prm" --output "$tmp/$name" > /dev/null
  cp "$tmp/$name/history.csv" "$root/tests/app/$name.expected.csv"
  # Stage files only where a test compares them (those that already have one).
  if [ -f "$root/tests/app/$name.stages.expected.csv" ]; then
    cp "$tmp/$name/stages.csv" "$root/tests/app/$name.stages.expected.csv"
  fi
  echo "updated tests/app/$name expected output"
done
