#!/usr/bin/env bash
# synth writes frames the other commands read; segment finds their objects.
objrec=$1 tmp=$2
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"
expect_ok "synth" "scenes" "$objrec" --seed 5 synth --out "$tmp/a" --scenes 2 --objects 3
"$objrec" --seed 5 synth --out "$tmp/b" --scenes 2 --objects 3 >/dev/null
if diff -r "$tmp/a" "$tmp/b" >/dev/null; then echo "ok: same seed, same files"
else echo "FAIL: same seed gave different files"; failures=$((failures + 1)); fi
frame=$(ls -d "$tmp"/a/scenes/*/ | head -1)
expect_ok "segment a synthetic scene" "3 candidates" "$objrec" segment "$frame" --json "$tmp/seg.json"
python3 - "$tmp/seg.json" <<'PY' && echo "ok: JSON schema" || { echo "FAIL: JSON schema"; failures=$((failures + 1)); }
import json, sys
d = json.load(open(sys.argv[1]))
f = d["frames"][0]
assert isinstance(f["input"], str) and len(f["plane"]) == 4
for i, c in enumerate(f["candidates"]):
    assert c["id"] == i and len(c["bbox"]) == 4 and len(c["centroid_m"]) == 3
    assert len(c["extent_m"]) == 3 and c["points"] > 0 and c["mask_area"] > 0
PY
# The same frame as a colour + depth pair without camera.json: the camera
# from a preset or from --intrinsics gives the same candidates.
python3 - "$frame/camera.json" <<'PY' || { echo "FAIL: synthetic camera is not the Kinect preset"; failures=$((failures + 1)); }
import json, sys
c = json.load(open(sys.argv[1]))
k = c["color"]
assert (k["width"], k["height"], k["fx"], k["fy"], k["cx"], k["cy"]) == (640, 480, 525, 525, 319.5, 239.5), k
assert "depth" not in c
assert c.get("color_from_depth", [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]) == [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]
PY
scale=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("depth_scale_m", 0.001))' "$frame/camera.json")
expect_ok "segment a colour + depth pair (--camera kinect)" "3 candidates" \
  "$objrec" segment --color "$frame/color.png" --depth "$frame/depth.png" --camera kinect --json "$tmp/pair.json"
expect_ok "segment a colour + depth pair (--intrinsics)" "3 candidates" \
  "$objrec" segment --color "$frame/color.png" --depth "$frame/depth.png" --intrinsics "525,525,319.5,239.5,$scale" --json "$tmp/pair_intr.json"
python3 - "$tmp/seg.json" "$tmp/pair.json" "$tmp/pair_intr.json" "$scale" <<'PY' && echo "ok: pair candidates equal the frame folder's" || { echo "FAIL: pair candidates differ"; failures=$((failures + 1)); }
import json, sys
def candidates(path):
    # A pair has no world pose: compare all but centroid_world_m.
    return [{k: v for k, v in c.items() if k != "centroid_world_m"}
            for c in json.load(open(path))["frames"][0]["candidates"]]
folder = candidates(sys.argv[1])
assert len(folder) == 3
assert candidates(sys.argv[3]) == folder, "intrinsics"
if float(sys.argv[4]) == 0.001:
    assert candidates(sys.argv[2]) == folder, "preset"
PY
expect_ok "eval segment on synthetic scenes" "synthetic" "$objrec" eval segment --dataset "$tmp/a/scenes" --out "$tmp/eval"
[ -f "$tmp/eval/segment_objects.csv" ] && echo "ok: eval CSV" || { echo "FAIL: no eval CSV"; failures=$((failures + 1)); }
expect_ok "demo" "objects" "$objrec" demo --out "$tmp/demo"
finish
