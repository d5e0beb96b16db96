#!/usr/bin/env bash
# cmake --install, then a separate project finds objrec and links objrec::objrec.
set -euo pipefail
build=$1 consumer=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$consumer" -B "$tmp/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" >/dev/null
out=$("$tmp/build/consumer")
echo "$out"
grep -q "objrec 0" <<<"$out"
# The installed command runs from any prefix (relative RPATH).
"$tmp/prefix/bin/objrec" --version | grep -q "objrec 0"
echo "install test passed"
