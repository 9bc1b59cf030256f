# Sourced by the study scripts: run_case DEMFE SCENE OUT NAME "A=1;B=2" [demfe args...] runs one
# case of a study, the scene with the case's ';'-separated --set overrides, then the extra
# arguments, into OUT/NAME (its console output in OUT/NAME.out); a failure is reported, not fatal.
run_case() {
  local demfe="$1" scene="$2" out="$3" name="$4" sets="$5"
  shift 5
  local args=() overrides o
  IFS=';' read -ra overrides <<< "$sets"
  for o in "${overrides[@]}"; do [ -n "$o" ] && args+=(--set "$o"); done
  args+=("$@" --set "Scene/name=$name")
  echo "== $name: ${sets:-(as shipped)} $*"
  "$demfe" run "$scene" --output "$out/$name" "${args[@]}" > "$out/$name.out" 2>&1 || echo "   failed: see $out/$name.out"
}
