#!/usr/bin/env bash
# The README's before/after pictures, made with the CLI alone: a ground-truth case from `rgnf synth`,
# filtered as `rgnf filter` does by default for the case's suggested sigma_s / sigma_r, shown by
# `rgnf render` with one camera, plus the paper's Fig. 2 colour coding of the normal change.
#   bench/eval/readme_pictures.sh [OUT=docs/eval]
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-docs/eval}
RGNF=build/bin/rgnf
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
CASE=cube-engraved
"$RGNF" synth "$CASE" -o "$TMP/in.ply" --gt "$TMP/gt.ply" --json >"$TMP/case.json"
SIGMA_S=$(/usr/bin/python3 -c "import json,sys; print('%.3f' % json.load(open(sys.argv[1]))['sigma_s'])" "$TMP/case.json")
SIGMA_R=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['sigma_r'])" "$TMP/case.json")
"$RGNF" filter "$TMP/in.ply" -o "$TMP/out.ply" --sigma-s "$SIGMA_S" --sigma-r "$SIGMA_R" -q
common=(--size 640x480 --view 30,25 --frame-of "$TMP/gt.ply" -q)
"$RGNF" render "$TMP/in.ply" -o "$OUT/before.png" "${common[@]}" --title "input: $CASE"
"$RGNF" render "$TMP/out.ply" -o "$OUT/after.png" "${common[@]}" --title "rgnf sigma_s $SIGMA_S sigma_r $SIGMA_R"
"$RGNF" render "$TMP/out.ply" -o "$OUT/after_angle.png" "${common[@]}" --color angle-diff --reference "$TMP/in.ply" \
  --title "angle to the input normals"
echo "wrote $OUT/before.png, after.png, after_angle.png"
