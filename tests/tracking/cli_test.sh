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
# Joint-space sequences: joints.csv + robot.json as the prediction source.
"$cli" -q track synth -o "$dir/js" --frames 12 --joint-space --no-exit --no-occlusion --json >"$dir/js.json" || fail "synth --joint-space"
for f in joints.csv robot.json robot_true.json kinematics.csv; do
  [ -f "$dir/js/$f" ] || fail "missing joint-space output $f"
done
"$cli" -q track "$dir/js" --robot "$dir/js/robot.json" --json -o "$dir/jsout" >"$dir/jstrack.json" || fail "track --robot exit code"
"$cli" -q track "$dir/js" --json -o "$dir/jsout_csv" >"$dir/jstrack_csv.json" || fail "track (kinematics.csv) of joint-space sequence"
python3 - "$dir/jstrack.json" "$dir/jstrack_csv.json" <<'PY' || fail "track --robot json"
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a["frames"] == 12 and "joints.csv" in a["prediction_source"], a
# The same predictions whether from joints + robot.json or from the written kinematics.csv.
assert abs(a["prediction_tip_error"]["mean_px"] - b["prediction_tip_error"]["mean_px"]) < 1e-6, (a, b)
assert a["prediction_tip_error"]["mean_px"] > 10 and a["tip_error"]["mean_px"] < 5, a
PY
# Bad robot descriptions and joint files: exit 2 with the file and the field named.
python3 - "$dir/js/robot.json" "$dir/bad_robot.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); del d["base_to_base"]
json.dump(d, open(sys.argv[2], "w"))
PY
"$cli" -q track "$dir/js" --robot "$dir/bad_robot.json" -o "$dir/x1" 2>"$dir/err1"; [ $? -eq 2 ] || fail "bad robot.json should exit 2"
grep -q "bad_robot.json" "$dir/err1" && grep -q "base_to_base" "$dir/err1" || fail "bad robot.json error must name file and field: $(cat "$dir/err1")"
echo '{"instrument_arm": ' >"$dir/broken.json"
"$cli" -q track "$dir/js" --robot "$dir/broken.json" -o "$dir/x2" >/dev/null 2>&1; [ $? -eq 2 ] || fail "unparsable robot.json should exit 2"
echo "0,1,2" >"$dir/bad_joints.csv"
"$cli" -q track "$dir/js" --robot "$dir/js/robot.json" --joints "$dir/bad_joints.csv" -o "$dir/x3" 2>"$dir/err3"; [ $? -eq 2 ] || fail "bad joints.csv should exit 2"
grep -q "bad_joints.csv" "$dir/err3" || fail "bad joints.csv error must name the file"
"$cli" -q track "$dir/js" --joints "$dir/js/joints.csv" -o "$dir/x4" >/dev/null 2>&1; [ $? -eq 2 ] || fail "--joints without --robot should exit 2"
# Ray-traced sequences (--render, small): camera.yaml written, `track DIR` undistorts and scores.
"$cli" -q track synth --render -o "$dir/r" --frames 3 --width 180 --height 144 --samples 1 --threads 1 --smoke 0.3 --crossing --json >"$dir/r.json" || fail "synth --render"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['rendered'] and d['width']==180 and d['smoke']==0.3 and d['crossing'], d" "$dir/r.json" || fail "synth --render json"
for f in camera.yaml kinematics.csv ground_truth.csv frames/000002.png; do
  [ -f "$dir/r/$f" ] || fail "missing rendered output $f"
done
"$cli" -q track synth --render -o "$dir/rx" --blur 0 >/dev/null 2>"$dir/err_r"; [ $? -eq 2 ] || fail "--blur 0 should exit 2"
grep -q -- "--blur" "$dir/err_r" || fail "--blur 0 error must name the option: $(cat "$dir/err_r")"
"$cli" -q track "$dir/r" --json -o "$dir/rout" >"$dir/rtrack.json" || fail "track rendered"
# --gt: the EndoVis pose JSON and the plain tip CSV score like ground_truth.csv.
python3 - "$dir/seq/ground_truth.csv" "$dir/gt.json" "$dir/gt.csv" <<'PY'
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
entries, tips = [], ["frame,tip_x,tip_y"]
for i, r in enumerate(rows):
    hx, hy, ex, ey = (float(r[k]) for k in ("head_x", "head_y", "shaft_end_x", "shaft_end_y"))
    ann = []
    if not math.isnan(hx):
        ann = [{"class": "LeftClasperPoint", "id": "tool1", "x": hx, "y": hy - 2},
               {"class": "RightClasperPoint", "id": "tool1", "x": hx, "y": hy + 2},
               {"class": "HeadPoint", "id": "tool1", "x": ex, "y": ey}]
        tips.append(f"{i},{hx!r},{hy!r}")
    entries.append({"annotations": ann, "class": "image", "filename": f"/x/img_{i + 1:06d}_raw.png"})
json.dump(entries, open(sys.argv[2], "w"))
open(sys.argv[3], "w").write("\n".join(tips) + "\n")
PY
"$cli" -q track "$dir/seq" --gt "$dir/gt.json" --json -o "$dir/g1" >"$dir/g1.json" || fail "track --gt json"
"$cli" -q track "$dir/seq" --gt "$dir/gt.csv" --json -o "$dir/g2" >"$dir/g2.json" || fail "track --gt csv"
python3 - "$dir/track2.json" "$dir/g1.json" "$dir/g2.json" <<'PY' || fail "--gt scores differ from ground_truth.csv"
import json, sys
a, b, c = (json.load(open(p)) for p in sys.argv[1:])
for d in (b, c):
    assert d["tip_error"]["frames"] == a["tip_error"]["frames"], (a, d)
    assert abs(d["tip_error"]["mean_px"] - a["tip_error"]["mean_px"]) < 1e-9, (a, d)
PY
echo '[{"annotations": [{"class": "HeadPoint", "id": "tool1", "x": "left", "y": 2}]}]' >"$dir/bad_gt.json"
"$cli" -q track "$dir/seq" --gt "$dir/bad_gt.json" -o "$dir/g3" 2>"$dir/err_gt"; [ $? -eq 2 ] || fail "bad --gt should exit 2"
grep -q "bad_gt.json" "$dir/err_gt" || fail "bad --gt error must name the file: $(cat "$dir/err_gt")"
"$cli" -q track "$dir/seq" --gt "$dir/none.json" -o "$dir/g4" >/dev/null 2>&1; [ $? -eq 2 ] || fail "missing --gt should exit 2"
echo "tracking CLI OK"
