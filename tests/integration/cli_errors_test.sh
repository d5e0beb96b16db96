#!/usr/bin/env bash
# Bad input gives a one-line error naming the problem and exit status 1,
# within seconds and bounded memory (expect_error in lib.sh); the hostile
# inputs are written by make_hostile_inputs.py.
objrec=$1 tmp=$2
here=$(dirname "$0")
source "$here/lib.sh"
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
frame=${frame%/}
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
expect_error "--bag of a missing file" "(needs objrec built with ROS 1|nothing\.bag)" "$objrec" recognize --train "$tmp" --bag "$tmp/nothing.bag"
expect_error "pair without camera" "needs its camera" "$objrec" segment --color "$frame/color.png" --depth "$frame/depth.png"
expect_error "pair with an unknown camera" "neither a camera preset" "$objrec" segment --color "$frame/color.png" --depth "$frame/depth.png" --camera kinnect
expect_error "pair counts differ" "one depth image per colour image" "$objrec" segment --color "$frame/color.png" "$frame/color.png" --depth "$frame/depth.png" --camera kinect
expect_error "camera without a pair" "describe --color/--depth pairs" "$objrec" segment "$frame" --camera kinect
expect_fail "unknown segmentation method" "paper, organized, split" "$objrec" segment --method magic "$frame"

h=$tmp/hostile
python3 "$here/make_hostile_inputs.py" "$h" "$frame"

echo "== PCD files"
expect_error "bytes per point x points overflows (binary)" "overflow_binary.pcd: .*limit" \
  "$objrec" info "$h/overflow_binary.pcd"
expect_error "bytes per point x points overflows (compressed)" "overflow_compressed.pcd: .*limit" \
  "$objrec" info "$h/overflow_compressed.pcd"
expect_error "2^62 points" "huge_cloud.pcd: .*limit of 67108864 points" \
  "$objrec" info "$h/huge_cloud.pcd"
expect_error "binary_compressed declaring 4 GB" "bomb.pcd: " "$objrec" info "$h/bomb.pcd"
expect_error "binary_compressed declaring 256 MB from 20 bytes" \
  "bomb_consistent.pcd: corrupt compressed PCD data \(20 compressed bytes cannot unpack" \
  "$objrec" info "$h/bomb_consistent.pcd"
expect_error "ascii '+'" "ascii_plus.pcd: bad ascii value '\+' for field x" \
  "$objrec" info "$h/ascii_plus.pcd"
expect_error "ascii '-'" "ascii_minus.pcd: bad ascii value '-' for field y" \
  "$objrec" info "$h/ascii_minus.pcd"
expect_error "ascii 1e39 in a 4-byte float" "out of range of a 4-byte float" \
  "$objrec" info "$h/ascii_float_range.pcd"
expect_error "ascii 1e400" "out of range of an 8-byte float" \
  "$objrec" info "$h/ascii_double_range.pcd"
expect_error "ascii 2^64 in U8" "'18446744073709551616' for field label.*out of range" \
  "$objrec" info "$h/ascii_u64_range.pcd"
expect_error "ascii 300 in U1" "'300' for field label .*does not fit in the field's 1-byte unsigned" \
  "$objrec" info "$h/ascii_u8_range.pcd"
expect_error "mirrored organized cloud" "mirrored.pcd: organized cloud is mirrored.*negative focal length" \
  "$objrec" info "$h/mirrored.pcd"

echo "== frame folders and camera.json"
expect_error "camera.json number 1e400" "json_1e400/camera.json: invalid JSON .*number overflow" \
  "$objrec" info "$h/json_1e400"
expect_error "camera.json version 4294967297" "json_version/camera.json: unsupported \"version\" 4294967297" \
  "$objrec" info "$h/json_version"
expect_error "color_from_depth translation 1e300" "json_translation/camera.json: field \"color_from_depth\" has a translation beyond" \
  "$objrec" segment "$h/json_translation"
expect_error "camera.json link loop" "loop_camera/camera.json: cannot access the file \(Too many levels of symbolic links\)" \
  "$objrec" info "$h/loop_camera"
expect_error "color.png link loop" "loop_color/color.png: cannot access the file" \
  "$objrec" info "$h/loop_color"
expect_error "depth.png link loop" "loop_depth/depth.png: cannot access the file" \
  "$objrec" info "$h/loop_depth"
expect_error "18000x18000 PNG as a frame's colour" "huge_png/color.png: image is 18000x18000, more than the limit of 33554432 pixels" \
  "$objrec" info "$h/huge_png"
expect_error "frame without valid depth" "no_depth" "$objrec" segment "$h/no_depth"

echo "== datasets (eval views reads crops)"
views=(eval views --train-views 1 --runs 1 --recognizer hs_histogram)
expect_error "labels.csv path ../x" "ds_outside/labels.csv:2: path '../crop.png' leads outside the dataset folder" \
  "$objrec" "${views[@]}" --dataset "$h/ds_outside"
expect_error "labels.csv path /etc/passwd" "ds_absolute/labels.csv:2: path '/etc/passwd' leads outside" \
  "$objrec" "${views[@]}" --dataset "$h/ds_absolute"
expect_error "labels.csv with a NUL byte" "ds_nul/labels.csv:3: contains a NUL byte" \
  "$objrec" "${views[@]}" --dataset "$h/ds_nul"
expect_error "labels.csv link loop entry" "ds_loop/labels.csv:3: cannot access 'loop.png' \(Too many levels" \
  "$objrec" "${views[@]}" --dataset "$h/ds_loop"
expect_error "18000x18000 PNG as a crop" "b.png: image is 18000x18000" \
  "$objrec" "${views[@]}" --dataset "$h/ds_huge"
err=$("$objrec" "${views[@]}" --dataset "$h/ds_long" 2>&1 >/dev/null)
if [ "${#err}" -lt 1000 ] && grep -q "bytes)\.\.\." <<<"$err"; then
  echo "ok: a 1 MB path is shortened (${#err} characters)"
else
  echo "FAIL: a 1 MB path gives a message of ${#err} characters"; failures=$((failures + 1))
fi
expect_error "repeated recognizer spec key" "key 'h_bins' is given twice" \
  "$objrec" eval views --train-views 1 --recognizer hs_histogram:h_bins=5,h_bins=6 --dataset "$h/ds_nul"
for protocol in views fusion; do
  expect_error "eval $protocol --runs 0" "--runs: Value 0 not in range 1 to 1000" \
    "$objrec" eval "$protocol" --runs 0 --recognizer hs_histogram --dataset "$h/ds_nul"
  expect_error "eval $protocol --mask_threshold abc" "--mask_threshold" \
    "$objrec" eval "$protocol" --mask_threshold abc --recognizer hs_histogram --dataset "$h/ds_nul"
  expect_error "eval $protocol --mixed-views without --fixed-views" "--mixed-views requires --fixed-views" \
    "$objrec" eval "$protocol" --mixed-views 0 --recognizer hs_histogram --dataset "$h/ds_nul"
done
expect_error "eval fusion: a classifier parameter without its type" "classifier spec 'cost=3' has no type" \
  "$objrec" eval fusion --fixed-views 0 --classifier cost=3,svm --dataset "$h/ds_nul"
expect_error "eval fusion: a classifier parameter out of range" "svm cost must be in" \
  "$objrec" eval fusion --fixed-views 0 --classifier svm:cost=0 --dataset "$h/ds_nul"
expect_error "eval fusion: one Platt fold" "svm platt folds must be in" \
  "$objrec" eval fusion --fixed-views 0 --classifier svm:platt_folds=1 --dataset "$h/ds_nul"
expect_error "eval fusion: failure rank 1 (nothing below the best to drop to)" "failure_rank must be 0" \
  "$objrec" eval fusion --fixed-views 0 --failure-rank 1 --dataset "$h/ds_nul"
expect_error "eval fusion: failure rank out of range" "failure-rank" \
  "$objrec" eval fusion --fixed-views 0 --failure-rank 1001 --dataset "$h/ds_nul"
expect_error "eval fusion: a cross-validated classifier out of range" "svm gamma must be in" \
  "$objrec" eval fusion --fixed-views 0 --cv 2 --cv-classifiers tree,svm:gamma=0 --dataset "$h/ds_nul"
expect_error "eval fusion: a shortlist of no object" "shortlist and shortlist_each are both 0" \
  "$objrec" eval fusion --fixed-views 0 --shortlist 0 --shortlist-each 0 --dataset "$h/ds_nul"
expect_error "eval fusion: a shortlist depth out of range" "shortlist-each" \
  "$objrec" eval fusion --fixed-views 0 --shortlist-each 1001 --dataset "$h/ds_nul"
expect_error "eval fusion: a cross-object fusion of rank features" "a cross-object fusion needs a first fusion shared by all objects" \
  "$objrec" eval fusion --fixed-views 0 --features rank --cross-object-views 0,180 --dataset "$h/ds_nul"

echo "== global options and config files"
expect_error "--threads -1" "--threads: must be in \[0, [0-9]+\] \(0 = one per core\), got -1$" \
  "$objrec" --threads -1 info "$frame"
expect_error "--threads 100000" "--threads: must be in \[0, [0-9]+\]" "$objrec" --threads 100000 info "$frame"
expect_error "--threads 2^70" "--threads: must be in" "$objrec" --threads 1180591620717411303424 info "$frame"
expect_error "--threads abc" "--threads: expects a whole number" "$objrec" --threads abc info "$frame"
expect_error "--config /dev/zero" "/dev/zero: is not a regular file" "$objrec" --config /dev/zero info "$frame"
expect_error "--config of a missing file" "nothing.toml: no such file" "$objrec" --config "$tmp/nothing.toml" info "$frame"
expect_error "--config of a folder" "is a folder, not a file" "$objrec" --config "$tmp" info "$frame"
expect_error "config: unknown key" "config_unknown.toml: unknown key 'segment.voxel_size' \(valid keys at \[segment\]: .*voxel_size_m" \
  "$objrec" --config "$h/config_unknown.toml" segment "$frame"
expect_error "config: wrong type" "config_type.toml: key 'segment.voxel_size_m': .*small" \
  "$objrec" --config "$h/config_type.toml" segment "$frame"
expect_error "config: array value" "config_array.toml: key 'segment.voxel_size_m' takes one value, not an array" \
  "$objrec" --config "$h/config_array.toml" segment "$frame"
expect_error "config: config= inside" "config_config.toml: key 'config' cannot be set in a config file" \
  "$objrec" --config "$h/config_config.toml" info "$frame"
expect_error "config: key twice" "config_twice.toml: key 'segment.method' is given twice" \
  "$objrec" --config "$h/config_twice.toml" segment "$frame"
expect_error "config: --threads out of range" "config_threads.toml: key 'threads': --threads: must be in" \
  "$objrec" --config "$h/config_threads.toml" info "$frame"
expect_error "config: random bytes" "config_random.toml: not a text file" \
  "$objrec" --config "$h/config_random.toml" info "$frame"
expect_ok "config: a good file" "candidates \(organized" "$objrec" --config "$h/config_good.toml" segment "$frame"
expect_ok "the command line wins over the config" "candidates \(split" \
  "$objrec" --config "$h/config_good.toml" segment --method split "$frame"

echo "== output paths"
expect_error "--annotate under a file" "/dev/null/x: cannot create the output folder" \
  "$objrec" segment "$frame" --annotate /dev/null/x
touch "$tmp/a_file"
expect_error "--labels-out is a file" "a_file: cannot create the output folder \(a file of that name exists\)" \
  "$objrec" segment "$frame" --labels-out "$tmp/a_file"
if [ -e /dev/full ]; then
  expect_error "--json on a full disk" "/dev/full: write error \(No space left on device\)" \
    "$objrec" segment "$frame" --json /dev/full
fi
expect_error "--json in a missing folder" "no/such/out.json: cannot open the file for writing" \
  "$objrec" segment "$frame" --json "$tmp/no/such/out.json"
expect_error "eval segment --out under a file" "cannot create the output folder" \
  "$objrec" eval segment --dataset "$tmp/synth/scenes" --out "$tmp/a_file/x"

echo "== batches"
latin1=$(printf '%s/latin1_caf\xe9' "$h")
out=$("$objrec" segment "$frame" "$h/bomb.pcd" "$latin1" --json "$tmp/batch.json" 2>"$tmp/batch.err") \
  && status=0 || status=$?
if [ "$status" -eq 1 ] && [ "$(wc -l <"$tmp/batch.err")" -eq 1 ] &&
   grep -q "^objrec: error: .*bomb.pcd" "$tmp/batch.err" &&
   [ "$(grep -c "candidates (objects" <<<"$out")" -eq 2 ] &&
   python3 - "$tmp/batch.json" <<'PY'
import json, sys
frames = json.load(open(sys.argv[1]))["frames"]
assert [f["status"] for f in frames] == ["ok", "error", "ok"], frames
assert "bomb.pcd" in frames[1]["error"]
assert frames[2]["input"].endswith("latin1_caf\ufffd")
PY
then
  echo "ok: a batch reports the bad input, goes on and records it in the JSON"
else
  echo "FAIL: batch: exit $status, stderr $(cat "$tmp/batch.err")"; failures=$((failures + 1))
fi
# eval segment: a broken frame is reported and recorded, the others scored.
mkdir -p "$tmp/evalset"
cp -r "$frame" "$tmp/evalset/good"
cp -r "$frame" "$tmp/evalset/broken"
head -c 2000 "$frame/color.png" > "$tmp/evalset/broken/color.png"
expect_error "eval segment goes past a broken frame" "evalset/broken/color.png" \
  "$objrec" --log-level warn eval segment --dataset "$tmp/evalset" --out "$tmp/evalout"
if [ -f "$tmp/evalout/segment_objects.csv" ] && [ -f "$tmp/evalout/segment_objects_scenes.csv" ] &&
   python3 - "$tmp/evalout/segment_objects.json" <<'PY'
import json, sys
root = json.load(open(sys.argv[1]))
assert [s["frame"] for s in root["scenes"]] == ["good"], root["scenes"]
assert len(root["failures"]) == 1, root["failures"]
assert root["failures"][0]["input"].endswith("evalset/broken"), root["failures"]
assert "color.png" in root["failures"][0]["error"]
assert [r["frames"] for r in root["rows"] if r["category"] == "all"] == [1, 1]
PY
then
  echo "ok: eval segment writes its CSV and JSON with the failure recorded"
else
  echo "FAIL: eval segment with a broken frame: outputs missing or wrong"; failures=$((failures + 1))
fi
finish
