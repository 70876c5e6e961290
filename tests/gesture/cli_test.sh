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
check synth 0 "$cli" gesture synth -o "$tmp/demos" --users 1 --teacher-demos 6 --user-demos 2 --json
check gesture-train 0 "$cli" -q gesture train "$tmp/demos/teacher" -o "$tmp/model.json" --json
check recognize 0 "$cli" gesture recognize --model "$tmp/model.json" "$tmp/demos/user01/retract/000.csv" --json
python3 - "$tmp/out" <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1]))["results"][0]
assert r["status"] in ("recognized", "rejected", "too_short"), r
assert len(r["end_position_right_mm"]) == 3
PY
check recognize-default-model 0 "$cli" gesture recognize "$tmp/demos/user01/knot_tying/000.csv"
check eval 0 "$cli" -q gesture eval "$tmp/demos" --png "$tmp/cm.png"
[ -s "$tmp/cm.png" ] || { echo "FAIL eval wrote no PNG"; fail=1; }
printf 't,lx\n0,1\n' >"$tmp/ragged.csv"
check ragged-csv 2 "$cli" gesture recognize --model "$tmp/model.json" "$tmp/ragged.csv"
exit $fail
