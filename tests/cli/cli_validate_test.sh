#!/usr/bin/env bash
# Issue 14, runaway resources and nonsense accepted silently: every command refuses them quickly
# with exit 2 (exit 1 + NaN for points that cannot be mapped) and names the limit or the reason.
# Usage: cli_validate_test.sh BIN DATA_DIR
set -u
bin="$1"
data="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failed=0
fail() { echo "FAIL: $*" >&2; failed=1; }

# expect CODE PATTERN COMMAND...: exit CODE within 60 s, stderr matching PATTERN (grep -E).
expect() {
  local want="$1" pattern="$2"
  shift 2
  timeout 60 "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" != "$want" ]; then
    fail "exit $got, expected $want: $* ($(head -c 300 "$tmp/err"))"
  elif [ -n "$pattern" ] && ! grep -Eq -- "$pattern" "$tmp/err"; then
    fail "message lacks '$pattern': $* ($(head -c 300 "$tmp/err"))"
  else
    echo "ok   $want: $*"
  fi
}

"$bin" -q simulate --scene plane --samples 1 -o "$tmp/sim" >/dev/null || fail "simulate failed"
left="$tmp/sim/left.png"
right="$tmp/sim/right.png"
pattern="$data/pattern/pattern_125_7_8.png"

# --- stereo ---------------------------------------------------------------------------------
# (1/α)² phases: 1e-9 looped forever, 0.001 gave 0 GCPs silently; one range with pattern decode.
expect 2 "pattern-alpha" "$bin" stereo "$left" "$right" --pattern "$pattern" --pattern-alpha 1e-9 -o "$tmp/s1"
expect 2 "pattern-alpha" "$bin" stereo "$left" "$right" --pattern "$pattern" --pattern-alpha 0.001 -o "$tmp/s1"
expect 2 "alpha" "$bin" pattern decode "$left" --pattern "$pattern" --alpha 0.001 -o "$tmp/d.png"
# GCP disparities outside 0..D-1.
printf 'x,y,disparity\n10,10,5\n20,20,100\n' >"$tmp/far_gcps.csv"
expect 2 "far_gcps.csv.*outside the labels 0\.\.63" "$bin" stereo "$left" "$right" --gcps "$tmp/far_gcps.csv" -o "$tmp/s2"
printf 'x,y,disparity\n10,10,-3\n' >"$tmp/neg_gcps.csv"
expect 2 "neg_gcps.csv" "$bin" stereo "$left" "$right" --gcps "$tmp/neg_gcps.csv" -o "$tmp/s2"
# Memory budget pixels x labels, before any cost volume: a 6000x6000 PNG (under max_image_pixels).
python3 - "$tmp/big_left.png" 6000 6000 <<'PY'
import struct, sys, zlib
path, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
raw = zlib.compress((b"\x00" + b"\x80" * w) * h, 9)
open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
                       + chunk(b"IDAT", raw) + chunk(b"IEND", b""))
PY
cp "$tmp/big_left.png" "$tmp/big_right.png"
expect 2 "max_cost_volume" "$bin" stereo "$tmp/big_left.png" "$tmp/big_right.png" -o "$tmp/s3"
expect 2 "max_cost_volume" "$bin" stereo "$left" "$right" --max-cost-volume 1000 -o "$tmp/s3"
[ ! -e "$tmp/s3.pfm" ] || fail "a refused stereo run wrote its output"
# A baseline along the optical axis cannot be rectified.
sed 's/data: \[ -1.20088, -0.00424, 0.01008 \]/data: [ 0.01, 0.0, 1.2 ]/' \
  "$data/calibration/naneye_stereo.yaml" >"$tmp/forward.yaml"
grep -q "1.2 \]" "$tmp/forward.yaml" || fail "forward.yaml not made"
expect 2 "forward.yaml.*optical axis" "$bin" stereo "$left" "$right" --calib "$tmp/forward.yaml" -o "$tmp/s4"
expect 2 "jobs" "$bin" stereo --pairs "$tmp/sim" --jobs -3 -o "$tmp/s5"
expect 2 "iterations" "$bin" stereo "$left" "$right" --iterations 2000000000 -o "$tmp/s5"

# --- simulate: the calibration's own size under the --resolution cap ---------------------------
sed 's/^image_width: 250/image_width: 6000/; s/^image_height: 250/image_height: 6000/;
     s/data: \[ -0.4[45], .* \]/data: [ 0.0, 0.0, 0.0, 0.0, 0.0 ]/;
     s/data: \[ 21[56].*, 1.0 \]/data: [ 2000.0, 0.0, 3000.0, 0.0, 2000.0, 3000.0, 0.0, 0.0, 1.0 ]/' \
  "$data/calibration/naneye_stereo.yaml" >"$tmp/huge.yaml"
grep -q "0.0, 0.0, 0.0, 0.0, 0.0" "$tmp/huge.yaml" || fail "huge.yaml not made"
expect 2 "huge.yaml.*render cap" "$bin" simulate --calibration "$tmp/huge.yaml" -o "$tmp/h"
expect 2 "seed" "$bin" simulate --seed -1 -o "$tmp/h"
expect 2 "distance" "$bin" simulate --distance nan -o "$tmp/h"

# --- pattern: sizes are not wrapped --------------------------------------------------------
expect 2 "99999999999" "$bin" pattern generate --size 99999999999 -o "$tmp/p.png"
expect 2 "99999999999x5" "$bin" pattern bound --size 99999999999x5
expect 2 "seed" "$bin" pattern generate --size 40 --seed -1 -o "$tmp/p.png"

# --- distort / undistort: points that cannot be mapped are NaN, exit 1 ----------------------
cat >"$tmp/barrel.yaml" <<'Y'
%YAML:1.0
---
image_width: 400
image_height: 300
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500.0, 0.0, 200.0, 0.0, 500.0, 150.0, 0.0, 0.0, 1.0 ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.3, 0.0, 0.0, 0.0, 0.0 ]
Y
printf 'x,y\n0.1,0.2\n2.0,0.0\n1e308,1e308\n' >"$tmp/points.csv"
expect 1 "2 point.*could not be distorted.*point 2" "$bin" distort --camera "$tmp/barrel.yaml" --points "$tmp/points.csv" -o "$tmp/d.csv"
python3 - "$tmp/d.csv" <<'PY' || fail "distort output"
import csv, math, sys
rows = list(csv.reader(open(sys.argv[1])))[1:]
u = [[float(v) for v in r] for r in rows]
assert len(u) == 3 and all(math.isfinite(v) for v in u[0]), u
assert all(math.isnan(v) for v in u[1] + u[2]), u
PY

# --- handeye -------------------------------------------------------------------------------
station() {  # station TX BOTTOM_ROW: identity rotation, translation (TX, 0, 100)
  cat <<S
   -
      T_base_gripper: !!opencv-matrix
         rows: 4
         cols: 4
         dt: d
         data: [ 1, 0, 0, $1, 0, 1, 0, 0, 0, 0, 1, 100, $2 ]
      T_cam_target: !!opencv-matrix
         rows: 4
         cols: 4
         dt: d
         data: [ 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 200, 0, 0, 0, 1 ]
S
}
{ echo "%YAML:1.0"; echo "stations:"; for i in 1 2 3 4 5 6; do station 10 "0, 0, 0, 1"; done; } >"$tmp/same.yaml"
expect 2 "same.yaml.*degenerate" "$bin" handeye "$tmp/same.yaml"
{ echo "%YAML:1.0"; echo "stations:"; station 1e308 "0, 0, 0, 1"; for i in 1 2 3; do station 10 "0, 0, 0, 1"; done; } >"$tmp/far.yaml"
expect 2 "far.yaml.*kMaxHandEyeTranslationMm" "$bin" handeye "$tmp/far.yaml"
{ echo "%YAML:1.0"; echo "stations:"; station 10 "1, 2, 3, 4"; for i in 1 2 3; do station 10 "0, 0, 0, 1"; done; } >"$tmp/row.yaml"
expect 2 "row.yaml.*bottom row" "$bin" handeye "$tmp/row.yaml"
{ echo "%YAML:1.0"; echo "stations:"; for i in $(seq 1 2000); do station "$i" "0, 0, 0, 1"; done; } >"$tmp/many.yaml"
expect 2 "many.yaml.*max_stations" "$bin" handeye "$tmp/many.yaml"

# --- gesture: counts bounded before allocating, models validated after reading ----------------
expect 2 "teacher-demos" "$bin" gesture synth --teacher-demos 2000000000 -o "$tmp/g1"
expect 2 "users" "$bin" gesture eval --users 100000000
expect 2 "kMaxSyntheticDemos" "$bin" gesture eval --users 20000 --user-demos 10
expect 2 "seed" "$bin" gesture synth --seed -1 -o "$tmp/g1"
expect 2 "spacing" "$bin" gesture eval --spacing 1e-300
"$bin" -q gesture synth --teacher-demos 1 --teacher-null-demos 0 --users 0 -o "$tmp/g" >/dev/null ||
  fail "gesture synth failed"
demo="$(find "$tmp/g" -name '*.csv' | head -1)"
python3 - "$data/gesture/default_model.json" "$tmp" <<'PY'
import json, sys
base = json.load(open(sys.argv[1]))
def variant(name, edit):
    m = json.loads(json.dumps(base))
    edit(m)
    json.dump(m, open(f"{sys.argv[2]}/{name}.json", "w"))
variant("spacing", lambda m: m["options"].__setitem__("spacing_mm", 1e-300))
variant("version", lambda m: m.__setitem__("version", 99))
variant("min_symbols", lambda m: m["options"].__setitem__("min_symbols", 2e9))
variant("flat", lambda m: m["normalizer"].__setitem__("maximum", m["normalizer"]["minimum"]))
PY
expect 0 "" "$bin" gesture recognize --model "$data/gesture/default_model.json" "$demo"
expect 2 "spacing.json.*spacing_mm" "$bin" gesture recognize --model "$tmp/spacing.json" "$demo"
expect 2 "version.json.*version" "$bin" gesture recognize --model "$tmp/version.json" "$demo"
expect 2 "min_symbols.json.*min_symbols" "$bin" gesture recognize --model "$tmp/min_symbols.json" "$demo"
expect 2 "flat.json.*normalizer" "$bin" gesture recognize --model "$tmp/flat.json" "$demo"

# --- other numeric options -------------------------------------------------------------------
expect 2 "seed" "$bin" track synth --seed -1 -o "$tmp/t"
expect 2 "frames" "$bin" track synth --frames -5 -o "$tmp/t"
expect 2 "focal" "$bin" stereo-design --focal nan
expect 2 "tau" "$bin" gaze --tau nan

[ "$failed" = 0 ] && echo "ok"
exit "$failed"
