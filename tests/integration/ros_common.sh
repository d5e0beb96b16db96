# Shared by the ROS tests: skips (exit 77) without ROS, and makes the
# synthetic data and a gallery trained on one view per object.
# Needs: objrec, node, tool, tmp set by the caller.
if [ "$node" = "none" ] || ! command -v rosmaster >/dev/null 2>&1; then
  echo "SKIP: objrec built without ROS 1 or rosmaster missing (scripts/install-deps.sh --ros, then rebuild)"
  exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp"
"$objrec" --log-level warn synth --out "$tmp/s" --scenes 2 --objects 3 --views 1 --seed 5 >/dev/null
g=$tmp/g.db
"$objrec" gallery init --gallery "$g" >/dev/null
for v in "$tmp"/s/view_frames/*__0; do
  l=$(basename "$v")
  "$objrec" --log-level warn learn --gallery "$g" --no-train --name "${l%__0}" "$v" >/dev/null
done
"$objrec" --log-level warn train --gallery "$g" --recognizer hs_histogram --recognizer silhouette \
  --recognizer shape >/dev/null 2>&1
scenes=("$tmp/s/scenes/scene_000" "$tmp/s/scenes/scene_001")
"$objrec" --log-level warn recognize --gallery "$g" --json "$tmp/ref.json" "${scenes[@]}" >/dev/null
# compare_results REFERENCE ANSWERS: per input, the same names, confidences
# (1e-9) and centroids (1e-4 m) in the same order. ANSWERS is a results JSON
# file or JSON lines of them.
compare_results() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
ref = json.load(open(sys.argv[1]))["results"]
text = open(sys.argv[2]).read()
try:
    got = json.loads(text)["results"]
except json.JSONDecodeError:
    got = [r for line in text.splitlines() if line.strip() for r in json.loads(line)["results"]]
assert len(got) == len(ref), (len(got), len(ref))
for r, g in zip(ref, got):
    assert g["status"] == "ok", g
    assert len(g["candidates"]) == len(r["candidates"]) == 3, (r["input"], g["input"])
    for a, b in zip(r["candidates"], g["candidates"]):
        assert a["label"] == b["label"], (a["label"], b["label"])
        assert abs(a["confidence"] - b["confidence"]) < 1e-9, (a["confidence"], b["confidence"])
        assert all(abs(x - y) < 1e-4 for x, y in zip(a["centroid_m"], b["centroid_m"])), (a["centroid_m"], b["centroid_m"])
print("same answers for %d frames: %s" % (len(got), [c["label"] for r in got for c in r["candidates"]]))
PY
}
