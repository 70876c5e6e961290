#!/usr/bin/env bash
# End-to-end checks of the onlinesurg CLI: --help everywhere, exit codes, --json, atomic outputs,
# bad input. usage: cli_test.sh PATH/TO/onlinesurg DATA_DIR
set -u
cli=$1
data=$2
source "$(dirname "$0")/check_lib.sh"
expect_in() {  # expect_in NAME FILE TEXT
  if grep -qF -- "$3" "$2"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: '$3' not in $2:" >&2; head -5 "$2" >&2
  fi
}
valid_json() {  # valid_json NAME FILE
  if python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$2" 2>/dev/null; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: stdout is not JSON" >&2; head -5 "$2" >&2
  fi
}

# --help on the tool and on every subcommand (and their subcommands), --version.
check "top help" 0 "$cli" --help
commands=$("$cli" --help | awk '/^Subcommands:/{s=1; next} s && NF {print $1}')
[ -n "$commands" ] || { echo "FAIL: no subcommands listed" >&2; failed=$((failed + 1)); }
for c in $commands; do
  check "help $c" 0 "$cli" "$c" --help
  for sub in $("$cli" "$c" --help | awk '/^Subcommands:/{s=1; next} s && NF {print $1}'); do
    check "help $c $sub" 0 "$cli" "$c" "$sub" --help
  done
done
check "version" 0 "$cli" --version
expect_in "version text" "$tmp/out" "onlinesurg "
check "no subcommand" 2 "$cli"
check "unknown subcommand" 2 "$cli" frobnicate
check "unknown option" 2 "$cli" stereo-design --frobnicate

# stereo-design reproduces Table 3.1 (f = 125 px) in text and JSON.
check "stereo-design" 0 "$cli" stereo-design
expect_in "table 3.1 row 1.2" "$tmp/out" "     1.2      75      38      25      19      15      10"
expect_in "table 3.1 row 3" "$tmp/out" "       3     188      94      63      47      38      25"
check "stereo-design json" 0 "$cli" stereo-design --json
valid_json "stereo-design json" "$tmp/out"
check "stereo-design bad fov" 2 "$cli" stereo-design --fov 200

# undistort / distort round trip on the embedded calibration.
cam=$data/calibration/naneye_left.yaml
printf 'u,v\n0,0\n124.5,124.5\n249,249\n10.25,200.5\n' >"$tmp/px.csv"
check "undistort" 0 "$cli" undistort --camera "$cam" --points "$tmp/px.csv" -o "$tmp/xn.csv"
check "distort back" 0 "$cli" distort --camera "$cam" --points "$tmp/xn.csv" -o "$tmp/px2.csv"
if python3 - "$tmp/px.csv" "$tmp/px2.csv" <<'PY'
import csv, sys
a = [r for r in csv.reader(open(sys.argv[1]))][1:]
b = [r for r in csv.reader(open(sys.argv[2]))][1:]
assert len(a) == len(b) == 4
assert max(abs(float(x) - float(y)) for ra, rb in zip(a, b) for x, y in zip(ra, rb)) < 1e-9
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: round trip" >&2; fi
check "undistort --pixels json" 0 "$cli" undistort --camera "$data/calibration/naneye_stereo.yaml" --points "$tmp/px.csv" --pixels --json
valid_json "undistort json" "$tmp/out"
expect_in "undistort json converged" "$tmp/out" '"converged": 4'
check "distort --pixels to stdout" 0 "$cli" distort --camera "$cam" --points "$tmp/px.csv" --pixels
expect_in "distort header" "$tmp/out" "u,v"

# Bad input: exit 2 with the file and the reason; outputs untouched, inputs never overwritten.
printf 'u,v\n1,2\n3,oops\n' >"$tmp/bad.csv"
echo "keep me" >"$tmp/existing.csv"
check "bad csv" 2 "$cli" undistort --camera "$cam" --points "$tmp/bad.csv" -o "$tmp/existing.csv"
expect_in "bad csv message" "$tmp/err" "bad.csv': line 3, column 2: 'oops' is not a number"
expect_in "output untouched" "$tmp/existing.csv" "keep me"
printf '1,nan\n' >"$tmp/nan.csv"
check "nan point" 2 "$cli" undistort --camera "$cam" --points "$tmp/nan.csv"
check "ragged csv" 2 "$cli" undistort --camera "$cam" --points <(printf '1,2\n3\n')
check "missing camera" 2 "$cli" undistort --camera "$tmp/none.yaml" --points "$tmp/px.csv"
expect_in "missing camera message" "$tmp/err" "none.yaml': no such file"
printf '%%YAML:1.0\ncamera_matrix: [1, 2\n' >"$tmp/broken.yaml"
check "malformed yaml" 2 "$cli" undistort --camera "$tmp/broken.yaml" --points "$tmp/px.csv"
check "output is input" 2 "$cli" undistort --camera "$cam" --points "$tmp/px.csv" -o "$tmp/px.csv"
expect_in "input kept" "$tmp/px.csv" "124.5,124.5"
check "missing option" 2 "$cli" undistort --camera "$cam"
# A point beyond the lens's invertible region fails (exit 1), never a silent wrong answer.
printf '%s\n' '-2000,-2000' >"$tmp/far.csv"
check "uninvertible point" 1 "$cli" undistort --camera "$cam" --points "$tmp/far.csv"

# demo on the embedded data: the component chain alone (human), then the whole main job (JSON).
check "demo" 0 "$cli" demo -o "$tmp/demo" --no-program --quiet
[ -s "$tmp/demo/lens_grid.png" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: demo png" >&2; }
[ ! -e "$tmp/demo/report.html" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: demo --no-program wrote report.html" >&2; }
check "demo json" 0 "$cli" demo -o "$tmp/demo" --json --quiet
valid_json "demo json" "$tmp/out"
# The depth chain reconstructs the simulated tissue: few bad pixels against the exact truth.
if python3 - "$tmp/out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["depth_chain"]
assert d["evaluated_pixels"] > 50000, d
assert d["bad_1px_percent"] < 5.0, d
assert d["rms_px"] < 1.0, d
assert d["gcps"] > 1000 and d["gcp_median_error_px"] < 0.6, d
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: demo depth chain accuracy" >&2; fi
[ -s "$tmp/demo/tissue_disparity.png" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: demo disparity png" >&2; }
# The main job: the guided dissection runs to its end on simulated devices, every step numbered,
# and its page is written beside demo.json (the page itself: cli_report_test.sh).
if python3 - "$tmp/out" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["program"]
assert p["state"] == "done", p["state"]
assert [s["number"] for s in p["steps"]] == [1, 2, 3, 4, 5, 6], p["steps"]
assert [s["outcome"] for s in p["steps"]] == ["done", "done", "done", "done", "done", "done"], p["steps"]
assert p["follow"]["frames"] == 20 and p["follow"]["final_centre_error_px"] < 20, p["follow"]
assert p["cut"]["rms_mm"] < 0.05 and p["commands_finite"], p["cut"]
assert p["transitions"][-1]["to"] == "done", p["transitions"]
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: demo program" >&2; fi
[ -s "$tmp/demo/report.html" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: demo report.html" >&2; }

# run PROGRAM.json: a program described by a file; bad files are refused naming the field.
printf '{"pattern": "none", "cut": {"length_mm": 20}}' >"$tmp/program.json"
check "run" 0 "$cli" run "$tmp/program.json" -o "$tmp/run" --json --quiet
if python3 - "$tmp/out" "$tmp/run/run.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
assert p == json.load(open(sys.argv[2])), "stdout differs from run.json"
assert p["state"] == "done" and p["devices"] == "simulated", p["state"]
assert [s["outcome"] for s in p["steps"]] == ["done", "done", "done", "skipped", "done", "done"], p["steps"]
assert 15 < p["cut"]["length_mm"] < 25, p["cut"]
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: run program" >&2; fi
[ -s "$tmp/run/report.html" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: run report.html" >&2; }
printf '{"devices": "dds"}' >"$tmp/bad_program.json"
check "run unsupported devices" 2 "$cli" run "$tmp/bad_program.json" -o "$tmp/run_bad" --quiet
grep -q "bad_program.json.*devices" "$tmp/err" && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: run error names the field" >&2; }
printf '{"cut": {"length_mm": 20' >"$tmp/bad_program.json"
check "run malformed" 2 "$cli" run "$tmp/bad_program.json" -o "$tmp/run_bad" --quiet
printf '{"pattern": "none", "performed_gesture": "null"}' >"$tmp/program.json"
check "run rejected manipulation" 0 "$cli" run "$tmp/program.json" -o "$tmp/run" --json --quiet
python3 -c 'import json,sys; assert json.load(open(sys.argv[1]))["state"] == "rejected"' "$tmp/out" && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: run rejected" >&2; }
printf '{"pattern": "none", "max_seconds": 3}' >"$tmp/program.json"
check "run out of time" 1 "$cli" run "$tmp/program.json" -o "$tmp/run" --quiet

finish
