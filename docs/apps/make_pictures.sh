#!/usr/bin/env bash
# The pictures of docs/applications.md, made with `rgnf render` (headless) and the procedural cases of
# `rgnf synth`. Writes docs/apps/*.png and prints the figures the captions quote.
#   bash docs/apps/make_pictures.sh [build/bin/rgnf] [../shared]
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
RGNF=${1:-$ROOT/build/bin/rgnf}
SHARED=${2:-$ROOT/../shared}
for cmd in render synth edit decompose coating; do
  "$RGNF" --help 2>&1 | grep -q "^ *$cmd " || { echo "make_pictures: rgnf $cmd is not built (merge main first)" >&2; exit 77; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
R() { "$RGNF" render "$@" --size 640x480 -q; }
BUNNY=$SHARED/meshes/bunny_closed.obj

# Texture editing: t = 1 (input), 0, 2, -1 on the bunny (same camera for all).
"$RGNF" edit "$BUNNY" -o "$T/bunny.ply" --t 0,2,-1 --sigma-s 4 -q
R "$BUNNY" -o "$HERE/edit_input.png" --title "input (t = 1)"
for t in 0 2 m1; do
  R "$T/bunny_t$t.ply" -o "$HERE/edit_t$t.png" --frame-of "$BUNNY" --title "t = ${t/m/-}"
done

# ROI editing: two regions with their own t (exaggerate one, engrave the other).
# Balls of radius 0.35 about the vertices furthest along +z and along -x.
read -r S1 S2 < <(python3 - "$BUNNY" <<'PY'
import sys
V = [tuple(float(x) for x in l.split()[1:4]) for l in open(sys.argv[1]) if l.startswith('v ')]
a = max(V, key=lambda p: p[2]); b = min(V, key=lambda p: p[0])
print(",".join(map(repr, a)) + ",0.35", ",".join(map(repr, b)) + ",0.35")
PY
)
"$RGNF" edit "$BUNNY" -o "$T/roi.ply" --roi-sphere="$S1" --roi-sphere="$S2" --roi-t 2.5,-1 --sigma-s 4 \
  --report "$T/roi.json" -q
R "$T/roi.ply" -o "$HERE/roi.png" --frame-of "$BUNNY" --title "ROI: t = 2.5 and t = -1"
python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['runs'][0]['seam']; print('ROI seam:', s)" "$T/roi.json"

# Decomposition: four bases, then the finest layer boosted and the middle ones removed.
"$RGNF" decompose "$BUNNY" --sigma-s 2,4,8,16 -o "$T/dec" -q
for k in 1 2 3 4; do
  f=$(ls "$T"/dec_base${k}_s*.ply)
  R "$f" -o "$HERE/decompose_base$k.png" --frame-of "$BUNNY" --title "base at sigma_s = $(basename "$f" .ply | sed 's/.*_s//')"
done
"$RGNF" recompose "$T/dec.json" -o "$T/boost.ply" --gains 2.5,1,1,1 -q
"$RGNF" recompose "$T/dec.json" -o "$T/damp.ply" --gains 1,0,0,1 -q
R "$T/boost.ply" -o "$HERE/recompose_boost.png" --frame-of "$BUNNY" --title "gains 2.5,1,1,1"
R "$T/damp.ply" -o "$HERE/recompose_damp.png" --frame-of "$BUNNY" --title "gains 1,0,0,1"

# Coating: bumps peeled from a sphere, applied to a sharp-edged cube (other connectivity), RGN vs Laplacian peel.
"$RGNF" synth sphere-bumps -o "$T/sphere.obj" -q
"$RGNF" synth cube-bumps -o "$T/cube_bumpy.obj" --gt "$T/cube.obj" -q
for peel in rgn laplacian; do
  "$RGNF" coating extract "$T/sphere.obj" -o "$T/$peel.coating" --peel $peel --sigma-s 4 --lambda 0 -q
  "$RGNF" coating apply "$T/cube.obj" "$T/$peel.coating" -o "$T/coated_$peel.ply" --report "$T/$peel.json" -q
  R "$T/coated_$peel.ply" -o "$HERE/coating_$peel.png" --frame-of "$T/cube.obj" --title "coating, $peel peel"
done
R "$T/sphere.obj" -o "$HERE/coating_source.png" --title "source"
R "$T/cube.obj" -o "$HERE/coating_target.png" --title "target"
echo "pictures in $HERE"
