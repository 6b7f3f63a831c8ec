#!/usr/bin/env bash
# rgnf coating extract / apply: a mesh's own coating on its own base returns it (≤ 1e-6 of the
# diagonal), with both peelings; the target is peeled like the source; closest-point
# correspondence on a mesh with other face order; bad input.
#   bash test_coating.sh <rgnf binary> <shared dir>
set -euo pipefail
RGNF=$1
SHARED=$2
MESH=$SHARED/meshes/bunny_tiny_npm.obj
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -f "$MESH" ] || fail "missing shared mesh $MESH"
"$RGNF" --help 2>&1 | grep -q "^ *coating" || fail "rgnf coating is not registered"

export PYTHONPATH="$(cd "$(dirname "$0")" && pwd)" PYTHONDONTWRITEBYTECODE=1  # objtools.py

for PEEL in "--peel rgn --sigma-s 3" "--peel laplacian --laplacian-iterations 10"; do
  # shellcheck disable=SC2086
  "$RGNF" coating extract "$MESH" -o "$T/c.coating" $PEEL --base-out "$T/base.obj" --report "$T/ex.json" -q \
    || fail "extract $PEEL exited $?"
  "$RGNF" coating apply "$T/base.obj" "$T/c.coating" --target-is-base -o "$T/own.obj" --report "$T/ap.json" -q \
    || fail "apply ($PEEL) exited $?"
  python3 - "$MESH" "$T/own.obj" "$T/ex.json" "$T/ap.json" "$PEEL" <<'PY' || exit 1
import json, sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
e = o.maxdev(a, b) / o.diag(a)
print(f"own coating on own base ({sys.argv[5]}): max deviation {e:.3g} of the diagonal")
assert e <= 1e-6, e
ex, ap = json.load(open(sys.argv[3])), json.load(open(sys.argv[4]))
assert ex["command"] == "coating extract" and ex["displacement"]["normal_rms"] > 0
assert ap["correspondence"] == "vertex" and ap["target_is_base"] is True
for k in ("factorize_s", "solve_s", "total_s"):
    assert k in ap["timings"], k
PY
done

# Without --target-is-base the target is peeled the way the source was: applying the coating to the
# source itself returns the source (its base is the coating's base).
"$RGNF" coating extract "$MESH" -o "$T/c.coating" --sigma-s 3 -q || fail "extract exited $?"
"$RGNF" coating apply "$MESH" "$T/c.coating" -o "$T/self.obj" --base-out "$T/tbase.obj" -q || fail "apply exited $?"
python3 -c "
import sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
e = o.maxdev(a, b) / o.diag(a)
print(f'coating applied to its own source (peeled again): max deviation {e:.3g} of the diagonal')
assert e <= 1e-6, e" "$MESH" "$T/self.obj" || fail "self application"

# Other face order and corner rotation: not the coating's connectivity, so closest point; on the
# same surface every vertex finds itself and the result is the source again.
"$RGNF" coating extract "$MESH" -o "$T/c.coating" --sigma-s 3 --base-out "$T/base.obj" -q || fail "extract exited $?"
python3 - "$T/base.obj" "$T/perm.obj" <<'PY'
import sys, objtools as o
v, f = o.verts(sys.argv[1]), o.faces(sys.argv[1])
f = [[t[1], t[2], t[0]] for t in reversed(f)]
with open(sys.argv[2], "w") as out:
    out.writelines(f"v {p[0]!r} {p[1]!r} {p[2]!r}\n" for p in v)
    out.writelines(f"f {t[0]} {t[1]} {t[2]}\n" for t in f)
PY
"$RGNF" coating apply "$T/perm.obj" "$T/c.coating" --target-is-base -o "$T/perm_out.obj" --report "$T/perm.json" -q \
  || fail "closest-point apply exited $?"
python3 - "$MESH" "$T/perm_out.obj" "$T/perm.json" <<'PY' || exit 1
import json, sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
e = o.maxdev(a, b) / o.diag(a)
r = json.load(open(sys.argv[3]))
print(f"closest-point correspondence on the same surface: max deviation {e:.3g} of the diagonal")
assert r["correspondence"] == "closest", r["correspondence"]
assert abs(r["align_scale"] - 1) < 1e-9 and r["correspondence_max_distance"] < 1e-9
assert e <= 1e-6, e
PY

# Bad input.
set +e
"$RGNF" coating apply "$T/perm.obj" "$T/c.coating" --correspondence vertex -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "vertex correspondence with other faces: exit $rc"
grep -q "vertex correspondence" "$T/err" || fail "message: $(cat "$T/err")"
printf 'rgnf-coating 1\nvertices 3\nfaces 1\nend_header\n0 0 0\n' >"$T/bad.coating"
"$RGNF" coating apply "$MESH" "$T/bad.coating" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "malformed coating: exit $rc"
grep -q "bad.coating:" "$T/err" || fail "message lacks the file: $(cat "$T/err")"
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
"$RGNF" coating apply "$MESH" "$T/none.coating" -o "$T/x.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 3 ] || fail "missing coating: exit $rc"
"$RGNF" coating apply "$MESH" "$T/c.coating" -o "$T/x.obj" --anchor-weight 0 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "anchor weight 0: exit $rc"
"$RGNF" coating extract "$MESH" -o "$T/x.coating" --peel laplacian --laplacian-step 2 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "laplacian step 2: exit $rc"
"$RGNF" coating -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "no subcommand: exit $rc"
"$RGNF" coating extract "$MESH" -o "$MESH" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "overwriting the input: exit $rc"
set -e
echo "test_coating: all checks passed"
