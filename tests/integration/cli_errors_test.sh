#!/usr/bin/env bash
# Bad input gives a one-line error naming the problem and a non-zero exit.
objrec=$1 tmp=$2
source "$(dirname "$0")/lib.sh"
rm -rf "$tmp" && mkdir -p "$tmp"

expect_ok "--version" "^objrec [0-9]+\.[0-9]+\.[0-9]+" "$objrec" --version
expect_ok "--help lists commands" "segment" "$objrec" --help
expect_ok "info --help" "FRAME" "$objrec" info --help
expect_fail "missing file" "nothing.pcd" "$objrec" info "$tmp/nothing.pcd"
mkdir -p "$tmp/empty"
expect_fail "empty folder" "empty" "$objrec" info "$tmp/empty"
printf 'not a pcd\n' > "$tmp/bad.pcd"
expect_fail "corrupt PCD header" "bad.pcd" "$objrec" info "$tmp/bad.pcd"
expect_fail "bad log level" "log level" "$objrec" --log-level loud info "$tmp/bad.pcd"

# A synthetic frame, then broken copies of it.
"$objrec" synth --out "$tmp/synth" --scenes 1 --objects 2 --seed 3 >/dev/null
frame=$(ls -d "$tmp"/synth/scenes/*/ | head -1)
expect_ok "info on a synthetic frame" "640x480" "$objrec" info "$frame"
cp -r "$frame" "$tmp/truncated"
head -c 2000 "$frame/color.png" > "$tmp/truncated/color.png"
expect_fail "truncated PNG" "color.png" "$objrec" info "$tmp/truncated"
cp -r "$frame" "$tmp/smalldepth"
python3 - "$tmp/smalldepth/camera.json" <<'PY' || true
import json, sys
p = sys.argv[1]
c = json.load(open(p))
for cam in ("depth", "color"):
    if cam in c:
        c[cam]["width"] = 320
        c[cam]["height"] = 240
        break
json.dump(c, open(p, "w"))
PY
expect_fail "depth of the wrong size" "320x240|640x480" "$objrec" info "$tmp/smalldepth"
cp -r "$frame" "$tmp/nofx"
python3 - "$tmp/nofx/camera.json" <<'PY'
import json, sys
p = sys.argv[1]
c = json.load(open(p))
del c["color"]["fx"]
json.dump(c, open(p, "w"))
PY
expect_fail "camera.json without fx" "fx" "$objrec" info "$tmp/nofx"
expect_fail "unknown segmentation method" "paper, organized, split" "$objrec" segment --method magic "$frame"
finish
