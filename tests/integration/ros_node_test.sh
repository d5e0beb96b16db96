#!/usr/bin/env bash
# The objrec_ros node on a ROS master on the loopback interface: synthetic
# frames published as colour + depth + camera_info and as PointCloud2 get
# the same names, confidences and centroids as objrec recognize gives their
# frame folders; the learn service stores views and retrains.
objrec=$1 node=$2 tool=$3 tmp=$4
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/ros_common.sh"
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$tmp/ros_home ROS_LOG_DIR=$tmp/ros_log
unset ROS_HOSTNAME ROS_NAMESPACE
mkdir -p "$ROS_HOME" "$ROS_LOG_DIR"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; }
trap cleanup EXIT
rosmaster --core -p "$port" >"$tmp/master.log" 2>&1 &
pids+=($!)
# Wait (up to 30 s) until the master answers.
for _ in $(seq 300); do
  /usr/bin/python3 -c 'import os, xmlrpc.client as x; x.ServerProxy(os.environ["ROS_MASTER_URI"]).getUri("/t")' \
    >/dev/null 2>&1 && break
  sleep 0.1
done
start_node() {  # start_node PARAMS...: the node, as /objrec
  "$node" "$@" >>"$tmp/node.log" 2>&1 &
  node_pid=$!
  pids+=($node_pid)
}
start_node _gallery:="$g" _threads:=2
if "$tool" publish --timeout-s 120 "${scenes[@]}" >"$tmp/images.jsonl" 2>"$tmp/publish.err" \
   && out=$(compare_results "$tmp/ref.json" "$tmp/images.jsonl"); then
  echo "ok: colour + depth + camera_info: $out"
else echo "FAIL: images: $(cat "$tmp/publish.err") ${out:-}"; failures=$((failures + 1)); fi

expect_ok "learn service: names candidates 0 and 2 of the last frame, retrains" \
  "ok: stored 2 views .*training on 5 views of 3 objects" "$tool" learn box_blue_02 - sphere_green_00
expect_ok "the gallery holds the new views" "5 views" "$objrec" gallery list --gallery "$g"
"$tool" learn a b c d e >"$tmp/learn_bad.out" 2>&1
if grep -q "failed: 5 names for 3 candidates" "$tmp/learn_bad.out"; then echo "ok: too many names refused"
else echo "FAIL: too many names: $(cat "$tmp/learn_bad.out")"; failures=$((failures + 1)); fi
kill "$node_pid"; wait "$node_pid" 2>/dev/null

# The retrained gallery, through a point cloud.
"$objrec" --log-level warn recognize --gallery "$g" --json "$tmp/ref2.json" "${scenes[@]}" >/dev/null
start_node _gallery:="$g" _use_cloud:=true
if "$tool" publish --cloud --timeout-s 120 "${scenes[@]}" >"$tmp/cloud.jsonl" 2>"$tmp/publish2.err"; then
  /usr/bin/python3 - "$tmp/ref2.json" "$tmp/cloud.jsonl" <<'PY' && echo "ok: PointCloud2: same names and centroids" || { echo "FAIL: cloud answers"; failures=$((failures + 1)); }
import json, sys
ref = json.load(open(sys.argv[1]))["results"]
got = [json.loads(l)["results"][0] for l in open(sys.argv[2]) if l.strip()]
for r, g in zip(ref, got, strict=True):
    for a, b in zip(r["candidates"], g["candidates"], strict=True):
        assert a["label"] == b["label"], (a["label"], b["label"])
        assert all(abs(x - y) < 1e-3 for x, y in zip(a["centroid_m"], b["centroid_m"]))
PY
else echo "FAIL: cloud: $(cat "$tmp/publish2.err")"; failures=$((failures + 1)); fi
kill "$node_pid"; wait "$node_pid" 2>/dev/null

# An unknown parameter stops the node with the valid names.
"$node" _gallery:="$g" _voxel_size:=0.01 >"$tmp/bad_param.log" 2>&1
if grep -q "unknown parameter.*voxel_size.*valid: .*voxel_size_m" "$tmp/bad_param.log"; then echo "ok: unknown parameter refused"
else echo "FAIL: unknown parameter: $(cat "$tmp/bad_param.log")"; failures=$((failures + 1)); fi
finish
