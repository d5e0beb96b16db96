#!/usr/bin/env bash
# Runs each libFuzzer harness of a fuzz build for a set time.
#   scripts/fuzz.sh BUILD_DIR SECONDS [HARNESS...]   (default: every harness)
# Each harness keeps its corpus in BUILD_DIR/fuzz/corpus/<harness> (started
# from the generated seeds), writes crashes to BUILD_DIR/fuzz/crashes/ and its
# log to BUILD_DIR/fuzz/logs/<harness>.log, and gets one summary line:
# executions, executions per second, coverage (cov) and features (ft).
# Exits 1 when a harness found a crash, a leak, a timeout or ran out of memory.
# FUZZ_RUNS=N stops a harness after N executions (if that comes before
# SECONDS). Scratch files go to a fresh folder in /dev/shm when it exists.
set -uo pipefail
build=$1 seconds=$2
shift 2
dir=$build/fuzz
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(fuzz_pcd fuzz_camera_json fuzz_frame_folder fuzz_image_crop fuzz_dataset
             fuzz_recognizer_spec fuzz_config fuzz_load_hs_histogram fuzz_load_sift_match
             fuzz_load_shape fuzz_load_silhouette fuzz_load_correlogram fuzz_load_bow
             fuzz_load_bow_fused fuzz_load_fusion)
fi
mkdir -p "$dir/corpus" "$dir/crashes" "$dir/logs"
failed=0
for h in "${harnesses[@]}"; do
  seeds=$dir/seeds/${h#fuzz_}
  corpus=$dir/corpus/$h
  log=$dir/logs/$h.log
  mkdir -p "$corpus"
  # Scratch files of the harnesses go to a private folder, removed after.
  if [ -d /dev/shm ] && [ -w /dev/shm ]; then
    scratch=$(mktemp -d /dev/shm/objrec_fuzz.XXXXXX)
  else
    scratch=$(mktemp -d)
  fi
  TMPDIR=$scratch ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$dir/$h" -max_total_time="$seconds" ${FUZZ_RUNS:+-runs=$FUZZ_RUNS} -timeout=20 -rss_limit_mb=2560 \
    -malloc_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$dir/crashes/$h-" \
    "$corpus" "$seeds" >"$log" 2>&1
  status=$?
  rm -rf "$scratch"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$')
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*')
  if [ "$status" -eq 0 ]; then
    result=ok
  else
    result="FAILED (exit $status, see $log)"
    failed=1
  fi
  printf '%-24s %10s execs %7s exec/s  cov %5s  ft %6s  %s\n' "$h" "${execs:-?}" \
    "${speed:-?}" "${cov:-?}" "${ft:-?}" "$result"
done
exit $failed
