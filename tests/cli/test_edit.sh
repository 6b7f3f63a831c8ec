#!/usr/bin/env bash
# rgnf edit: t = 1 with λ = 0 returns the input, t = 0 equals rgnf filter, t lists, ROI editing
# (outside vertices bit for bit, several regions with their own t, seam report), bad input.
#   bash test_edit.sh <rgnf binary> <shared dir>
set -euo pipefail
RGNF=$1
SHARED=$2
MESH=$SHARED/meshes/bunny_tiny_npm.obj
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -f "$MESH" ] || fail "missing shared mesh $MESH"
"$RGNF" --help 2>&1 | grep -q "^ *edit" || fail "rgnf edit is not registered"

export PYTHONPATH="$(cd "$(dirname "$0")" && pwd)" PYTHONDONTWRITEBYTECODE=1  # objtools.py

# 1. t = 1, λ = 0: the input comes back (≤ 1e-6 of the diagonal).
"$RGNF" edit "$MESH" -o "$T/keep.obj" --t 1 --lambda 0 -q || fail "t = 1 exited $?"
python3 - "$MESH" "$T/keep.obj" <<'PY' || exit 1
import sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
e = o.maxdev(a, b) / o.diag(a)
print(f"t = 1, lambda = 0: max deviation {e:.3g} of the diagonal")
assert e <= 1e-6, e
PY

# 2. t = 0 equals rgnf filter with the same flags (≤ 1e-12 of the diagonal); several t in one call.
for FLAGS in "--sigma-s 3 --lambda 0.5" "--sigma-s 4 --sigma-r 0.4 --lambda 0 --target rotate --backend exact"; do
  # shellcheck disable=SC2086
  "$RGNF" filter "$MESH" -o "$T/filter.obj" $FLAGS -q || fail "filter $FLAGS exited $?"
  # shellcheck disable=SC2086
  "$RGNF" edit "$MESH" -o "$T/edit.obj" --t 0,2,-1 $FLAGS --report "$T/edit.json" -q || fail "edit $FLAGS exited $?"
  for f in edit_t0.obj edit_t2.obj edit_tm1.obj; do [ -s "$T/$f" ] || fail "missing $f"; done
  python3 - "$MESH" "$T/filter.obj" "$T/edit_t0.obj" "$T/edit.json" <<'PY' || exit 1
import json, sys, objtools as o
a = o.verts(sys.argv[1])
e = o.maxdev(o.verts(sys.argv[2]), o.verts(sys.argv[3])) / o.diag(a)
print(f"t = 0 vs rgnf filter: max deviation {e:.3g} of the diagonal")
assert e <= 1e-12, e
r = json.load(open(sys.argv[4]))
assert r["command"] == "edit" and r["t"] == [0, 2, -1], r.get("t")
assert [x["t"] for x in r["runs"]] == [0, 2, -1]
for k in ("read_s", "filter_s", "factorize_s", "solve_s", "write_s", "total_s"):
    assert k in r["timings"], k
assert r["faces"] == 3674 and r["reconstruct"]["unknowns"] > 0
PY
done

# 3. ROI: a sphere region and a vertex-file region with their own t; outside vertices keep their bits.
python3 - "$MESH" "$T/region.txt" "$T/faces.txt" <<'PY'
import sys, objtools as o
v = o.verts(sys.argv[1])
c = v[100]
d = o.diag(v)
idx = [i for i, p in enumerate(v) if sum((p[j] - c[j]) ** 2 for j in range(3)) <= (0.2 * d) ** 2]
open(sys.argv[2], "w").write("# vertices near vertex 100\n" + "\n".join(map(str, idx)) + "\n")
open(sys.argv[3], "w").write(" ".join(str(f) for f in range(0, 400)) + "\n")
print(f"region: {len(idx)} vertices; sphere centre {c}")
open(sys.argv[2] + ".center", "w").write(",".join(repr(x) for x in v[1500]) + f",{0.15 * d!r}")
PY
SPHERE=$(cat "$T/region.txt.center")
"$RGNF" edit "$MESH" -o "$T/roi.obj" --roi-vertices "$T/region.txt" --roi-sphere "$SPHERE" --roi-t 2,-1 \
  --fixed-rings 2 --report "$T/roi.json" -q || fail "ROI edit exited $?"
python3 - "$MESH" "$T/roi.obj" "$T/roi.json" <<'PY' || exit 1
import json, sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
r = json.load(open(sys.argv[3]))
roi = r["roi"]
assert [g["source"] for g in roi["regions"]] == ["vertices", "sphere"], roi["regions"]
assert roi["fixed_rings"] == 2 and roi["free_vertices"] > 0
moved = sum(1 for p, q in zip(a, b) if p != q)
assert 0 < moved <= roi["free_vertices"], (moved, roi["free_vertices"])
run = r["runs"][0]
assert run["region_t"] == [2, -1]
s = run["seam"]
for k in ("seam_edges", "max_increase_deg", "max_dihedral_deg", "input_max_dihedral_deg", "inside_max_change_deg"):
    assert k in s, k
print(f"ROI: {moved} vertices moved of {roi['free_vertices']} free; seam: largest dihedral jump over the input "
      f"{s['max_increase_deg']:.2f} deg (rim max {s['max_dihedral_deg']:.2f}, input {s['input_max_dihedral_deg']:.2f})")
PY
# Every vertex that is not free keeps its exact coordinates: check against the region's complement.
python3 - "$MESH" "$T/roi.obj" "$T/region.txt" "$SPHERE" <<'PY' || exit 1
import sys, objtools as o
a, b = o.verts(sys.argv[1]), o.verts(sys.argv[2])
region = {int(x) for l in open(sys.argv[3]) if not l.startswith('#') for x in l.split()}
cx, cy, cz, rad = (float(x) for x in sys.argv[4].split(','))
region |= {i for i, p in enumerate(a) if (p[0]-cx)**2 + (p[1]-cy)**2 + (p[2]-cz)**2 <= rad * rad}
bad = [i for i, (p, q) in enumerate(zip(a, b)) if i not in region and p != q]
assert not bad, f"{len(bad)} vertices outside the regions moved, e.g. {bad[:5]}"
PY
# A face-index region and a t list over it.
"$RGNF" edit "$MESH" -o "$T/roif.obj" --roi-faces "$T/faces.txt" --t 0,3 --fixed-rings 1 --feather-rings 0 -q \
  || fail "face-region edit exited $?"
[ -s "$T/roif_t0.obj" ] && [ -s "$T/roif_t3.obj" ] || fail "face-region t list outputs missing"

# 4. Bad input: one-line messages and the documented exit codes.
set +e
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-vertices "$T/region.txt" --roi-t 1,2 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "--roi-t count mismatch: exit $rc"
grep -q "roi-t" "$T/err" || fail "message does not name --roi-t: $(cat "$T/err")"
printf '1 2\nthree\n' >"$T/bad.txt"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-vertices "$T/bad.txt" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "bad index file: exit $rc"
grep -q "bad.txt:2" "$T/err" || fail "message lacks file:line: $(cat "$T/err")"
[ "$(wc -l <"$T/err")" -eq 1 ] || fail "not one line: $(cat "$T/err")"
echo 99999 >"$T/range.txt"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-vertices "$T/range.txt" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "index out of range: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-vertices "$T/none.txt" -q 2>"$T/err"; rc=$?
[ $rc -eq 3 ] || fail "missing index file: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-sphere 100,100,100,0.01 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "empty sphere: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-sphere 1,2,x,3 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "bad sphere: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --t nan -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "t = nan: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --roi-t 2 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "--roi-t without regions: exit $rc"
"$RGNF" edit "$MESH" -o "$T/x.obj" --fixed-rings 3 --roi-sphere 0,0,0,1 -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "--fixed-rings 3: exit $rc"
cp "$MESH" "$T/in.obj"
"$RGNF" edit "$T/in.obj" -o "$T/in.obj" -q 2>"$T/err"; rc=$?
[ $rc -eq 2 ] || fail "overwriting the input: exit $rc"
cmp -s "$MESH" "$T/in.obj" || fail "the input was overwritten"
set -e
echo "test_edit: all checks passed"
