#!/usr/bin/env bash
# rgnf compare: zero errors for identical meshes, the JSON keys, positive errors for a textured
# input against its base, one-line errors.
#   bash test_compare.sh <rgnf binary> <shared dir>
source "$(dirname "$0")/common.sh"

run synth cube-bumps -o "$WORK/in.ply" --gt "$WORK/gt.ply" --resolution 16 -q
[ "$rc" -eq 0 ] || fail "synth exit $rc: $err"

run compare "$WORK/gt.ply" "$WORK/gt.ply" --json
[ "$rc" -eq 0 ] || fail "compare identical exit $rc: $err"
[ -z "$err" ] || fail "compare --json wrote to stderr: $err"
json_check "$WORK/out" \
  'all(k in j for k in ["normal_error_mean_deg", "normal_error_p95_deg", "normal_error_max_deg", "dist_to_gt_mean", "dist_to_gt_max", "dist_from_gt_mean", "dist_from_gt_max", "hausdorff", "volume_change", "flipped_faces", "dihedral_error_mean_deg", "dihedral_error_max_deg", "sharp_edges", "same_connectivity", "closed"])' \
  'j["normal_error_max_deg"] == 0 and j["hausdorff"] == 0 and j["volume_change"] == 0' \
  'j["sharp_edges"] == 12 * 16 and j["dihedral_error_mean_deg"] == 0 and j["closed"]' || fail "identical JSON"

run compare "$WORK/in.ply" "$WORK/gt.ply" --json
json_check "$WORK/out" 'j["normal_error_mean_deg"] > 1' 'j["hausdorff"] > 0.3' 'j["volume_change"] > 0' \
  'j["dihedral_error_mean_deg"] < 1e-9' 'j["flipped_faces"] == 0' || fail "textured vs base"

run compare "$WORK/in.ply" "$WORK/gt.ply"
[ "$rc" -eq 0 ] || fail "compare table exit $rc"
[[ "$out" == *"normal error"*"Hausdorff"*"volume change"*"flipped faces"*"dihedral"* ]] || fail "table: $out"

# Different connectivity: nearest-face matching, no dihedral error.
run convert "$WORK/gt.ply" "$WORK/gt.obj" -q
run synth cube-bumps -o "$WORK/other.ply" --resolution 12 -q
run compare "$WORK/other.ply" "$WORK/gt.obj" --json
[ "$rc" -eq 0 ] || fail "compare different connectivity exit $rc: $err"
json_check "$WORK/out" 'not j["same_connectivity"]' 'j["dihedral_error_mean_deg"] is None' || fail "different connectivity"

expect_error 3 "" compare "$WORK/missing.ply" "$WORK/gt.ply"
expect_error 2 "sharp_angle_deg" compare "$WORK/in.ply" "$WORK/gt.ply" --sharp-angle 0
printf 'not a mesh\n' >"$WORK/bad.obj"
expect_error 2 "" compare "$WORK/bad.obj" "$WORK/gt.ply"
finish
