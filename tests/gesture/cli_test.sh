#!/usr/bin/env bash
# End-to-end test of the gesture commands: exit codes, --json, atomic outputs, bad input.
set -uo pipefail
cli="${1:?usage: cli_test.sh ONLINESURG_BINARY}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME EXPECTED_EXIT COMMAND...
  local name="$1" want="$2"
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [ "$got" != "$want" ]; then
    echo "FAIL $name: exit $got, expected $want"; cat "$tmp/out" "$tmp/err"; fail=1
  else
    echo "ok   $name"
  fi
}
# A 2-state model whose states share one emission distribution: ln P(O) = Σ ln b(o_t) exactly.
cat >"$tmp/m.json" <<'J'
{"states": 2, "symbols": 3, "initial": [1, 0], "transition": [[0.5, 0.5], [0, 1]],
 "emission": [[0.5, 0.25, 0.25], [0.5, 0.25, 0.25]]}
J
printf '0 1 2\n0 0\n' >"$tmp/s.txt"
check help 0 "$cli" hmm score --help
check score 0 "$cli" hmm score --model "$tmp/m.json" --sequences "$tmp/s.txt" --json
python3 - "$tmp/out" <<'PY' || fail=1
import json, math, sys
d = json.load(open(sys.argv[1]))
ll = [s["log_likelihood"] for s in d["sequences"]]
want = [math.log(0.5) + 2 * math.log(0.25), 2 * math.log(0.5)]
assert all(abs(a - b) < 1e-9 for a, b in zip(ll, want)), (ll, want)
PY
check viterbi 0 "$cli" hmm viterbi --model "$tmp/m.json" --sequences "$tmp/s.txt"
check train 0 "$cli" -q hmm train --model "$tmp/m.json" --sequences "$tmp/s.txt" --iterations 5 -o "$tmp/t.json"
[ -s "$tmp/t.json" ] || { echo "FAIL train wrote nothing"; fail=1; }
check train-output-is-input 2 "$cli" -q hmm train --model "$tmp/m.json" --sequences "$tmp/s.txt" -o "$tmp/m.json"
printf '0 3\n' >"$tmp/bad.txt"
check symbol-out-of-range 2 "$cli" hmm score --model "$tmp/m.json" --sequences "$tmp/bad.txt"
sed 's/\[0.5, 0.5\]/[0.5, 0.6]/' "$tmp/m.json" >"$tmp/badrow.json"
check row-not-summing-to-one 2 "$cli" hmm score --model "$tmp/badrow.json" --sequences "$tmp/s.txt"
check missing-model 2 "$cli" hmm score --model "$tmp/none.json" --sequences "$tmp/s.txt"
check synth 0 "$cli" gesture synth -o "$tmp/demos" --users 1 --teacher-demos 6 --teacher-null-demos 12 --user-demos 2 --json
check gesture-train 0 "$cli" -q gesture train "$tmp/demos/teacher" -o "$tmp/model.json" --json
check recognize 0 "$cli" gesture recognize --model "$tmp/model.json" "$tmp/demos/user01/retract/000.csv" --json
python3 - "$tmp/out" <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
assert r["status"] in ("recognized", "rejected", "too_short"), r
assert len(r["end_position_right_mm"]) == 3
PY
check recognize-default-model 0 "$cli" gesture recognize "$tmp/demos/user01/knot_tying/000.csv"
check gesture-train-calibrates 0 "$cli" -q gesture train "$tmp/demos/teacher" -o "$tmp/model2.json" --json
python3 - "$tmp/out" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
c = d["calibration"]
assert c["folds"] == 5 and c["null_scores"] >= 10, c
assert d["ratio_threshold"] >= 0 and abs(d["ratio_threshold"] - c["ratio_threshold"]) < 1e-12, d
PY
check eval 0 "$cli" -q gesture eval "$tmp/demos" -o "$tmp/cm.png"
[ -s "$tmp/cm.png" ] || { echo "FAIL eval wrote no PNG"; fail=1; }
check eval-synthetic-png 0 "$cli" -q gesture eval --users 1 --teacher-demos 6 --teacher-null-demos 12 --user-demos 2 --png "$tmp/cm2.png" --json
[ -s "$tmp/cm2.png" ] || { echo "FAIL eval (synthetic) wrote no PNG"; fail=1; }
# JIGSAWS leave-one-user-out on a tiny JIGSAWS-format folder: 2 users x 2 trials, G1 = loop of the
# right hand, G2 = straight push of the left hand out and back.
python3 - "$tmp/jig" <<'PY'
import math, os, random, sys
root = sys.argv[1]
os.makedirs(f"{root}/kinematics/AllGestures"); os.makedirs(f"{root}/transcriptions")
rnd = random.Random(5)
def line(l, r):
    v = [0.0] * 76
    v[38:41] = l; v[57:60] = r; v[56] = v[75] = 0.3
    return " ".join(f"{x:.7e}" for x in v) + "\n"
for user in "BC":
    for trial in (1, 2):
        kin, tr, frame = [], [], 0
        for g in [1, 2, 1, 2, 2, 1]:
            n = rnd.randint(45, 60); start = frame + 1
            for k in range(1, n + 1):
                s = k / n; th = 2 * math.pi * s
                l = [-0.02, 0.05 + (0.03 * math.sin(math.pi * s) if g == 2 else 0), -0.1]
                r = [0.02 + (0.012 * (math.cos(th) - 1) if g == 1 else 0),
                     0.05 + (0.012 * math.sin(th) if g == 1 else 0), -0.1]
                l = [x + rnd.gauss(0, 1e-4) for x in l]; r = [x + rnd.gauss(0, 1e-4) for x in r]
                kin.append(line(l, r)); frame += 1
            tr.append(f"{start} {frame} G{g}\n")
        name = f"Suturing_{user}{trial:03d}.txt"
        open(f"{root}/kinematics/AllGestures/{name}", "w").write("".join(kin))
        open(f"{root}/transcriptions/{name}", "w").write("".join(tr))
PY
check jigsaws-help 0 "$cli" gesture jigsaws --help
check jigsaws 0 "$cli" -q gesture jigsaws "$tmp/jig" --task Suturing --json -o "$tmp/jig.png"
python3 - "$tmp/out" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
assert [u["user"] for u in d["users"]] == ["B", "C"], d["users"]
assert d["labels"] == ["G1", "G2"], d["labels"]
assert d["mean_segment_accuracy"] >= 0.9 and d["mean_frame_accuracy"] >= 0.9, d
assert d["reference"]["measured_here"] is False and d["reference"]["frame_accuracy"] == 0.8
assert d["method"] == "kinematic", d["method"]
assert d["mean_unsegmented_frame_accuracy"] >= 0.8, d
for u in d["users"]:
    assert u["unsegmented_frames"] == u["frames"] and u["decimation"] in (2, 3, 5), u
for key in ("given_segments", "unsegmented"):
    c = d["confusion"][key]
    assert c["labels"] == ["G1", "G2"] and len(c["counts"]) == 3 and len(c["counts"][0]) == 3, c
    assert sum(map(sum, c["counts"])) == sum(u["frames"] for u in d["users"]), c
PY
check jigsaws-path 0 "$cli" -q gesture jigsaws "$tmp/jig" --method path --json
python3 - "$tmp/out" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))
assert d["method"] == "path" and d["mean_unsegmented_frame_accuracy"] is None, d
assert d["mean_frame_accuracy"] >= 0.9 and d["confusion"]["unsegmented"] is None, d
PY
check jigsaws-bad-method 2 "$cli" gesture jigsaws "$tmp/jig" --method nothing
check jigsaws-bad-decimation 2 "$cli" gesture jigsaws "$tmp/jig" --decimations 0
[ -s "$tmp/jig.png" ] || { echo "FAIL jigsaws wrote no PNG"; fail=1; }
check jigsaws-text 0 "$cli" -q gesture jigsaws "$tmp/jig"
grep -q "not measured here" "$tmp/out" || { echo "FAIL jigsaws text lacks the reference label"; fail=1; }
check jigsaws-missing-dir 2 "$cli" gesture jigsaws "$tmp/nothing"
check jigsaws-wrong-task 2 "$cli" gesture jigsaws "$tmp/jig" --task Knot_Tying
check jigsaws-png-is-input 2 "$cli" gesture jigsaws "$tmp/jig" -o "$tmp/jig"
cp "$tmp/jig/transcriptions/Suturing_C002.txt" "$tmp/tr.bak"
echo "300 900 G1" >>"$tmp/jig/transcriptions/Suturing_C002.txt"
check jigsaws-segment-out-of-range 2 "$cli" gesture jigsaws "$tmp/jig"
grep -q "ends after" "$tmp/err" || { echo "FAIL no clear message for the segment out of range"; fail=1; }
cp "$tmp/tr.bak" "$tmp/jig/transcriptions/Suturing_C002.txt"
echo "1 2 3" >>"$tmp/jig/kinematics/AllGestures/Suturing_B001.txt"
check jigsaws-ragged-kinematics 2 "$cli" gesture jigsaws "$tmp/jig"
grep -q "Suturing_B001" "$tmp/err" || { echo "FAIL the ragged-line error does not name the file"; fail=1; }
printf 't,lx\n0,1\n' >"$tmp/ragged.csv"
check ragged-csv 2 "$cli" gesture recognize --model "$tmp/model.json" "$tmp/ragged.csv"
exit $fail
