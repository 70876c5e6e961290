# Shared by the fail-fast CLI end-to-end scripts (sourced): a scratch folder $tmp removed on exit
# and `fail MESSAGE`, which ends the script with exit 1 (check_lib.sh counts failures instead).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
