#!/usr/bin/env bash
# objrec recognize: training on a dataset, scenes and crops as inputs, the
# JSON output, option errors; the box pair of ../shared/data when present.
objrec=$1 data=$2 tmp=$3
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"

expect_fail "unknown recognizer" "unknown recognizer 'nope' \(valid: .*hs_histogram.*sift_match" \
  "$objrec" recognize --recognizer nope --train "$tmp" "$tmp/x.png"
expect_fail "unknown option" "hs_histogram: unknown option 'bins' \(valid: h_bins, s_bins\)" \
  "$objrec" recognize --recognizer hs_histogram:bins=3 --train "$tmp" "$tmp/x.png"
expect_fail "bad option value" "h_bins must be in" \
  "$objrec" recognize --recognizer hs_histogram:h_bins=0 --train "$tmp" "$tmp/x.png"

# Three objects of distinct hues: views for training, one cluttered scene.
"$objrec" --log-level warn synth --out "$tmp/synth" --scenes 1 --objects 3 --views 2 --seed 3 >/dev/null
scene=$(ls -d "$tmp"/synth/scenes/*/ | head -1)
expect_ok "recognize a scene" "candidate 2\]" "$objrec" --log-level warn recognize \
  --recognizer hs_histogram --train "$tmp/synth/views" --json "$tmp/scene.json" "$scene"
python3 - "$tmp/scene.json" "$tmp/synth/views" <<'PY' && echo "ok: scene JSON" || { echo "FAIL: scene JSON"; failures=$((failures + 1)); }
import json, os, sys
entries = json.load(open(sys.argv[1]))
labels = {f.rsplit("__", 1)[0] for f in os.listdir(sys.argv[2]) if not f.endswith("_mask.png")}
assert [e["candidate"] for e in entries] == [0, 1, 2], entries
for e in entries:
    assert e["status"] == "ok" and e["higher_is_better"] is False
    assert len(e["ranking"]) == 3 and "pose" not in e
    scores = [r["score"] for r in e["ranking"]]
    assert scores == sorted(scores)
# Each candidate is a different object and each object is found once.
assert {e["ranking"][0]["object"] for e in entries} == labels, entries
PY

# Crops as inputs: one entry each, no "candidate" key; a plain object cannot
# be scored by sift_match.
views=("$tmp"/synth/views/*__1.png)
expect_ok "recognize crops" "box_orange_02__1.png: cannot_score" "$objrec" --log-level warn \
  recognize --recognizer sift_match:ratio=0.8 --train "$tmp/synth/views" --json "$tmp/crops.json" \
  --top 2 "${views[@]}"
python3 - "$tmp/crops.json" <<'PY' && echo "ok: crop JSON" || { echo "FAIL: crop JSON"; failures=$((failures + 1)); }
import json, sys
entries = json.load(open(sys.argv[1]))
assert len(entries) == 3 and all("candidate" not in e for e in entries)
plain = [e for e in entries if "box_orange_02" in e["input"]][0]
assert plain["status"] == "cannot_score" and plain["ranking"] == []
for e in entries:
    assert e["higher_is_better"] is True and len(e["ranking"]) <= 2
    # Trained on these very views: the textured objects find themselves.
    if e["status"] == "ok":
        name = e["input"].rsplit("/", 1)[1].rsplit("__", 1)[0]
        assert e["ranking"][0]["object"] == name and e["ranking"][0]["score"] >= 10, e
        H = e["pose"]["image_from_model"]
        assert e["pose"]["object"] == name and e["pose"]["inliers"] == e["ranking"][0]["score"]
        # The same image: the homography is the identity.
        assert all(abs(H[r][c] - (r == c)) < 1e-6 for r in range(3) for c in range(3)), e
PY

box=$data/feature_matching/box
if [ -d "$box" ]; then
  mkdir -p "$tmp/box_train"
  # labels.csv paths stay inside the dataset folder: link the image there.
  ln -sf "$box/box.png" "$tmp/box_train/box.png"
  printf 'path,label\nbox.png,box\n' > "$tmp/box_train/labels.csv"
  expect_ok "sift_match finds the box" "box_in_scene.png: box" "$objrec" --log-level warn \
    recognize --recognizer sift_match --whole_image --train "$tmp/box_train" \
    --json "$tmp/box.json" "$box/box_in_scene.png"
  python3 - "$tmp/box.json" <<'PY' && echo "ok: box pose" || { echo "FAIL: box pose"; failures=$((failures + 1)); }
import json, sys
e = json.load(open(sys.argv[1]))[0]
assert e["ranking"][0]["object"] == "box" and e["ranking"][0]["score"] >= 20, e
H = e["pose"]["image_from_model"]
x, y, w = (sum(H[r][c] * v for c, v in enumerate((0, 0, 1))) for r in range(3))
assert abs(x / w - 119) < 10 and abs(y / w - 161) < 10, H  # box.png's top-left corner.
PY
else
  echo "skipping the box pair: $box is absent"
fi
finish
