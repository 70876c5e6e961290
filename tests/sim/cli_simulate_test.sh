#!/usr/bin/env bash
# End-to-end test of `onlinesurg simulate`: usage BIN DATA_DIR.
set -u
bin="$1"
data="$2"
source "$(dirname "$0")/../cli/fail_lib.sh"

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

# The default pattern is the embedded one (125x125 cells).
python3 -c "import json; j=json.load(open('$tmp/result.json')); assert j['projector']['pattern_size']==[125,125]" \
  || fail "default pattern is not the embedded 125x125 one"
"$bin" simulate --scene plane --resolution 32 --samples 1 --pattern-size 20 -o "$tmp/random" --json \
  >"$tmp/random.json" || fail "random pattern render failed"
python3 -c "import json; j=json.load(open('$tmp/random.json')); assert j['projector']['pattern_size']==[20,20]" \
  || fail "--pattern-size ignored"

# Table 3.3 (one Hamming distance to stay quick): JSON rows with the dissertation's numbers beside
# ours, every decoding right, the pictures written.
"$bin" experiment decoding --help | grep -q -- "--hamming" || fail "experiment decoding --help"
"$bin" experiment decoding --hamming 8 --samples 1 -o "$tmp/table" --json >"$tmp/table.json" \
  2>"$tmp/stderr" || fail "experiment decoding failed: $(cat "$tmp/stderr")"
python3 - "$tmp/table.json" <<'PY' || fail "bad decoding table"
import json, sys
j = json.load(open(sys.argv[1]))
rows = j["rows"]
assert len(rows) == 8, len(rows)
for r in rows:
    assert r["min_distance"] == 8 and "reference" in r
    assert r["agreement"] >= 0.99, r
best = [r for r in rows if r["noise_sigma"] == 0 and r["projector_rotation_deg"] == 0]
assert all(r["cells_correct"] >= r["reference"]["decoded"] for r in best), best
PY
for f in decoding_table.csv decoding_chart.png d8_noise0.00_level1_rot0.0_decoded.png; do
  [ -s "$tmp/table/$f" ] || fail "missing experiment output $f"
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
expect2 "$bin" simulate --scene plane --pattern "$data/pattern/pattern_125_7_8.png" --pattern-size 9 -o "$tmp/x"
expect2 "$bin" experiment decoding --hamming 5
expect2 "$bin" experiment decoding --samples 3
expect2 "$bin" experiment
echo '{"objects": [{"type": "plane", "colour": 1}]}' >"$tmp/bad.json"
expect2 "$bin" simulate --scene "$tmp/bad.json" -o "$tmp/x"
# Inputs are never overwritten.
cp "$data/calibration/naneye_stereo.yaml" "$tmp/calibration.yaml"
expect2 "$bin" simulate --scene plane --calibration "$tmp/calibration.yaml" -o "$tmp"
echo "ok"
