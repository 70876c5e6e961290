#!/usr/bin/env bash
# End-to-end test of `onlinesurg simulate`: usage BIN DATA_DIR.
set -u
bin="$1"
data="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" simulate --help | grep -q -- "--projector-rotation" || fail "--help lacks options"

# A small render with every ground-truth file, JSON on stdout only.
"$bin" simulate --scene tilted --distance 8 --resolution 48 --samples 1 --noise 0.1 --seed 3 \
  -o "$tmp/out" --json >"$tmp/result.json" 2>"$tmp/stderr" || fail "simulate failed: $(cat "$tmp/stderr")"
python3 -c "import json,sys; j=json.load(open('$tmp/result.json')); assert j['image_size']==[48,48]; \
assert j['ground_truth']['disparity_valid_fraction']>0.99; assert len(j['outputs'])>=15" || fail "bad JSON result"
for f in left.png right.png depth_left.pfm depth_right.pfm disparity.pfm cells_left.pfm cells_left.png \
         calibration.yaml calibration_true.yaml rectification.yaml pattern.png simulation.json; do
  [ -s "$tmp/out/$f" ] || fail "missing output $f"
done

# A scene file with a mesh relative to it, 16-bit, perturbed calibration.
"$bin" simulate --scene "$data/sim/example_scene.json" --resolution 40 --samples 1 --bits 16 \
  --perturb-focal 1 --perturb-rotation 0.1 -o "$tmp/file" -q >/dev/null || fail "scene file render failed"
cmp -s "$tmp/file/calibration.yaml" "$tmp/file/calibration_true.yaml" && fail "perturbed calibration equals the true one"

# Bad input: exit code 2 with a message.
expect2() {
  "$@" >/dev/null 2>"$tmp/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "expected exit 2, got $rc: $*"
  [ -s "$tmp/err" ] || fail "no error message: $*"
}
expect2 "$bin" simulate --scene no_such_scene.json -o "$tmp/x"
expect2 "$bin" simulate --scene plane --samples 3 -o "$tmp/x"
expect2 "$bin" simulate --scene plane --brightness 3 -o "$tmp/x"
expect2 "$bin" simulate --scene plane --distance -1 -o "$tmp/x"
expect2 "$bin" simulate --scene plane --pattern "$tmp/missing.png" -o "$tmp/x"
expect2 "$bin" simulate --scene plane
echo '{"objects": [{"type": "plane", "colour": 1}]}' >"$tmp/bad.json"
expect2 "$bin" simulate --scene "$tmp/bad.json" -o "$tmp/x"
# Inputs are never overwritten.
cp "$data/calibration/naneye_stereo.yaml" "$tmp/calibration.yaml"
expect2 "$bin" simulate --scene plane --calibration "$tmp/calibration.yaml" -o "$tmp"
echo "ok"
