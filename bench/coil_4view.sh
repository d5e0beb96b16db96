#!/usr/bin/env bash
# COIL-100 4-view protocol for one recognizer: train on the 0/90/180/270
# degree views of every object, recognize all other views, print the top-1
# accuracy (and the timings objrec logs).
# Usage: bench/coil_4view.sh OBJREC_BINARY RECOGNIZER_SPEC [OUT_DIR] [objrec options...]
set -euo pipefail
objrec=$1 spec=$2 out=${3:-/tmp/objrec_coil_4view}
shift $(( $# < 3 ? $# : 3 ))
data=$(cd "$(dirname "$0")/.." && pwd)/../shared/data/coil100_15deg/images
if [ ! -d "$data" ]; then
  echo "skipping: $data is absent"
  exit 0
fi
rm -rf "$out/train" && mkdir -p "$out/train"
# labels.csv paths stay inside the dataset folder: link the images there.
{
  echo "path,label,view"
  for f in "$data"/*__0.png "$data"/*__90.png "$data"/*__180.png "$data"/*__270.png; do
    name=$(basename "$f" .png)
    ln -s "$f" "$out/train/$name.png"
    echo "$name.png,${name%__*},${name##*__}"
  done
} > "$out/train/labels.csv"
mapfile -t tests < <(ls "$data"/*.png | grep -Ev '__(0|90|180|270)\.png$')
"$objrec" "$@" recognize --recognizer "$spec" --train "$out/train" --json "$out/result.json" \
  --top 1 "${tests[@]}" > "$out/stdout.txt"
grep '^trained' "$out/stdout.txt"
python3 - "$out/result.json" "$spec" <<'PY'
import json, os, sys
entries = json.load(open(sys.argv[1]))
def answered(e):
    # An all-zero similarity ranking names no object: its first entry is arbitrary.
    return e["ranking"] and (not e["higher_is_better"] or e["ranking"][0]["score"] > 0)
def right(e):
    return e["ranking"][0]["object"] == os.path.basename(e["input"]).rsplit("__", 1)[0]
n = len(entries)
unscored = sum(1 for e in entries if e["status"] != "ok")
answers = [e for e in entries if answered(e)]
correct = sum(1 for e in answers if right(e))
print(f"{sys.argv[2]}: top-1 {correct / n:.4f} ({correct}/{n}); cannot score {unscored}, "
      f"no match {n - unscored - len(answers)}; right when answering "
      f"{correct / max(1, len(answers)):.4f} ({correct}/{len(answers)})")
PY
