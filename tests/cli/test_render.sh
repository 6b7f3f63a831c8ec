#!/usr/bin/env bash
# rgnf render: writes a PNG of the requested size, headless and deterministically; the colour
# modes need a reference with the same faces; one-line errors.
#   bash test_render.sh <rgnf binary> <shared dir>
source "$(dirname "$0")/common.sh"

run synth sphere-bumps -o "$WORK/in.ply" --gt "$WORK/gt.ply" --resolution 3 -q
png_size() { "$PY" -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); assert d[:8]==b'\x89PNG\r\n\x1a\n'; print('%dx%d' % struct.unpack('>II', d[16:24]))" "$1"; }

run render "$WORK/in.ply" -o "$WORK/a.png" --size 160x120 --json
[ "$rc" -eq 0 ] || fail "render exit $rc: $err"
json_check "$WORK/out" 'j["width"] == 160 and j["height"] == 120' || fail "render JSON"
[ "$(png_size "$WORK/a.png")" = "160x120" ] || fail "PNG size $(png_size "$WORK/a.png")"
run render "$WORK/in.ply" -o "$WORK/b.png" --size 160x120 -q
cmp -s "$WORK/a.png" "$WORK/b.png" || fail "two renders differ"
run render "$WORK/in.ply" -o "$WORK/c.png" --size 160x120 --view 90,10 --shading flat --no-ao --supersample 1 --zoom 1.5 --title hello -q
[ "$rc" -eq 0 ] || fail "render with options exit $rc: $err"
cmp -s "$WORK/a.png" "$WORK/c.png" && fail "options changed nothing"

run render "$WORK/gt.ply" -o "$WORK/d.png" --size 160x120 --color angle-diff --reference "$WORK/in.ply" --json
[ "$rc" -eq 0 ] || fail "angle-diff exit $rc: $err"
json_check "$WORK/out" 'j["max_angle_deg"] > 0' 'j["mean_angle_deg"] > 0' || fail "angle-diff JSON"
run render "$WORK/gt.ply" -o "$WORK/e.png" --size 160x120 --color flips --reference "$WORK/in.ply" --json
json_check "$WORK/out" 'j["flipped_faces"] == 0' || fail "flips JSON"
run render "$WORK/gt.ply" -o "$WORK/f.png" --size 160x120 --frame-of "$WORK/in.ply" -q
[ "$rc" -eq 0 ] || fail "--frame-of exit $rc: $err"

run synth sphere-bumps -o "$WORK/small.ply" --resolution 2 -q
expect_error 2 "same faces" render "$WORK/gt.ply" -o "$WORK/x.png" --color angle-diff --reference "$WORK/small.ply"
expect_error 2 "needs exactly one" render "$WORK/gt.ply" -o "$WORK/x.png" --color flips
expect_error 2 "need --color" render "$WORK/gt.ply" -o "$WORK/x.png" --reference "$WORK/in.ply"
expect_error 2 "--size" render "$WORK/gt.ply" -o "$WORK/x.png" --size big
expect_error 2 "bad view" render "$WORK/gt.ply" -o "$WORK/x.png" --view sideways
expect_error 2 ".png" render "$WORK/gt.ply" -o "$WORK/x.jpg"
expect_error 2 "size" render "$WORK/gt.ply" -o "$WORK/x.png" --size 4x4
expect_error 3 "" render "$WORK/missing.ply" -o "$WORK/x.png"
[ -e "$WORK/x.png" ] && fail "a failed render left $WORK/x.png"
finish
