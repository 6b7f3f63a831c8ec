#!/usr/bin/env bash
# rgnf synth: every case writes an input and a GT with the same faces; --list/--json report the
# suggested sigmas; the same seed gives the same bytes; errors are one line with exit 2 (3 for I/O).
#   bash test_synth.sh <rgnf binary> <shared dir>
source "$(dirname "$0")/common.sh"

run synth --list
[ "$rc" -eq 0 ] || fail "synth --list exit $rc: $err"
for c in sphere-bumps sphere-two-scale cube-bumps cube-engraved torus-ridges mesh-bumps; do
  [[ "$out" == *"$c"* ]] || fail "--list lacks $c"
done
run synth --list --json
[ "$rc" -eq 0 ] || fail "synth --list --json exit $rc"
json_check "$WORK/out" 'len(j["cases"]) >= 6' 'all(c["sigma_s"] > 0 and c["sigma_r"] > 0 for c in j["cases"])' \
  || fail "--list --json"

declare -A RES=([sphere-bumps]=3 [sphere-two-scale]=3 [cube-bumps]=16 [cube-engraved]=24 [torus-ridges]=48)
for c in "${!RES[@]}"; do
  run synth "$c" -o "$WORK/$c.obj" --gt "$WORK/$c-gt.ply" --resolution "${RES[$c]}" --json
  [ "$rc" -eq 0 ] || { fail "synth $c exit $rc: $err"; continue; }
  [ -z "$err" ] || fail "synth $c --json wrote to stderr: $err"
  json_check "$WORK/out" 'j["faces"] > 0' 'j["sigma_s"] > 0' 'j["texture_height"] > 0' \
    "j['name'] == '$c'" "j['resolution'] == ${RES[$c]}" || fail "synth $c JSON"
  # Same faces in both files: the info counts agree and compare says "same connectivity".
  run compare "$WORK/$c.obj" "$WORK/$c-gt.ply" --json
  [ "$rc" -eq 0 ] || fail "compare $c exit $rc: $err"
  json_check "$WORK/out" 'j["same_connectivity"]' 'j["normal_error_max_deg"] > 10' || fail "synth $c: input vs GT"
done

# Determinism and seeds.
run synth sphere-bumps -o "$WORK/a.ply" --resolution 3 --seed 5 -q
run synth sphere-bumps -o "$WORK/b.ply" --resolution 3 --seed 5 -q
run synth sphere-bumps -o "$WORK/c.ply" --resolution 3 --seed 6 -q
cmp -s "$WORK/a.ply" "$WORK/b.ply" || fail "same seed, different files"
cmp -s "$WORK/a.ply" "$WORK/c.ply" && fail "different seeds, same file"
run synth sphere-bumps -o "$WORK/n.ply" --resolution 3 --seed 5 --noise 0.3 -q
cmp -s "$WORK/a.ply" "$WORK/n.ply" && fail "--noise changed nothing"

# A real mesh with added texture.
FAN="$SHARED/meshes/fandisk.off"
if [ -f "$FAN" ]; then
  run synth mesh-bumps --base "$FAN" -o "$WORK/fan.ply" --gt "$WORK/fan-gt.ply" --json
  [ "$rc" -eq 0 ] || fail "synth mesh-bumps exit $rc: $err"
  json_check "$WORK/out" 'j["faces"] == 4 * 14454' 'j["resolution"] == 1' 'j["base"].endswith("fandisk.off")' || fail "mesh-bumps JSON"
  expect_error 2 "refusing to overwrite" synth mesh-bumps --base "$FAN" -o "$FAN"
else
  echo "skip: $FAN not found"
fi

# Errors: one line, exit codes, nothing written.
expect_error 2 "unknown case 'nope'" synth nope -o "$WORK/x.ply"
expect_error 2 "needs --base" synth mesh-bumps -o "$WORK/x.ply"
expect_error 2 "does not apply" synth cube-bumps --base "$WORK/a.ply" -o "$WORK/x.ply"
expect_error 2 "-o OUT is required" synth cube-bumps
expect_error 2 "name a case" synth -o "$WORK/x.ply"
expect_error 2 "unknown format" synth cube-bumps -o "$WORK/x.xyz"
expect_error 2 "noise" synth cube-bumps -o "$WORK/x.ply" --noise -1
expect_error 2 "resolution" synth cube-bumps -o "$WORK/x.ply" --resolution 2
expect_error 2 "same file" synth cube-bumps -o "$WORK/x.ply" --gt "$WORK/x.ply"
expect_error 3 "no folder" synth cube-bumps -o "$WORK/no/such/x.ply"
expect_error 3 "" synth mesh-bumps --base "$WORK/missing.off" -o "$WORK/x.ply"
[ -e "$WORK/x.ply" ] && fail "a failed synth left $WORK/x.ply"

# The bundled default mesh (README, quickstart) is exactly what its documented command makes.
BUNDLED="$(dirname "$0")/../../data/default_input.ply"
run synth cube-engraved -o "$WORK/default.ply" --seed 1
[ "$rc" -eq 0 ] || fail "synth cube-engraved exit $rc: $err"
cmp -s "$WORK/default.ply" "$BUNDLED" || fail "data/default_input.ply differs from 'rgnf synth cube-engraved --seed 1'"
finish
