#!/usr/bin/env bash
# rgnf info: exit codes (0 ok, 2 bad input or arguments, 3 I/O), exactly one JSON object on stdout
# with the required keys and the MANIFEST counts, one clear stderr line on failure, nothing on stdout.
#   bash test_info.sh <rgnf binary> <shared dir>
source "$(dirname "$0")/common.sh"
HERE=$(cd "$(dirname "$0")" && pwd)
DATA="$HERE/../data"

# --- success: JSON keys and MANIFEST counts ---
MESH="$SHARED/meshes/bunny_tiny_npm.obj"
if [ -f "$MESH" ]; then
  run info --json "$MESH"
  [ "$rc" -eq 0 ] || fail "info --json exit $rc: $err"
  [ -z "$err" ] || fail "info --json wrote to stderr: $err"
  "$PY" - "$WORK/out" <<'EOF' || fail "JSON check"
import json, sys
text = open(sys.argv[1]).read()
obj, end = json.JSONDecoder().raw_decode(text)
assert text[end:].strip() == "", "more than one JSON object on stdout"
assert isinstance(obj, dict)
need = ["vertices", "faces", "boundary_edges", "nonmanifold_edges", "nonmanifold_vertices", "components",
        "degenerate_faces", "unreferenced_vertices", "mean_edge_length", "bbox_diagonal", "duplicate_faces",
        "inconsistent_edges", "euler_characteristic", "triangulated_polygons", "welded_vertices", "skipped"]
missing = [k for k in need if k not in obj]
assert not missing, "missing keys %s" % missing
assert (obj["vertices"], obj["faces"], obj["boundary_edges"], obj["nonmanifold_edges"], obj["components"]) == \
    (1839, 3674, 0, 0, 1), obj
assert obj["euler_characteristic"] == 2 and obj["genus"] == 0, obj
assert obj["mean_edge_length"] > 0 and obj["bbox_diagonal"] > obj["mean_edge_length"], obj
EOF
  run info "$MESH"
  [ "$rc" -eq 0 ] || fail "info (table) exit $rc: $err"
  [[ "$out" == *"vertices"*"1839"* ]] || fail "table lacks the vertex count: $out"
else
  echo "note: $MESH missing, skipping the shared-mesh checks"
fi

# Every shared mesh: counts as MANIFEST.md says.
if [ -f "$SHARED/meshes/MANIFEST.md" ]; then
  "$PY" - "$RGNF" "$SHARED/meshes" <<'EOF' || fail "MANIFEST counts"
import json, subprocess, sys
rgnf, d = sys.argv[1], sys.argv[2]
rows = [l for l in open(d + "/MANIFEST.md") if l.startswith("|")]
head = [c.strip() for c in rows[0].strip().strip("|").split("|")]
bad = 0
for l in rows[2:]:
    c = dict(zip(head, [x.strip() for x in l.strip().strip("|").split("|")]))
    p = subprocess.run([rgnf, "info", "--json", d + "/" + c["file"]], capture_output=True, text=True)
    j = json.loads(p.stdout)
    got = (j["vertices"], j["faces"], j["boundary_edges"], j["nonmanifold_edges"], j["components"])
    want = tuple(int(c[k]) for k in ("vertices", "faces", "boundary edges", "non-manifold edges", "components"))
    if p.returncode != 0 or got != want:
        print("  %s: got %s, MANIFEST %s" % (c["file"], got, want)); bad += 1
sys.exit(1 if bad else 0)
EOF
fi

# Genus of a closed CAD part (MANIFEST.md: "genus 22"); none for an open scan.
if [ -f "$SHARED/meshes/tr12j_cad.off" ]; then
  g=$("$RGNF" info --json "$SHARED/meshes/tr12j_cad.off" | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["genus"])')
  [ "$g" = "22" ] || fail "tr12j_cad.off genus $g, expected 22"
  g=$("$RGNF" info --json "$SHARED/meshes/julius_gt.obj" | "$PY" -c 'import json,sys; print(json.load(sys.stdin)["genus"])')
  [ "$g" = "None" ] || fail "julius_gt.obj (open) genus $g, expected null"
fi

# --- failures ---
expect_error 3 "cannot open" info --json "$WORK/missing.obj"
expect_error 3 "is a directory" info --json "$WORK"
mkdir "$WORK/dir.ply"
expect_error 3 "dir.ply: is a directory" info "$WORK/dir.ply"
: >"$WORK/empty.off"
expect_error 2 "read_off: $WORK/empty.off: empty file" info --json "$WORK/empty.off"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9001\n' >"$WORK/bad.obj"
expect_error 2 "read_obj: $WORK/bad.obj: line 5: face 1 references vertex 9001, file has 3 vertices" info --json "$WORK/bad.obj"
printf 'hello\n' >"$WORK/x.xyz"
expect_error 2 "unknown mesh format" info "$WORK/x.xyz"
# Argument errors.
"$RGNF" info >/dev/null 2>&1; [ $? -eq 2 ] || fail "info without a mesh: exit not 2"
"$RGNF" info a.obj b.obj >/dev/null 2>&1; [ $? -eq 2 ] || fail "info with two meshes: exit not 2"
"$RGNF" info --bogus a.obj >/dev/null 2>&1; [ $? -eq 2 ] || fail "info --bogus: exit not 2"

# The whole hostile corpus through the CLI: exit 2 and the expected message, every time.
n=0
while IFS=$'\t' read -r name expected; do
  case "$name" in '#'* | '' | normals_*) continue ;; esac
  expect_error 2 "$expected" info --json "$DATA/hostile/$name"
  n=$((n + 1))
done <"$DATA/hostile/EXPECTED.txt"
[ "$n" -gt 80 ] || fail "only $n hostile files checked"

if [ "$fails" -ne 0 ]; then
  echo "test_info: $fails failures"
  exit 1
fi
echo "test_info: all passed ($n hostile files)"
