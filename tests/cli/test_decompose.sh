#!/usr/bin/env bash
# rgnf decompose / recompose: unit gains reproduce the input (≤ 1e-9 of the diagonal), files and
# manifest, gains, a moved decomposition, bad input.
#   bash test_decompose.sh <rgnf binary> <shared dir>
set -euo pipefail
RGNF=$1
SHARED=$2
MESH=$SHARED/meshes/bunny_tiny_npm.obj
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -f "$MESH" ] || fail "missing shared mesh $MESH"
"$RGNF" --help 2>&1 | grep -q "^ *decompose" || fail "rgnf decompose is not registered"

export PYTHONPATH="$(cd "$(dirname "$0")" && pwd)" PYTHONDONTWRITEBYTECODE=1  # objtools.py

mkdir "$T/d"
"$RGNF" decompose "$MESH" --sigma-s 2,4,8 -o "$T/d/bunny" --format obj --report "$T/dec.json" -q \
  || fail "decompose exited $?"
for f in bunny.json bunny_base1_s2.obj bunny_base2_s4.obj bunny_base3_s8.obj bunny_detail1.txt bunny_detail2.txt \
         bunny_detail3.txt; do
  [ -s "$T/d/$f" ] || fail "missing $f"
done
"$RGNF" recompose "$T/d/bunny.json" -o "$T/back.obj" --report "$T/rec.json" -q || fail "recompose exited $?"
python3 - "$MESH" "$T/back.obj" "$T/dec.json" "$T/rec.json" <<'PY' || exit 1
import json, sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
e = o.maxdev(a, b) / o.diag(a)
print(f"decompose + recompose with unit gains: max deviation {e:.3g} of the diagonal")
assert e <= 1e-9, e
d = json.load(open(sys.argv[3]))
assert [l["sigma_s"] for l in d["layers"]] == [2, 4, 8], d["layers"]
assert d["command"] == "decompose" and d["faces"] == 3674
r = json.load(open(sys.argv[4]))
assert r["gains"] == [1, 1, 1], r["gains"]
PY

# The finest base plus the finest detail is the input too (each layer is a plain difference).
python3 - "$MESH" "$T/d/bunny_base1_s2.obj" "$T/d/bunny_detail1.txt" <<'PY' || exit 1
import sys, objtools as o
a, base = o.verts(sys.argv[1]), o.verts(sys.argv[2])
det = [tuple(float(x) for x in l.split()) for l in open(sys.argv[3]) if l.strip()]
s = [tuple(p[j] + q[j] for j in range(3)) for p, q in zip(base, det)]
assert o.maxdev(a, s) <= 1e-12 * o.diag(a)
PY

# Gains: 0 on every layer gives the coarsest base; a moved folder still recomposes.
"$RGNF" recompose "$T/d/bunny.json" -o "$T/coarse.obj" --gains 0 -q || fail "--gains 0 exited $?"
python3 -c "
import sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
assert o.maxdev(a, b) <= 1e-12 * o.diag(a)" "$T/d/bunny_base3_s8.obj" "$T/coarse.obj" || fail "gain 0 is not the base"
"$RGNF" recompose "$T/d/bunny.json" -o "$T/boost.obj" --gains 2,1,1 -q || fail "--gains 2,1,1 exited $?"
mv "$T/d" "$T/moved"
"$RGNF" recompose "$T/moved/bunny.json" -o "$T/back2.obj" -q || fail "recompose of a moved folder exited $?"
cmp -s "$T/back.obj" "$T/back2.obj" || fail "moved decomposition recomposes differently"
"$RGNF" decompose "$MESH" --sigma-s 3 -o "$T/one" -q || fail "one scale (ply) exited $?"
[ -s "$T/one_base1_s3.ply" ] || fail "ply base missing"
"$RGNF" recompose "$T/one.json" -o "$T/one_back.obj" -q || fail "ply recompose exited $?"
python3 -c "
import sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
assert o.maxdev(a, b) <= 1e-9 * o.diag(a)" "$MESH" "$T/one_back.obj" || fail "ply round trip"

# Bad input.
set +e
"$RGNF" recompose "$T/moved/bunny.json" -o "$T/x.obj" --gains 1,1 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "wrong gain count: exit $rc"
grep -q "gains" "$T/err" || fail "message does not name the gains: $(cat "$T/err")"
"$RGNF" decompose "$MESH" --sigma-s 4,2 -o "$T/y" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "decreasing scales: exit $rc"
grep -q "increasing" "$T/err" || fail "message: $(cat "$T/err")"
echo '{"format": "something else"}' >"$T/bad.json"
"$RGNF" recompose "$T/bad.json" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "bad manifest: exit $rc"
echo 'not json' >"$T/bad2.json"
"$RGNF" recompose "$T/bad2.json" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "not JSON: exit $rc"
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
"$RGNF" recompose "$T/none.json" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 3 ] || fail "missing manifest: exit $rc"
rm "$T/moved/bunny_detail2.txt"
"$RGNF" recompose "$T/moved/bunny.json" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 3 ] || fail "missing layer: exit $rc"
set -e
echo "test_decompose: all checks passed"
