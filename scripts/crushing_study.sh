#!/usr/bin/env bash
# The crushing and creep experiments of the reference study (THESIS_REFERENCE §B, §C) as
# variants of the shipped scenes apps/scenes/oedometer_silica.prm and creep_silica.prm, each a
# list of --set overrides. Runs the named cases (all without arguments) one after the other
# into OUT (default runs/crushing_study), prints a table from each run's analysis.json and draws
# the compression lines of the oedometer cases in OUT/compression_lines.png.
#   scripts/crushing_study.sh [--out OUT] [--set S ...] [--check] [CASE ...]
# e.g. scripts/crushing_study.sh --set "Scene/threads=1" m2 m4
# (a --set applies to every case, after the case's own overrides; --check only reads each case's
# parameters with `demfe check` and fails if one is refused).
# Each case is a full oedometer to 30 MPa (minutes to an hour on one core); see
# docs/validation/compression.md and creep.md for the results measured.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
demfe="${DEMFE:-$root/build/apps/demfe}"  # DEMFE=path runs another build
out="$root/runs/crushing_study"
# shellcheck source=study_case.sh
source "$root/scripts/study_case.sh"
parse_study_args "$@"
[ -x "$demfe" ] || "$root/scripts/build.sh"

oed="$root/apps/scenes/oedometer_silica.prm"
creep="$root/apps/scenes/creep_silica.prm"
declare -A scene sets
add() { scene[$1]="$2"; sets[$1]="$3"; }
add reference        "$oed"   ""
add q0_80MPa         "$oed"   "Breakage/characteristic strength=80e6;Oedometer/stress increment=2e6;Oedometer/maximum stress=60e6"
add m1               "$oed"   "Breakage/weibull modulus=1"
add m2               "$oed"   "Breakage/weibull modulus=2"
add m4               "$oed"   "Breakage/weibull modulus=4"
add hardening_2_m    "$oed"   "Breakage/size hardening=2/m"
add hardening_1_2    "$oed"   "Breakage/size hardening=1/2"
add single           "$oed"   "Breakage/strength distribution=single"
add uniform_range    "$oed"   "Breakage/strength distribution=uniform range;Breakage/strength half range=15e6"
add uniform_cv       "$oed"   "Breakage/strength distribution=uniform cv;Breakage/strength coefficient of variation=0.3"
add fragments_3      "$oed"   "Breakage/fragments=3"
add fragments_4      "$oed"   "Breakage/fragments=4"
add comminution_05mm "$oed"   "Breakage/comminution limit=0.5e-3"
add graded           "$oed"   "Specimen/grading=continuous;Specimen/minimum diameter=1.3e-3;Specimen/uniformity coefficient=1.5"
# Each creep case creeps until its strengths have fallen by a factor of 1.6-2.4, as loading to
# 1.6-2.4 times the held stress would load them; those at 10 and 12 MPa are held just past their
# yield, those at 15 MPa on the compression line (docs/validation/creep.md).
add creep_15MPa_n10  "$creep" ""
add creep_10MPa_n10  "$creep" "Oedometer/maximum stress=10e6;Breakage/grading stresses=10e6;Creep/end time=1"
add creep_10MPa_n1   "$creep" "Oedometer/maximum stress=10e6;Breakage/grading stresses=10e6;Creep/slow crack exponent=1;Creep/end time=0.002371;Creep/steps per decade=8"
add creep_15MPa_n1   "$creep" "Creep/slow crack exponent=1;Creep/end time=0.001778;Creep/steps per decade=16"
add creep_15MPa_m2   "$creep" "Breakage/weibull modulus=2;Creep/end time=1"
# m = 4 grinds fragments to micrometre dust in its avalanches, which stops the run on its guards:
# it runs with a 20 um comminution limit and a step travel guard of 0.6 (creep.md).
add creep_12MPa_m4   "$creep" "Breakage/weibull modulus=4;Oedometer/maximum stress=12e6;Breakage/grading stresses=12e6;Creep/end time=0.1;Breakage/comminution limit=20e-6;Numerics/guard step travel=0.6"
order=(reference q0_80MPa m1 m2 m4 hardening_2_m hardening_1_2 single uniform_range uniform_cv
       fragments_3 fragments_4 comminution_05mm graded creep_15MPa_n10 creep_10MPa_n10
       creep_10MPa_n1 creep_15MPa_n1 creep_15MPa_m2 creep_12MPa_m4)
cases=("${study_cases[@]}")
[ ${#cases[@]} -gt 0 ] || cases=("${order[@]}")
for c in "${cases[@]}"; do
  [ -n "${scene[$c]+x}" ] || { echo "unknown case '$c'; cases: ${order[*]}" >&2; exit 2; }
done

if [ $check = 1 ]; then
  failed=0
  for c in "${cases[@]}"; do check_case "$demfe" "${scene[$c]}" "$c" "${sets[$c]}" "${common[@]}" || failed=1; done
  exit $failed
fi

mkdir -p "$out"
for c in "${cases[@]}"; do run_case "$demfe" "${scene[$c]}" "$out" "$c" "${sets[$c]}" "${common[@]}"; done

# The compression lines of the oedometer cases run so far, on one plot.
lines=()
for c in "${order[@]}"; do
  if [ "${scene[$c]}" = "$oed" ] && [ -f "$out/$c/stages.csv" ]; then lines+=("$c=$out/$c"); fi
done
if [ ${#lines[@]} -gt 0 ]; then
  /usr/bin/python3 "$root/scripts/plot_compression_lines.py" "$out/compression_lines.png" "${lines[@]}" > /dev/null
fi

/usr/bin/python3 - "$out" "${cases[@]}" <<'PY'
import json, os, sys
out, cases = sys.argv[1], sys.argv[2:]
print("%-18s %9s %9s %8s %8s %8s %8s %9s %8s" % ("case", "yield MPa", "log slope", "theory", "C_c",
                                                   "fractal", "creep", "particles", "wall s"))
for c in cases:
    try:
        a = json.load(open(os.path.join(out, c, "analysis.json")))
        s = json.load(open(os.path.join(out, c, "summary.json")))
    except OSError:
        print("%-18s (no result)" % c)
        continue
    comp, fr, cr = a.get("compression"), a.get("fractal"), a.get("creep")
    print("%-18s %9s %9s %8.3f %8s %8s %8s %9d %8.0f" % (
        c, "%.2f" % (comp["yield_stress_Pa"] / 1e6) if comp else "-",
        "%.3f" % comp["log_e_log_sigma"]["slope"] if comp else "-", -0.5 / a["hardening_exponent_b"],
        "%.3f" % comp["compression_index"] if comp else "-", "%.2f" % fr["dimension"] if fr else "-",
        "%.4f" % cr["slope"] if cr else "-", a["particles"], s["wall_s"]))
PY
