#!/usr/bin/env bash
# rgnf reconstruct: round trip with the input's own normals, report keys, Sun update, bad input.
#   bash test_reconstruct.sh <rgnf binary> <shared dir>
set -euo pipefail
RGNF=$1
SHARED=$2
MESH=$SHARED/meshes/bunny_tiny_npm.obj
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

if ! "$RGNF" --help 2>&1 | grep -q "^ *reconstruct"; then
  # The command registers itself only when mesh I/O (rgnf/io/mesh_io.h) is built in.
  echo "rgnf reconstruct is not built (no mesh I/O): nothing to test"
  exit 0
fi
[ -f "$MESH" ] || fail "missing shared mesh $MESH"

# Face normals of the OBJ, one "x y z" line per face (plain Python: no numpy needed).
python3 - "$MESH" "$T/own.txt" <<'EOF'
import math, sys
V, out = [], []
for line in open(sys.argv[1]):
    t = line.split()
    if not t: continue
    if t[0] == 'v': V.append([float(x) for x in t[1:4]])
    elif t[0] == 'f':
        i = [int(x.split('/')[0]) - 1 for x in t[1:4]]
        a, b, c = (V[k] for k in i)
        u = [b[j] - a[j] for j in range(3)]; w = [c[j] - a[j] for j in range(3)]
        n = [u[1]*w[2] - u[2]*w[1], u[2]*w[0] - u[0]*w[2], u[0]*w[1] - u[1]*w[0]]
        l = math.sqrt(sum(x * x for x in n)) or 1.0
        out.append('%.17g %.17g %.17g' % tuple(x / l for x in n))
open(sys.argv[2], 'w').write('\n'.join(out) + '\n')
EOF

# 1. λ = 0 with the input's own normals returns the input (≤ 1e-6 of the bounding-box diagonal).
"$RGNF" reconstruct "$MESH" --normals "$T/own.txt" -o "$T/back.obj" --lambda 0 --report "$T/r.json" --quiet \
  2>"$T/err" || fail "reconstruct exited $?"
[ -s "$T/err" ] && fail "--quiet still printed: $(cat "$T/err")"
python3 - "$MESH" "$T/back.obj" "$T/r.json" <<'EOF' || exit 1
import json, math, sys
def verts(p):
    return [[float(x) for x in l.split()[1:4]] for l in open(p) if l.startswith('v ')]
a, b = verts(sys.argv[1]), verts(sys.argv[2])
assert len(a) == len(b), f"vertex count {len(a)} vs {len(b)}"
lo = [min(v[j] for v in a) for j in range(3)]; hi = [max(v[j] for v in a) for j in range(3)]
diag = math.dist(lo, hi)
err = max(abs(p[j] - q[j]) for p, q in zip(a, b) for j in range(3))
assert err <= 1e-6 * diag, f"max deviation {err} > 1e-6 * {diag}"
r = json.load(open(sys.argv[3]))
for key in ("lambda", "flipped_faces", "update", "target", "vertices", "faces"):
    assert key in r, f"report lacks {key}"
for key in ("factorize_s", "solve_s", "write_s", "total_s"):
    assert key in r["timings"], f"report lacks timings.{key}"
assert r["lambda"] == 0 and r["flipped_faces"] == 0, r
assert r["faces"] == 3674, r["faces"]
fr = r["flip_repair"]  # own normals: nothing flipped, nothing to repair
assert fr["enabled"] and fr["flipped_before"] == 0 and fr["rounds"] == 0 and fr["limit"] >= 64, fr
EOF

# 2. The default (λ = 0.5) and the Sun update run, write meshes and count no flips for own normals.
"$RGNF" reconstruct "$MESH" --normals "$T/own.txt" -o "$T/half.obj" --report "$T/h.json" 2>"$T/err" \
  || fail "λ = 0.5 exited $?"
grep -q "factorise" "$T/err" || fail "no stage timings on stderr: $(cat "$T/err")"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['lambda']==0.5 and r['flipped_faces']==0, r" "$T/h.json"
"$RGNF" reconstruct "$MESH" --normals "$T/own.txt" -o "$T/sun.obj" --update sun --sun-iterations 5 --report "$T/s.json" -q \
  || fail "--update sun exited $?"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['update']=='sun' and r['sun_iterations']==5, r" "$T/s.json"
"$RGNF" reconstruct "$MESH" --normals "$T/own.txt" -o "$T/proj.obj" --target project --solver eigen -q \
  || fail "--target project --solver eigen exited $?"

# 3. Bad input: a clear one-line message and the documented exit codes.
set +e
head -n 10 "$T/own.txt" >"$T/short.txt"
"$RGNF" reconstruct "$MESH" --normals "$T/short.txt" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "wrong normal count: exit $rc, expected 2 ($(cat "$T/err"))"
"$RGNF" reconstruct "$MESH" --normals "$T/own.txt" -o "$T/x.obj" --lambda -1 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "negative lambda: exit $rc, expected 2"
grep -q "lambda" "$T/err" || fail "negative lambda: message does not name lambda: $(cat "$T/err")"
"$RGNF" reconstruct "$T/none.obj" --normals "$T/own.txt" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 3 ] || [ $rc -eq 2 ] || fail "missing input: exit $rc"
cp "$MESH" "$T/in.obj"
"$RGNF" reconstruct "$T/in.obj" --normals "$T/own.txt" -o "$T/in.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "overwriting the input: exit $rc, expected 2"
cmp -s "$MESH" "$T/in.obj" || fail "the input was overwritten"
set -e
echo "test_reconstruct: all checks passed"
