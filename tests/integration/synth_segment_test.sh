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
expect_ok "eval segment on synthetic scenes" "synthetic" "$objrec" eval segment --dataset "$tmp/a/scenes" --out "$tmp/eval"
[ -f "$tmp/eval/segment_split.csv" ] && echo "ok: eval CSV" || { echo "FAIL: no eval CSV"; failures=$((failures + 1)); }
expect_ok "demo" "objects" "$objrec" demo --out "$tmp/demo"
finish
