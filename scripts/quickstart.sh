#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: installs the packages, builds rgnf, and runs the main job
# (the rolling guidance normal filter and vertex update) on the bundled default mesh, writing the
# result, its filtered normals, a JSON report and before/after pictures into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
IN=data/default_input.ply
RGNF=build/bin/rgnf
echo "quickstart: filtering $IN"
"$RGNF" filter "$IN" -o out/default_filtered.ply --normals-out out/default_normals.txt --report out/default_report.json
if "$RGNF" render --help >/dev/null 2>&1; then
  "$RGNF" render "$IN" -o out/default_input.png
  "$RGNF" render out/default_filtered.ply -o out/default_filtered.png
fi
echo
echo "quickstart: done. Results in $(pwd)/out:"
ls -1 out/default_* | sed 's/^/  /'
