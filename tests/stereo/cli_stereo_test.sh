#!/usr/bin/env bash
# End-to-end test of `onlinesurg stereo`: usage BIN DATA_DIR. The simulator makes the test pair.
set -u
bin="$1"
data="$2"
source "$(dirname "$0")/../cli/fail_lib.sh"

"$bin" stereo --help | grep -q -- "--pattern" || fail "--help lacks --pattern"
"$bin" simulate --scene tissue --distance 8 -o "$tmp/sim" -q >/dev/null || fail "simulate failed"

# One pair, undistorted with its calibration, GCPs from the decoded pattern.
"$bin" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" --calib "$tmp/sim/calibration.yaml" \
  --pattern "$data/pattern/pattern_125_7_8.png" -o "$tmp/out/tissue" --json >"$tmp/one.json" \
  2>"$tmp/err" || fail "stereo failed: $(cat "$tmp/err")"
python3 - "$tmp/one.json" <<'PY' || fail "bad stereo JSON"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["width"] == 250 and j["height"] == 250
g = j["pattern_gcps"]
assert g["gcps"] > 500 and g["gcps"] == j["gcps"], g
assert j["gcp_clusters"] > 0
assert j["invalid_pixels"] < 250 * 250 // 5
PY
for f in tissue.pfm tissue.png tissue_gcps.csv; do [ -s "$tmp/out/$f" ] || fail "missing $f"; done
[ "$(wc -l <"$tmp/out/tissue_gcps.csv")" -gt 500 ] || fail "GCP CSV too short"

# The GCP CSV feeds back in with --gcps.
"$bin" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" --calib "$tmp/sim/calibration.yaml" \
  --gcps "$tmp/out/tissue_gcps.csv" -o "$tmp/out/again" --json >"$tmp/again.json" || fail "--gcps run failed"
python3 -c "import json; j=json.load(open('$tmp/again.json')); assert j['gcps'] > 500" || fail "--gcps not read"

# Batch mode: a folder of pairs, one of them broken; the good one still gets its result.
mkdir -p "$tmp/pairs/good" "$tmp/pairs/broken"
cp "$tmp/sim/left.png" "$tmp/pairs/good/left.png"; cp "$tmp/sim/right.png" "$tmp/pairs/good/right.png"
cp "$tmp/sim/left.png" "$tmp/pairs/broken/left.png"; echo "not a png" >"$tmp/pairs/broken/right.png"
"$bin" stereo --pairs "$tmp/pairs" -o "$tmp/batch" --json >"$tmp/batch.json" 2>/dev/null
rc=$?
[ $rc -eq 1 ] || fail "batch with a broken pair: expected exit 1, got $rc"
python3 - "$tmp/batch.json" <<'PY' || fail "bad batch summary"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["pairs"] == 2 and j["failed"] == 1, j
by_name = {r["name"]: r for r in j["results"]}
assert "error" in by_name["broken"] and "right.png" in by_name["broken"]["error"]
assert by_name["good"]["width"] == 250
PY
[ -s "$tmp/batch/good.pfm" ] || fail "batch output missing"

# Fig. 3.20 on the simulated slanted plane: the GCPs decoded from the pattern, after 4 BP
# iterations, beat smoothness alone after 8 (the text's claim), and census beats AD.
"$bin" experiment gcp --json -o "$tmp/fig320" >"$tmp/gcp.json" 2>"$tmp/err" || fail "experiment gcp: $(cat "$tmp/err")"
python3 - "$tmp/gcp.json" <<'PY' || fail "experiment gcp result"
import json, sys
j = json.load(open(sys.argv[1]))
runs = {r["name"]: r for r in j["runs"]}
assert j["gcps"]["count"] > 500, j["gcps"]
assert j["gcp_after_4_beats_smoothness_after_8"] is True
assert runs["ad_4it_gcp"]["bad_percent"] < runs["ad_8it_smoothness_only"]["bad_percent"]
assert runs["census_8it_gcp"]["bad_percent"] < runs["ad_8it_gcp"]["bad_percent"]
assert all(r["evaluated_pixels"] > 40000 for r in j["runs"])
PY
[ -s "$tmp/fig320/census_8it_gcp.png" ] || fail "experiment gcp pictures"
"$bin" experiment optimizers --help | grep -q -- "--iterations" || fail "experiment optimizers --help"

# Batch memory does not grow with the number of pairs: peak RSS of 10 pairs vs 2 (one worker).
# Not under AddressSanitizer (its quarantine keeps freed memory, so RSS grows by design).
if [ -x /usr/bin/time ] && [ "${ONLINESURG_SANITIZED:-0}" != 1 ]; then
  for n in 2 10; do
    mkdir -p "$tmp/many$n"
    for i in $(seq 1 "$n"); do
      cp "$tmp/sim/left.png" "$tmp/many$n/p${i}_left.png"
      cp "$tmp/sim/right.png" "$tmp/many$n/p${i}_right.png"
    done
    /usr/bin/time -f "%M" -o "$tmp/rss$n" "$bin" stereo --pairs "$tmp/many$n" -o "$tmp/manyout$n" \
      --jobs 1 -q >/dev/null 2>&1 || fail "batch of $n pairs failed"
    [ "$(ls "$tmp/manyout$n"/*.pfm | wc -l)" -eq "$n" ] || fail "batch of $n pairs: missing outputs"
  done
  rss2=$(tail -1 "$tmp/rss2"); rss10=$(tail -1 "$tmp/rss10")
  # Same peak up to allocator noise: at most 5 % + 2 MB more for five times the pairs.
  [ "$rss10" -le $((rss2 + rss2 / 20 + 2048)) ] || fail "batch peak RSS grows: ${rss2} kB (2 pairs) vs ${rss10} kB (10)"
fi

# Bad input: exit 2 with a message; inputs never overwritten.
expect2() {
  "$@" >/dev/null 2>"$tmp/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "expected exit 2, got $rc: $*"
  [ -s "$tmp/err" ] || fail "no error message: $*"
}
echo "garbage" >"$tmp/corrupt.png"
expect2 "$bin" stereo "$tmp/corrupt.png" "$tmp/sim/right.png" -o "$tmp/x"
grep -q "corrupt.png" "$tmp/err" || fail "error does not name the corrupt file"
expect2 "$bin" stereo "$tmp/sim/left.png" "$tmp/missing.png" -o "$tmp/x"
expect2 "$bin" stereo "$tmp/sim/left.png" "$tmp/sim/disparity.png" -o "$tmp/x"  # sizes differ (the colour map has a legend)
expect2 "$bin" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" --optimizer simplex -o "$tmp/x"
expect2 "$bin" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" --pattern "$tmp/sim/left.png" -o "$tmp/x"
printf 'x,y\n1,2\n' >"$tmp/bad_gcps.csv"
expect2 "$bin" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" --gcps "$tmp/bad_gcps.csv" -o "$tmp/x"
expect2 "$bin" experiment gcp --scene cube
expect2 "$bin" experiment gcp --noise 2
expect2 "$bin" experiment optimizers --iterations 0
cp "$tmp/sim/left.png" "$tmp/keep.png"
before="$(md5sum <"$tmp/keep.png")"
expect2 "$bin" stereo "$tmp/keep.png" "$tmp/sim/right.png" -o "$tmp/keep"
[ "$(md5sum <"$tmp/keep.png")" = "$before" ] || fail "an input was overwritten"
echo "ok"
