#!/usr/bin/env bash
# The program on the real data sets in ../shared/data (skipped without them).
objrec=$1 data=$2 tmp=$3
source "$(dirname "$0")/lib.sh"
if [ ! -d "$data/mosd_test" ]; then
  echo "SKIP: $data/mosd_test is absent"; exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp"
expect_ok "info on mOSD test0" "640x480" "$objrec" info "$data/mosd_test/test/test0.pcd"
expect_ok "info on unorganized mOSD test43" "640x480" "$objrec" info "$data/mosd_test/test/test43.pcd"
expect_ok "segment mOSD test0" "candidates" "$objrec" segment "$data/mosd_test/test/test0.pcd" \
  --json "$tmp/test0.json" --labels-out "$tmp/labels" --annotate "$tmp/annotated"
[ -f "$tmp/labels/test0.png" ] && [ -f "$tmp/annotated/test0.png" ] && [ -f "$tmp/test0.json" ] \
  && echo "ok: outputs written" || { echo "FAIL: outputs missing"; failures=$((failures + 1)); }
finish
