#!/usr/bin/env bash
# objrec recognize --train: recognizers and fusion trained on a dataset, then
# scenes and crops recognized; the result JSON (docs/formats.md), annotated
# images, a batch that goes on past a bad input, option errors; the box pair
# of ../shared/data when present.
objrec=$1 data=$2 tmp=$3
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"

expect_fail "unknown recognizer" "unknown recognizer 'nope' \(valid: .*hs_histogram.*sift_match" \
  "$objrec" recognize --recognizer nope --train "$tmp" "$tmp/x.png"
expect_fail "unknown option" "hs_histogram: unknown option 'bins' \(valid: h_bins, s_bins, v_bins, blend_neighbours, bands\)" \
  "$objrec" recognize --recognizer hs_histogram:bins=3 --train "$tmp" "$tmp/x.png"
expect_fail "bad option value" "h_bins must be in" \
  "$objrec" recognize --recognizer hs_histogram:h_bins=0 --train "$tmp" "$tmp/x.png"
expect_fail "bad threshold" "threshold must be in \[0, 1\]" \
  "$objrec" recognize --threshold 2 --train "$tmp" "$tmp/x.png"

# Three objects of distinct hues: views for training, one cluttered scene.
"$objrec" --log-level warn synth --out "$tmp/synth" --scenes 1 --objects 3 --views 3 --seed 3 >/dev/null
scene=$(ls -d "$tmp"/synth/scenes/*/ | head -1)
expect_ok "recognize a scene with every default recognizer" "3 candidates" "$objrec" \
  --log-level warn recognize --train "$tmp/synth/views" --json "$tmp/scene.json" \
  --annotate "$tmp/annotated" "$scene"
python3 - "$tmp/scene.json" "$tmp/synth/views" <<'PY' && echo "ok: scene JSON" || { echo "FAIL: scene JSON"; failures=$((failures + 1)); }
import json, os, sys
root = json.load(open(sys.argv[1]))
labels = {f.rsplit("__", 1)[0] for f in os.listdir(sys.argv[2]) if f.endswith(".png") and not f.endswith("_mask.png")}
assert 0 <= root["threshold"] <= 1
[r] = root["results"]
assert r["status"] == "ok" and r["scene"] is True, r
assert set(r["timing_ms"]) == {"read", "segment", "recognize"}
cs = r["candidates"]
assert [c["id"] for c in cs] == [0, 1, 2], cs
for c in cs:
    assert 0 <= c["confidence"] <= 1
    conf = [h["confidence"] for h in c["ranking"]]
    assert conf == sorted(conf, reverse=True) and 1 <= len(conf) <= 3, c["ranking"]
    assert c["label"] in (None, c["ranking"][0]["object"]), c
    if c["label"] is not None:
        assert c["confidence"] >= root["threshold"]
    assert len(c["bbox"]) == 4 and c["bbox"][2] > 0 and c["bbox"][3] > 0
    x, y, z = c["centroid_m"]
    assert 0.2 < z < 3.5, c["centroid_m"]
    assert len(c["extent_m"]) == 3
    names = [a["recognizer"] for a in c["recognizers"]]
    # The training views are image crops: shape (3-D) is left out.
    assert names == ["hs_histogram:v_bins=4",
                     "hs_histogram:h_bins=1,s_bins=1,v_bins=16",
                     "sift_match:contrast_threshold=0.01,min_inliers=5,ratio=0.9,edge_threshold=40,ransac_threshold_px=3",
                     "bow_fused:sift_scale=octave,d_step=20", "silhouette",
                     "correlogram:h_bins=1,s_bins=1,v_bins=16,bands=3"], names
    for a in c["recognizers"]:
        assert a["status"] in ("ok", "cannot_score", "no_evidence")
        assert len(a["top"]) <= 5
# Each candidate is a different object and each object is found once.
assert {c["label"] for c in cs} == labels, [(c["label"], c["ranking"]) for c in cs]
PY
if [ -s "$tmp/annotated/$(basename "$scene").png" ]; then echo "ok: annotated scene"
else echo "FAIL: no annotated image in $tmp/annotated"; ls "$tmp/annotated"; failures=$((failures + 1)); fi

# Crops as inputs, with a missing one in the middle: the batch goes on, the
# JSON records the error, and the exit status is 1.
views=("$tmp"/synth/views/*__1.png)
out=$("$objrec" --log-level warn recognize --recognizer hs_histogram --recognizer sift_match \
  --train "$tmp/synth/views" --json "$tmp/crops.json" --top 2 \
  "${views[0]}" "$tmp/missing.png" "${views[1]}" "${views[2]}" 2>"$tmp/crops.err") && status=0 || status=$?
if [ "$status" -eq 1 ] && grep -q "^objrec: error: some inputs could not be recognized" "$tmp/crops.err" \
  && grep -q "missing.png: error:" <<<"$out"; then echo "ok: batch past a bad input (exit 1)"
else echo "FAIL: batch past a bad input: exit $status: $out $(cat "$tmp/crops.err")"; failures=$((failures + 1)); fi
python3 - "$tmp/crops.json" <<'PY' && echo "ok: crop JSON" || { echo "FAIL: crop JSON"; failures=$((failures + 1)); }
import json, sys
rs = json.load(open(sys.argv[1]))["results"]
assert len(rs) == 4, rs
assert rs[1]["status"] == "error" and "missing.png" in rs[1]["error"] and rs[1]["candidates"] == []
for r in rs[:1] + rs[2:]:
    assert r["status"] == "ok" and r["scene"] is False, r
    [c] = r["candidates"]
    assert c["centroid_m"] is None and len(c["ranking"]) <= 2
    # Trained on these very views: each crop finds itself.
    name = r["input"].rsplit("/", 1)[1].rsplit("__", 1)[0]
    assert c["label"] == name, (name, c)
    sift = [a for a in c["recognizers"] if a["recognizer"] == "sift_match"][0]
    if sift["status"] == "ok":
        pose = c["pose"]
        assert pose["recognizer"] == "sift_match" and pose["inliers"] >= 10, pose
        H = pose["image_from_model"]
        # The same image: the homography is the identity.
        assert all(abs(H[i][j] - (i == j)) < 1e-6 for i in range(3) for j in range(3)), H
PY

# Crops of a few pixels, or one pixel wide, are recognized like any other
# (a valid answer): OpenCV 4.6's SIFT wrote past a buffer on images of a
# diagonal below 6 pixels (glibc aborted) and failed on keypoints larger
# than a thin crop (local_descriptors.h).
python3 - "$tmp/tiny" "$(dirname "$0")" <<'PY'
import os, random, sys
sys.path.insert(0, sys.argv[2])
from pngfile import png_bytes
out = sys.argv[1]
os.makedirs(out, exist_ok=True)
rng = random.Random(7)
for w, h in [(1, 1), (2, 2), (3, 3), (1, 40), (9, 120)]:
    rows = b"".join(b"\0" + bytes(rng.randrange(256) for _ in range(3 * w)) for _ in range(h))
    with open(os.path.join(out, f"tiny_{w}x{h}.png"), "wb") as f:
        f.write(png_bytes(w, h, rows))
PY
expect_ok "recognize crops of 1 to 9 pixels across" "tiny_9x120.png: " "$objrec" --log-level warn \
  recognize --train "$tmp/synth/views" --json "$tmp/tiny.json" "$tmp"/tiny/tiny_*.png
python3 - "$tmp/tiny.json" <<'PY' && echo "ok: tiny crops answered" || { echo "FAIL: tiny crops"; failures=$((failures + 1)); }
import json, sys
rs = json.load(open(sys.argv[1]))["results"]
assert len(rs) == 5 and all(r["status"] == "ok" for r in rs), rs
PY

box=$data/feature_matching/box graf=$data/feature_matching/graf
if [ -d "$box" ] && [ -d "$graf" ]; then
  mkdir -p "$tmp/box_train"
  # labels.csv paths stay inside the dataset folder: link the images there.
  ln -sf "$box/box.png" "$tmp/box_train/box.png"
  ln -sf "$graf/img1.png" "$tmp/box_train/graf.png"
  printf 'path,label\nbox.png,box\ngraf.png,graf\n' > "$tmp/box_train/labels.csv"
  expect_ok "sift_match finds the box" "box_in_scene.png: box" "$objrec" --log-level warn \
    recognize --recognizer sift_match --whole_image --train "$tmp/box_train" \
    --json "$tmp/box.json" "$box/box_in_scene.png"
  python3 - "$tmp/box.json" <<'PY' && echo "ok: box pose" || { echo "FAIL: box pose"; failures=$((failures + 1)); }
import json, sys
[c] = json.load(open(sys.argv[1]))["results"][0]["candidates"]
assert c["label"] == "box" and c["pose"]["inliers"] >= 20, c
H = c["pose"]["image_from_model"]
x, y, w = (sum(H[r][k] * v for k, v in enumerate((0, 0, 1))) for r in range(3))
assert abs(x / w - 119) < 10 and abs(y / w - 161) < 10, H  # box.png's top-left corner.
PY
else
  echo "skipping the box pair: $box or $graf is absent"
fi
finish
