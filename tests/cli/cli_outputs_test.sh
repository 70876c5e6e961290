#!/usr/bin/env bash
# Outputs of the onlinesurg CLI (issue 14): no input is ever overwritten (every output against every
# input, per pair in batch mode), nothing is left after a refused input, results of several files
# are committed as a set, reruns remove their own stale files (and nothing else), leftovers of
# killed runs are removed, long names work, bad input folders are exit 2 naming the path, the
# global --max-* options exist. usage: cli_outputs_test.sh PATH/TO/onlinesurg DATA_DIR
set -u
cli=$1
data=$2
source "$(dirname "$0")/check_lib.sh"
ok() {  # ok NAME CONDITION...  (the condition is a command)
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $name" >&2; fi
}
expect_err() {  # expect_err NAME TEXT: TEXT is in the last command's stderr
  if grep -qF -- "$2" "$tmp/err"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: '$2' not in stderr:" >&2; head -5 "$tmp/err" >&2
  fi
}
same() { cmp -s "$1" "$2"; }
absent() { [ ! -e "$1" ]; }
present() { [ -s "$1" ]; }
# The pid of a process that has exited (a killed run's leftovers carry such a pid).
dead_pid() { sh -c 'echo $$' ; }

# Test data: a small simulated pair.
check "simulate" 0 "$cli" simulate --resolution 48 --samples 1 -o "$tmp/sim" -q
cp "$tmp/sim/left.png" "$tmp/keep_left.png"

# --- Inputs are never overwritten -------------------------------------------------------------
# stereo --pairs P -o P/left would replace P/left/left.png with the colour map.
mkdir -p "$tmp/P/left" "$tmp/P/b"
for d in left b; do cp "$tmp/sim/left.png" "$tmp/P/$d/left.png"; cp "$tmp/sim/right.png" "$tmp/P/$d/right.png"; done
check "stereo batch output onto an input" 2 "$cli" stereo --pairs "$tmp/P" -o "$tmp/P/left" --max-disparity 8 -q
expect_err "stereo batch names the input" "inputs are never overwritten"
ok "stereo batch input kept" same "$tmp/P/left/left.png" "$tmp/keep_left.png"
ok "stereo batch wrote nothing" absent "$tmp/P/left/b.png"
# Single pair: an output that is a hard link to the left image.
ln "$tmp/P/b/left.png" "$tmp/link.png"
check "stereo output is a hard link of an input" 2 "$cli" stereo "$tmp/P/b/left.png" "$tmp/P/b/right.png" -o "$tmp/link" --max-disparity 8 -q
ok "hard-linked input kept" same "$tmp/P/b/left.png" "$tmp/keep_left.png"

# gesture train G/teacher -o G/teacher/knot_tying/000.csv would overwrite a demonstration.
check "gesture synth" 0 "$cli" gesture synth -o "$tmp/G" --users 0 --teacher-demos 2 --teacher-null-demos 1 -q
cp "$tmp/G/teacher/knot_tying/000.csv" "$tmp/keep_demo.csv"
check "gesture train onto a demonstration" 2 "$cli" gesture train "$tmp/G/teacher" -o "$tmp/G/teacher/knot_tying/000.csv" -q
expect_err "gesture train names the input folder" "lies in the input folder"
ok "demonstration kept" same "$tmp/G/teacher/knot_tying/000.csv" "$tmp/keep_demo.csv"
check "gesture train next to the label folders" 0 "$cli" gesture train "$tmp/G/teacher" -o "$tmp/G/teacher/model.json" -q
check "gesture eval picture inside a user folder" 2 "$cli" gesture eval "$tmp/G" --teacher none --model "$tmp/G/teacher/model.json" -o "$tmp/G/teacher/cm.png" -q

# simulate: a texture a scene file names, inside OUT, under an output's name (not among the 9
# names checked before), and a --pattern file under an output's name.
mkdir -p "$tmp/S"
cp "$tmp/sim/left.png" "$tmp/S/visible_right.png"
cp "$data/sim/icosphere.ply" "$tmp/S/"
cat >"$tmp/S/scene.json" <<'EOF'
{"objects": [{"type": "plane", "point": [0, 0, 12], "normal": [0, 0, -1],
              "material": {"texture": {"file": "visible_right.png", "texel_mm": 0.02}}},
             {"type": "mesh", "file": "icosphere.ply", "size": 3, "center": [0, 0, 9]}]}
EOF
check "simulate over a scene's texture" 2 "$cli" simulate --scene "$tmp/S/scene.json" --resolution 32 --samples 1 -o "$tmp/S" -q
ok "texture kept" same "$tmp/S/visible_right.png" "$tmp/keep_left.png"
cp "$data/pattern/pattern_125_7_8.png" "$tmp/S/cells_left.png"
check "simulate over its --pattern" 2 "$cli" simulate --pattern "$tmp/S/cells_left.png" --resolution 32 --samples 1 -o "$tmp/S" -q
ok "pattern kept" same "$tmp/S/cells_left.png" "$data/pattern/pattern_125_7_8.png"
ok "simulate wrote nothing" absent "$tmp/S/left.png"

# --- Nothing is left after a refused input ----------------------------------------------------
check "stereo missing --gt" 2 "$cli" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" -o "$tmp/r/d" --gt "$tmp/none.png" --gt-scale 4 --max-disparity 8 -q
ok "no OUT.pfm after a missing --gt" absent "$tmp/r/d.pfm"
ok "no OUT.png after a missing --gt" absent "$tmp/r/d.png"
check "stereo bad --bad-threshold" 2 "$cli" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" -o "$tmp/r/d" --gt "$tmp/sim/left.png" --gt-scale 4 --bad-threshold -1 --max-disparity 8 -q
ok "no OUT.pfm after a bad --bad-threshold" absent "$tmp/r/d.pfm"
# pattern decode: the CSV cannot be written (a folder of that name): the PNG must not appear alone.
mkdir -p "$tmp/dec/out.csv"
check "pattern decode, CSV not writable" 1 "$cli" pattern decode "$tmp/sim/left.png" --pattern "$data/pattern/pattern_125_7_8.png" -o "$tmp/dec/out.png" -q
ok "no PNG without its CSV" absent "$tmp/dec/out.png"
# simulate: the summary cannot be written: no image may appear without simulation.json.
mkdir -p "$tmp/half/simulation.json"
check "simulate, summary not writable" 1 "$cli" simulate --resolution 32 --samples 1 -o "$tmp/half" -q
ok "no left.png without simulation.json" absent "$tmp/half/left.png"
ok "no staging folder left" [ -z "$(ls -A "$tmp/half" | grep -v '^simulation.json$')" ]

# --- Reruns remove their own stale files, never a user's ----------------------------------------
check "stereo batch, two pairs" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/B" --max-disparity 8 -q
ok "pair b written" present "$tmp/B/b.png"
echo "mine" >"$tmp/B/notes.txt"
echo "mine" >"$tmp/B/c.png"  # a user's file under a name the command could own
rm -r "$tmp/P/b"
check "stereo batch rerun, one pair" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/B" --max-disparity 8 -q
ok "stale b.png removed" absent "$tmp/B/b.png"
ok "stale b.json removed" absent "$tmp/B/b.json"
ok "stale b.pfm removed" absent "$tmp/B/b.pfm"
ok "pair left kept" present "$tmp/B/left.png"
ok "user's notes kept" present "$tmp/B/notes.txt"
ok "user's c.png kept" present "$tmp/B/c.png"
ok "summary lists one pair" python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['pairs'] == 1" "$tmp/B/summary.json"
check "simulate with projector" 0 "$cli" simulate --resolution 32 --samples 1 -o "$tmp/R" -q
ok "pattern.png written" present "$tmp/R/pattern.png"
echo "mine" >"$tmp/R/README.txt"
check "simulate rerun without projector" 0 "$cli" simulate --resolution 32 --samples 1 --no-projector -o "$tmp/R" -q
ok "stale pattern.png removed" absent "$tmp/R/pattern.png"
ok "user's README kept" present "$tmp/R/README.txt"
ok "left.png rewritten" present "$tmp/R/left.png"

# --- Leftovers of killed runs are removed by the next run ---------------------------------------
pid=$(dead_pid)
mkdir -p "$tmp/R/.onlinesurg-staging-$pid-0badf00d"
echo partial >"$tmp/R/.onlinesurg-staging-$pid-0badf00d/left.png"
echo partial >"$tmp/R/.onlinesurg-0123456789abcdef-$pid-0badf00d.tmp"
echo partial >"$tmp/R/.left.png.tmp$pid-12345"
check "simulate after a killed run" 0 "$cli" simulate --resolution 32 --samples 1 -o "$tmp/R" -q
ok "killed run's staging folder removed" absent "$tmp/R/.onlinesurg-staging-$pid-0badf00d"
ok "killed run's temp file removed" absent "$tmp/R/.onlinesurg-0123456789abcdef-$pid-0badf00d.tmp"
ok "killed run's old-style temp file removed" absent "$tmp/R/.left.png.tmp$pid-12345"
mkdir -p "$tmp/one"
echo partial >"$tmp/one/.d.png.tmp$pid-777"
check "stereo single after a killed run" 0 "$cli" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" -o "$tmp/one/d" --max-disparity 8 -q
ok "killed run's temp file beside OUT.png removed" absent "$tmp/one/.d.png.tmp$pid-777"
ok "no staging folder after a run" [ -z "$(ls -A "$tmp/R" | grep -e '-staging-' -e '\.tmp$')" ]

# --- Output names of 230-255 bytes ---------------------------------------------------------------
printf 'u,v\n10,20\n' >"$tmp/px.csv"
long=$(printf 'n%.0s' $(seq 251))
check "255-byte output name" 0 "$cli" undistort --camera "$data/calibration/naneye_left.yaml" --points "$tmp/px.csv" -o "$tmp/$long.csv"
ok "255-byte output written" present "$tmp/$long.csv"
stem=$(printf 's%.0s' $(seq 240))
check "stereo, 249-byte output names" 0 "$cli" stereo "$tmp/sim/left.png" "$tmp/sim/right.png" -o "$tmp/$stem" --max-disparity 8 -q
ok "249-byte OUT.png written" present "$tmp/$stem.png"

# --- Bad input folders: exit 2 naming the path; an output folder that cannot be made: exit 1 ------
check "stereo --pairs missing folder" 2 "$cli" stereo --pairs "$tmp/nonexistent" -o "$tmp/x" -q
expect_err "stereo --pairs names the folder" "nonexistent': no such folder"
check "track missing folder" 2 "$cli" track "$tmp/nonexistent" -q
expect_err "track names the folder" "nonexistent': no such folder"
check "gesture train missing folder" 2 "$cli" gesture train "$tmp/nonexistent" -o "$tmp/m.json" -q
expect_err "gesture train names the folder" "nonexistent': no such folder"
check "gesture train a file, not a folder" 2 "$cli" gesture train "$tmp/px.csv" -o "$tmp/m.json" -q
expect_err "gesture train says not a folder" "px.csv': not a folder"
check "output folder under a file" 1 "$cli" simulate --resolution 32 --samples 1 -o "$tmp/px.csv/out" -q
expect_err "output folder named" "cannot create the output folder"

# --- Global limit options; messages name the files ------------------------------------------------
check "--max-items accepted" 0 "$cli" --max-items 20000000 --max-image-pixels 100000000 --max-file-mb 2048 --max-image-side 65536 stereo-design
check "--max-items 0 refused" 2 "$cli" --max-items 0 stereo-design
"$cli" --help >"$tmp/help"
ok "--help lists --max-image-pixels" grep -q -- "--max-image-pixels" "$tmp/help"
check "simulate 40 px" 0 "$cli" simulate --resolution 40 --samples 1 -o "$tmp/sim40" -q
check "stereo size mismatch" 2 "$cli" stereo "$tmp/sim/left.png" "$tmp/sim40/right.png" -o "$tmp/mm" -q
expect_err "size mismatch names the right image" "sim40/right.png': is 40x40 px"
expect_err "size mismatch names the left image" "sim/left.png' 48x48 px"
check "pattern bound --word 0" 2 "$cli" pattern bound --word 0
expect_err "pattern bound gives the real reason" "--word must be in [1, "

# Joint readings of 1e308 (refused by the joint CSV reader: beyond +-1e6) and a robot description of
# 1e308: the reason with the file named.
check "track synth joint space" 0 "$cli" track synth -o "$tmp/T" --frames 3 --joint-space -q
awk -F, 'NR == 1 {print; next} {printf "%s", $1; for (i = 2; i <= NF; ++i) printf ",1e308"; print ""}' \
  "$tmp/T/joints.csv" >"$tmp/huge_joints.csv"
check "track joints of 1e308" 2 "$cli" track "$tmp/T" --robot "$tmp/T/robot.json" --joints "$tmp/huge_joints.csv" -o "$tmp/T/x" -q
expect_err "joints of 1e308 name the file" "huge_joints.csv': data row 1, column 2: 1e+308 is outside"
python3 - "$tmp/T/robot.json" "$tmp/huge_robot.json" <<'PY'
import json, sys
def huge(o):
    if isinstance(o, dict): return {k: huge(v) for k, v in o.items()}
    if isinstance(o, list): return [huge(v) for v in o]
    return 1e308 if isinstance(o, float) else o
json.dump(huge(json.load(open(sys.argv[1]))), open(sys.argv[2], "w"))
PY
check "track robot of 1e308" 2 "$cli" track "$tmp/T" --robot "$tmp/huge_robot.json" -o "$tmp/T/x" -q
expect_err "robot of 1e308 names the file" "huge_robot.json': "

finish
