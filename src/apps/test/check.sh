# Shared by the CLI shell tests (source it): a temporary folder $out removed on exit, and
#   check "description" "shell condition"   -> prints "ok   ..." or "FAIL ...", counts both
#   finish                                   -> prints "N passed, M failed"; status 1 on failures
# Tests that need their own EXIT trap set it after sourcing and remove $out themselves.
passed=0
failed=0
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
check() {
  if eval "$2"; then echo "ok   $1"; passed=$((passed + 1)); else echo "FAIL $1"; failed=$((failed + 1)); fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
