#!/usr/bin/env bash
# Runs every benchmark and the long evaluations; prints their results.
# Copy the numbers into bench/results.md together with these commands.
set -euo pipefail
build=${1:-build}
objrec=$build/src/objrec/cli/objrec
data=$(cd "$(dirname "$0")/.." && pwd)/../shared/data
out=$build/bench
mkdir -p "$out"
echo "== segmentation speed (Google Benchmark, mOSD frames)"
"$build/bench/segmentation_bench" --benchmark_out="$out/segmentation_bench.json" \
  --benchmark_out_format=json
echo "== shape recognizer (Google Benchmark, synthetic views)"
"$build/bench/shape_bench" --benchmark_out="$out/shape_bench.json" \
  --benchmark_out_format=json
echo "== end to end per scene, training, adding an object (Google Benchmark, synthetic)"
"$build/bench/pipeline_bench" --benchmark_out="$out/pipeline_bench.json" \
  --benchmark_out_format=json
echo "== recognizer speed (Google Benchmark, COIL-100 4-view protocol)"
"$build/bench/recognizers_bench" --benchmark_out="$out/recognizers_bench.json" \
  --benchmark_out_format=json
for spec in hs_histogram sift_match; do
  echo "== COIL-100 4-view accuracy of $spec"
  "$(dirname "$0")/coil_4view.sh" "$objrec" "$spec" "$out/coil_4view_$spec" --threads 1
done
if [ -d "$data/mosd_test/test" ]; then
  for method in paper organized split; do
    echo "== objrec eval segment --method $method on mOSD"
    "$objrec" --threads 1 eval segment --dataset "$data/mosd_test/test" --method "$method" \
      --out "$out/mosd"
  done
else
  echo "skipping mOSD evaluations: $data/mosd_test is absent"
fi
