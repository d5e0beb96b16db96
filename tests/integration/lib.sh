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
  if ! grep -qE "$pattern" <<<"$err"; then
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
  if ! grep -qE "$pattern" <<<"$out"; then
    echo "FAIL: $what: output lacks /$pattern/:"; echo "$out" | head -20; failures=$((failures + 1)); return
  fi
  echo "ok: $what"
}
finish() {
  if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
  echo "all checks passed"
}
