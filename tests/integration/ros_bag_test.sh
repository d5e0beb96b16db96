#!/usr/bin/env bash
# objrec recognize --bag: frames written to a bag (objrec_ros_tool
# write-bag) are recognized offline, without a ROS master, with the same
# answers as their frame folders; clouds too; errors name the topics.
objrec=$1 node=$2 tool=$3 tmp=$4
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/ros_common.sh"
unset ROS_MASTER_URI
"$tool" write-bag --out "$tmp/frames.bag" --cloud "${scenes[@]}" >/dev/null
expect_ok "recognize --bag" "frames.bag@1001.000000000: 3 candidates" \
  "$objrec" --log-level warn recognize --gallery "$g" --bag "$tmp/frames.bag" --json "$tmp/bag.json" --annotate "$tmp/bag_annotated"
n_frames=$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["results"]))' "$tmp/bag.json")
n_images=$(ls "$tmp/bag_annotated" | grep -c '^frames_[0-9]*_[0-9]*\.png$')
if [ "$n_images" -eq "$n_frames" ] && [ "$n_frames" -ge 2 ]; then echo "ok: one annotated image per bag frame ($n_images)"
else echo "FAIL: $n_images annotated images for $n_frames bag frames: $(ls "$tmp/bag_annotated")"; failures=$((failures + 1)); fi
if out=$(compare_results "$tmp/ref.json" "$tmp/bag.json"); then echo "ok: bag = frame folders: $out"
else echo "FAIL: bag answers: $out"; failures=$((failures + 1)); fi
"$objrec" --log-level warn recognize --gallery "$g" --bag "$tmp/frames.bag" --cloud-topic /camera/depth/points \
  --json "$tmp/cloud.json" >/dev/null
/usr/bin/python3 - "$tmp/ref.json" "$tmp/cloud.json" <<'PY' && echo "ok: cloud topic: same names" || { echo "FAIL: cloud topic"; failures=$((failures + 1)); }
import json, sys
ref, got = (json.load(open(p))["results"] for p in sys.argv[1:])
assert [[c["label"] for c in r["candidates"]] for r in ref] == [[c["label"] for c in r["candidates"]] for r in got]
PY
expect_error "a missing topic lists the bag's topics" "no topic /nope in the bag; it has /camera/color/camera_info \(sensor_msgs/CameraInfo\)" \
  "$objrec" recognize --gallery "$g" --bag "$tmp/frames.bag" --color-topic /nope
expect_error "a topic of another type" "/camera/color/camera_info holds sensor_msgs/CameraInfo, not sensor_msgs/Image" \
  "$objrec" recognize --gallery "$g" --bag "$tmp/frames.bag" --depth-topic /camera/color/camera_info
printf 'not a bag' > "$tmp/broken.bag"
expect_error "not a bag" "broken.bag: cannot read the bag" "$objrec" recognize --gallery "$g" --bag "$tmp/broken.bag"
expect_error "INPUT and --bag" "give INPUT.*or --bag FILE, not both" \
  "$objrec" recognize --gallery "$g" --bag "$tmp/frames.bag" "${scenes[0]}"
finish
