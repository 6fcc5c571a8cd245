# Shared by the shell integration tests (sourced, after `tmp` is set): a pass/fail tally and the checks.
#   check NAME STATUS       counts STATUS 0 as a pass, else prints "FAIL: NAME". Take the status into a
#                           variable right after the command: in `check "$(cmd)" $?` the $? would be the
#                           command substitution's.
#   expect_exit NAME CODE CMD...   runs CMD (stdout to $tmp/out, stderr to $tmp/err) and checks its exit
#                           code; on a failure the message shows the end of its stderr.
#   finish NAME             prints the tally and returns non-zero if any check failed (the script's last line).
fail=0; pass=0
check() {
  if [ "$2" -eq 0 ]; then pass=$((pass + 1)); else echo "FAIL: $1"; fail=$((fail + 1)); fi
}
expect_exit() {
  local name=$1 code=$2; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"; local got=$?
  [ "$got" -eq "$code" ]; local ok=$?  # taken before the message's $(tail ...), which would reset $?
  check "$name (exit $got, want $code): $(tail -c 400 "$tmp/err")" $ok
}
finish() {
  echo "$1: $pass passed, $fail failed"
  [ "$fail" -eq 0 ]
}
