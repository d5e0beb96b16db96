# Helpers for the integration tests. Each test sources this file.
set -u
failures=0
# expect_fail DESCRIPTION PATTERN COMMAND...: the command must exit non-zero
# and print PATTERN (a grep -E pattern) on stderr in one line.
expect_fail() {
  local what=$1 pattern=$2
  shift 2
  local err status
  err=$("$@" 2>&1 >/dev/null) && status=0 || status=$?
  if [ "$status" -eq 0 ]; then
    echo "FAIL: $what: exit 0, expected an error"; failures=$((failures + 1)); return
  fi
  if ! grep -qE -- "$pattern" <<<"$err"; then
    echo "FAIL: $what: message '$err' lacks /$pattern/"; failures=$((failures + 1)); return
  fi
  if [ "$(wc -l <<<"$err")" -ne 1 ]; then
    echo "FAIL: $what: error is not one line: $err"; failures=$((failures + 1)); return
  fi
  echo "ok: $what -> $err"
}
# expect_ok DESCRIPTION PATTERN COMMAND...: exit 0 and stdout matches PATTERN.
expect_ok() {
  local what=$1 pattern=$2
  shift 2
  local out status
  out=$("$@" 2>/dev/null) && status=0 || status=$?
  if [ "$status" -ne 0 ]; then
    echo "FAIL: $what: exit $status"; failures=$((failures + 1)); return
  fi
  if ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $what: output lacks /$pattern/:"; echo "$out" | head -20; failures=$((failures + 1)); return
  fi
  echo "ok: $what"
}
finish() {
  if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
  echo "all checks passed"
}
# expect_error DESCRIPTION PATTERN COMMAND...: the command must exit with
# status 1 within 20 s and print exactly one line on stderr, starting with
# "objrec: error:" and matching PATTERN. Unless the program is built with
# AddressSanitizer (which reserves terabytes of address space), it runs with
# its virtual memory limited to 3 GB.
expect_error() {
  local what=$1 pattern=$2
  shift 2
  local err status limit=""
  if ! ldd "$1" 2>/dev/null | grep -q libasan; then limit="ulimit -v 3000000;"; fi
  err=$(bash -c "$limit"' timeout 20 "$@"' _ "$@" 2>&1 >/dev/null) && status=0 || status=$?
  if [ "$status" -ne 1 ]; then
    echo "FAIL: $what: exit $status (expected 1): $(head -c 300 <<<"$err")"
    failures=$((failures + 1)); return
  fi
  if [ "$(wc -l <<<"$err")" -ne 1 ] || [[ "$err" != "objrec: error: "* ]]; then
    echo "FAIL: $what: not one 'objrec: error:' line: $(head -c 300 <<<"$err")"
    failures=$((failures + 1)); return
  fi
  if ! grep -qE -- "$pattern" <<<"$err"; then
    echo "FAIL: $what: message '$err' lacks /$pattern/"; failures=$((failures + 1)); return
  fi
  echo "ok: $what -> $(head -c 200 <<<"$err")"
}
