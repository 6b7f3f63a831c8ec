#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: installs the packages, builds rgnf, and runs the main job
# (the rolling guidance normal filter and vertex update) on the bundled default mesh, writing the
# result, its filtered normals, a JSON report and before/after pictures into out/. The default mesh,
# data/default_input.ply, is `rgnf synth cube-engraved` (procedural: a cube with engraved text).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
IN=data/default_input.ply
RGNF=build/bin/rgnf
echo "quickstart: filtering $IN"
"$RGNF" filter "$IN" -o out/default_filtered.ply --normals-out out/default_normals.txt --report out/default_report.json
# Pictures with one camera: the input, the result, and the angle between them (the paper's Fig. 2).
common=(--size 800x600 --view 30,25 --frame-of "$IN" -q)
"$RGNF" render "$IN" -o out/default_input.png "${common[@]}" --title "input"
"$RGNF" render out/default_filtered.ply -o out/default_filtered.png "${common[@]}" --title "rgnf filter"
"$RGNF" render out/default_filtered.ply -o out/default_angle.png "${common[@]}" --color angle-diff --reference "$IN" \
  --title "angle to the input normals"
echo
echo "quickstart: done. Results in $(pwd)/out:"
ls -1 out/default_* | sed 's/^/  /'
