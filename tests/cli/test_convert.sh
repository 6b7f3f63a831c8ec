#!/usr/bin/env bash
# rgnf convert: every output format and encoding, exact round trips through the CLI, exit codes,
# one stderr line on failure, no output (and no temporary) file after a failure, input never
# overwritten.
#   bash test_convert.sh <rgnf binary> <shared dir>
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/common.sh"
DATA="$HERE/../data"

# expect_error CODE SUBSTRING OUTPUT ARGS... (replaces common.sh's): exit code, one stderr line with
# SUBSTRING, OUTPUT absent, no temporary file left in OUTPUT's folder.
expect_error() {
  local code=$1 sub=$2 output=$3
  shift 3
  run "$@"
  [ "$rc" -eq "$code" ] || fail "rgnf $*: exit $rc, expected $code (stderr: $err)"
  [ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "rgnf $*: stderr is not one line: $err"
  [[ "$err" == *"$sub"* ]] || fail "rgnf $*: stderr lacks '$sub': $err"
  [ -n "$output" ] && [ -e "$output" ] && fail "rgnf $*: left $output behind"
  if [ -n "$output" ] && [ -d "$(dirname "$output")" ] && ls "$(dirname "$output")" | grep -q '\.tmp-'; then
    fail "rgnf $*: left a temporary file"
  fi
}

SRC="$WORK/src.obj"
if [ -f "$SHARED/meshes/fandisk_gt.obj" ]; then
  cp "$SHARED/meshes/fandisk_gt.obj" "$SRC"  # has vn lines and f a//a faces
else
  printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n' >"$SRC"
fi
counts() { "$RGNF" info --json "$1" | /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["vertices"], j["faces"], j["boundary_edges"], j["nonmanifold_edges"], j["components"])'; }
want=$(counts "$SRC")

# --- every format and encoding ---
run convert -q "$SRC" "$WORK/a.obj" && [ "$rc" -eq 0 ] || fail "obj: $err"
[ -z "$err" ] || fail "convert -q printed: $err"
for enc in ascii binary_le binary_be; do
  run convert "$SRC" "$WORK/p_$enc.ply" --ply-format "$enc"
  [ "$rc" -eq 0 ] || fail "ply $enc: exit $rc $err"
  case $enc in
    ascii) fmt="format ascii 1.0" ;;
    binary_le) fmt="format binary_little_endian 1.0" ;;
    binary_be) fmt="format binary_big_endian 1.0" ;;
  esac
  head -c 200 "$WORK/p_$enc.ply" | grep -aq "$fmt" || fail "ply $enc: header lacks '$fmt'"
  [ "$(counts "$WORK/p_$enc.ply")" = "$want" ] || fail "ply $enc: counts differ"
done
run convert "$SRC" "$WORK/o.off"; [ "$rc" -eq 0 ] || fail "off: $err"
run convert "$SRC" "$WORK/s_ascii.stl" --stl-format ascii; [ "$rc" -eq 0 ] || fail "stl ascii: $err"
run convert "$SRC" "$WORK/s_bin.stl"; [ "$rc" -eq 0 ] || fail "stl binary: $err"
head -c 5 "$WORK/s_ascii.stl" | grep -q solid || fail "ascii STL does not start with solid"
head -c 5 "$WORK/s_bin.stl" | grep -q solid && fail "binary STL starts with solid"
for f in "$WORK/o.off" "$WORK/a.obj"; do [ "$(counts "$f")" = "$want" ] || fail "$f: counts differ"; done
# Exact round trips: OBJ -> X -> OBJ gives the same bytes as OBJ -> OBJ (the writer is deterministic).
for f in p_ascii.ply p_binary_le.ply p_binary_be.ply o.off; do
  run convert -q "$WORK/$f" "$WORK/back_$f.obj"
  cmp -s "$WORK/a.obj" "$WORK/back_$f.obj" || fail "OBJ -> $f -> OBJ is not exact"
done
# Uppercase extension.
run convert -q "$SRC" "$WORK/UP.PLY"; [ "$rc" -eq 0 ] && [ -f "$WORK/UP.PLY" ] || fail "uppercase extension: $err"
# Overwriting an existing output replaces it.
run convert -q "$WORK/o.off" "$WORK/p_ascii.ply" --ply-format binary_le
head -c 200 "$WORK/p_ascii.ply" | grep -aq "binary_little_endian" || fail "existing output not replaced"

# --- failures: nothing left behind ---
expect_error 3 "cannot open" "$WORK/f1.ply" convert "$WORK/missing.obj" "$WORK/f1.ply"
expect_error 3 "is a directory" "$WORK/f2.ply" convert "$WORK" "$WORK/f2.ply"
expect_error 2 "face 0 references vertex 4, file has 3 vertices" "$WORK/f3.ply" \
  convert "$DATA/hostile/obj_index_out_of_range.obj" "$WORK/f3.ply"
expect_error 2 "non-finite" "$WORK/f4.stl" convert "$DATA/hostile/ply_nan_binary.ply" "$WORK/f4.stl"
expect_error 2 "unknown output format" "$WORK/f5.xyz" convert "$SRC" "$WORK/f5.xyz"
expect_error 3 "cannot create $WORK/nodir/f6.obj" "$WORK/nodir/f6.obj" convert "$SRC" "$WORK/nodir/f6.obj"
# Argument errors come from CLI11 (main.cpp): exit 2, the first line names the option, no file.
for bad in "--ply-format binary f7.ply" "--stl-format text f8.stl"; do
  set -- $bad
  run convert "$SRC" "$WORK/$3" "$1" "$2"
  [ "$rc" -eq 2 ] || fail "convert $bad: exit $rc"
  head -n 1 "$WORK/err" | grep -q -- "$1" || fail "convert $bad: first stderr line does not name $1: $err"
  [ -e "$WORK/$3" ] && fail "convert $bad: wrote $3"
done
"$RGNF" convert "$SRC" >/dev/null 2>&1; [ $? -eq 2 ] || fail "convert with one argument: exit not 2"

# --- the input is never overwritten, however it is spelled ---
before=$(md5sum <"$SRC")
expect_error 2 "refusing to overwrite the input" "" convert "$SRC" "$SRC"
(cd "$WORK" && "$RGNF" convert src.obj ./src.obj >/dev/null 2>"$WORK/err"); rc=$?
grep -q "refusing to overwrite the input" "$WORK/err" || fail "convert src.obj ./src.obj: $(cat "$WORK/err")"
[ "$rc" -eq 2 ] || fail "convert src.obj ./src.obj: exit $rc"
ln -s "$SRC" "$WORK/link.obj"
expect_error 2 "refusing to overwrite the input" "" convert "$WORK/link.obj" "$SRC"
expect_error 2 "refusing to overwrite the input" "" convert "$SRC" "$WORK/link.obj"
[ "$(md5sum <"$SRC")" = "$before" ] || fail "the input was changed"
[ -L "$WORK/link.obj" ] || fail "the symlink to the input was replaced"

finish
