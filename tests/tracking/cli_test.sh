#!/usr/bin/env bash
# End-to-end test of `onlinesurg track synth` and `onlinesurg track DIR`.
set -u
cli=${1:?usage: cli_test.sh ONLINESURG_BINARY}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cli" track --help >/dev/null || fail "track --help"
"$cli" track synth --help >/dev/null || fail "track synth --help"
"$cli" -q track synth -o "$dir/seq" --frames 14 --json >"$dir/synth.json" || fail "synth exit code"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['frames']==14" "$dir/synth.json" || fail "synth json"
[ -f "$dir/seq/frames/000013.png" ] && [ -f "$dir/seq/kinematics.csv" ] && [ -f "$dir/seq/ground_truth.csv" ] || fail "synth outputs"
before=$(md5sum "$dir/seq/kinematics.csv")
"$cli" -q track "$dir/seq" --overlay --json -o "$dir/out" >"$dir/track.json" || fail "track exit code"
python3 - "$dir/track.json" <<'PY' || fail "track json"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["frames"] == 14 and d["ground_truth"], d
assert d["tip_error"]["mean_px"] < d["prediction_tip_error"]["mean_px"], d
PY
for f in tracked.csv summary.json error_x.png error_y.png overlays/000000.png; do
  [ -f "$dir/out/$f" ] || fail "missing output $f"
done
[ "$before" = "$(md5sum "$dir/seq/kinematics.csv")" ] || fail "input modified"
# Missing frames are reported, not fatal.
rm "$dir/seq/frames/000005.png"
"$cli" -q track "$dir/seq" --json -o "$dir/out2" >"$dir/track2.json" || fail "missing frame exit code"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['missing_frames']==1" "$dir/track2.json" || fail "missing frame count"
# Bad usage and bad input: exit code 2.
"$cli" -q track >/dev/null 2>&1; [ $? -eq 2 ] || fail "no DIR should exit 2"
"$cli" -q track "$dir/nonexistent" >/dev/null 2>&1; [ $? -eq 2 ] || fail "missing folder should exit 2"
"$cli" -q track synth -o "$dir/x" --color pink >/dev/null 2>&1; [ $? -eq 2 ] || fail "bad colour should exit 2"
mkdir -p "$dir/bad" && echo "1,2,3" >"$dir/bad/kinematics.csv"
"$cli" -q track "$dir/bad" >/dev/null 2>&1; [ $? -eq 2 ] || fail "malformed kinematics should exit 2"
echo "tracking CLI OK"
