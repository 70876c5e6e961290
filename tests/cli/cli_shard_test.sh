#!/usr/bin/env bash
# Batch jobs over several machines (issue 12): `stereo --pairs` and `track --sequences` with
# --shard K/N, and `merge`. The union of the N shards is the unsharded run's input, no item twice,
# each shard holding the items i mod N = K; merge's summary equals the unsharded summary (numbers
# within 1e-12, timings aside; the disparity maps byte-equal); bad shard specs, missing,
# overlapping and mismatched shards exit 2. usage: cli_shard_test.sh PATH/TO/onlinesurg
set -u
cli=$1
source "$(dirname "$0")/check_lib.sh"
expect_err() {  # expect_err NAME TEXT: TEXT is in the last command's stderr
  if grep -qF -- "$2" "$tmp/err"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: '$2' not in stderr:" >&2; head -5 "$tmp/err" >&2
  fi
}
py_check() {  # py_check NAME SCRIPT ARGS...: the Python script exits 0
  local name=$1
  shift
  if python3 "$@" >"$tmp/py" 2>&1; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $name:" >&2; head -20 "$tmp/py" >&2
  fi
}

# --- Test data: 7 stereo pairs (6 with ground truth), 3 tracking sequences ------------------------
i=0
for scene in plane tilted sphere tissue tooth plane sphere; do
  "$cli" -q simulate --scene "$scene" --resolution 40 --samples 1 --seed "$i" -o "$tmp/sim$i" >/dev/null
  mkdir -p "$tmp/P/pair$i"
  cp "$tmp/sim$i/left.png" "$tmp/P/pair$i/left.png"
  cp "$tmp/sim$i/right.png" "$tmp/P/pair$i/right.png"
  if [ "$i" -ne 3 ]; then  # pair3 has no ground truth
    cp "$tmp/sim$i/left.png" "$tmp/P/pair$i/gt.png"  # any 8-bit image: the metrics are compared
    echo 40 >"$tmp/P/pair$i/gt_scale.txt"
  fi
  i=$((i + 1))
done
for s in 0 1 2; do
  check "track synth $s" 0 "$cli" track synth -o "$tmp/S/seq$s" --frames 6 --seed "$s" -q
done

compare=$(cat <<'PY'
import json, math, sys
# compare.py UNSHARDED MERGED: equal except timings and the paths of the shards' files
IGNORED = {"seconds", "frames_per_second", "pfm", "png", "csv", "output"}
def same(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) - IGNORED == set(b) - IGNORED, f"{where}: keys {sorted(a)} vs {sorted(b)}"
        for k in a:
            if k not in IGNORED: same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{where}: lengths"
        for i, (x, y) in enumerate(zip(a, b)): same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert abs(a - b) <= 1e-12 * max(1.0, abs(a)), f"{where}: {a} vs {b}"
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"
u, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
same(u, m, "summary")
assert "shard" not in m
print("equal")
PY
)
echo "$compare" >"$tmp/compare.py"

partition=$(cat <<'PY'
import json, sys
# partition.py UNSHARDED N OUT KEY: shard K holds the items i mod N = K of the sorted names, the
# union is the unsharded input, no item twice
u = json.load(open(sys.argv[1]))
n, out, key = int(sys.argv[2]), sys.argv[3], sys.argv[4]
names = [r["name"] for r in u["results"]]
assert names == sorted(names) and len(names) == u[key]
seen = []
for k in range(n):
    s = json.load(open(f"{out}/shard-{k}-of-{n}/summary.json"))
    mine = [r["name"] for r in s["results"]]
    assert mine == names[k::n], f"shard {k}: {mine} vs {names[k::n]}"
    assert s["shard"]["index"] == k and s["shard"]["count"] == n and s["shard"]["input_items"] == len(names)
    seen += mine
assert sorted(seen) == names and len(set(seen)) == len(seen), "union"
print("partition ok")
PY
)
echo "$partition" >"$tmp/partition.py"

# --- stereo --pairs: unsharded, 3 shards, 10 shards (7 of them with one pair, 3 empty) ------------
common=(--max-disparity 8 --iterations 4 -q)
check "stereo unsharded" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/U" "${common[@]}"
py_check "unsharded summary has pooled metrics over 6 pairs" -c '
import json, sys; s = json.load(open(sys.argv[1])); m = s["metrics"]
assert s["pairs"] == 7 and s["failed"] == 0 and m["pairs"] == 6, s
ev = sum(r["metrics"]["evaluated"] for r in s["results"] if "metrics" in r)
bad = sum(round(r["metrics"]["bad_percent"] * r["metrics"]["evaluated"] / 100) for r in s["results"] if "metrics" in r)
assert m["evaluated"] == ev and abs(m["bad_percent"] - 100.0 * bad / ev) < 1e-12, m' "$tmp/U/summary.json"
for n in 3 10; do
  for ((k = 0; k < n; k++)); do
    check "stereo shard $k/$n" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/S$n" --shard "$k/$n" "${common[@]}"
  done
  py_check "stereo shards of $n partition the pairs" "$tmp/partition.py" "$tmp/U/summary.json" "$n" "$tmp/S$n" pairs
  check "merge $n stereo shards" 0 "$cli" merge "$tmp/S$n" -q
  py_check "merged stereo ($n) equals unsharded" "$tmp/compare.py" "$tmp/U/summary.json" "$tmp/S$n/summary.json"
done
for i in 0 3 6; do  # the maps themselves, where the merged summary says they are
  f=$(python3 -c 'import json,sys; print([r["pfm"] for r in json.load(open(sys.argv[1]))["results"] if r["name"] == sys.argv[2]][0])' "$tmp/S3/summary.json" "pair$i")
  if cmp -s "$f" "$tmp/U/pair$i.pfm"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: pair$i.pfm of the shard ($f) differs" >&2; fi
done
check "merge --json" 0 "$cli" merge "$tmp/S3" --json -o "$tmp/merged.json"
py_check "merge --json prints the summary it writes" -c '
import json, sys; assert json.load(open(sys.argv[1])) == json.load(open(sys.argv[2]))' "$tmp/out" "$tmp/merged.json"

# A failed pair: the unsharded run, its shard and merge exit 1 and still agree.
mkdir -p "$tmp/F/pairB"
cp -r "$tmp/P/pair0" "$tmp/P/pair1" "$tmp/F/"
cp "$tmp/P/pair0/left.png" "$tmp/F/pairB/left.png"
"$cli" -q simulate --resolution 32 --samples 1 -o "$tmp/small" >/dev/null
cp "$tmp/small/right.png" "$tmp/F/pairB/right.png"  # 32x32 beside a 40x40 left image
check "stereo unsharded, a failed pair" 1 "$cli" stereo --pairs "$tmp/F" -o "$tmp/FU" "${common[@]}"
# Sorted pair0, pair1, pairB: shard 0 holds pair0 and pairB.
check "stereo shard 0/2 with the failed pair" 1 "$cli" stereo --pairs "$tmp/F" -o "$tmp/FS" --shard 0/2 --json "${common[@]}"
py_check "shard --json holds the shard" -c '
import json, sys; s = json.load(open(sys.argv[1]))
assert s["shard"]["index"] == 0 and s["shard"]["count"] == 2 and s["failed"] == 1, s
assert [r["name"] for r in s["results"]] == ["pair0", "pairB"], s' "$tmp/out"
check "stereo shard 1/2" 0 "$cli" stereo --pairs "$tmp/F" -o "$tmp/FS" --shard 1/2 "${common[@]}"
check "merge, a failed pair" 1 "$cli" merge "$tmp/FS" -q
py_check "merged summary with a failed pair equals unsharded" "$tmp/compare.py" "$tmp/FU/summary.json" "$tmp/FS/summary.json"

# --- Bad shard specs: exit 2, naming --shard ------------------------------------------------------
for spec in 3/3 -1/3 a/3 1/0 1 1/2/3 01/3 " 1/3" 1/100001 "" /3 2/; do
  check "--shard '$spec' refused" 2 "$cli" stereo --pairs "$tmp/P" -o "$tmp/bad" --shard "$spec" "${common[@]}"
  expect_err "--shard '$spec' named" "--shard"
done
[ ! -e "$tmp/bad" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: refused shard wrote" >&2; }
check "--shard of one pair refused" 2 "$cli" stereo "$tmp/P/pair0/left.png" "$tmp/P/pair0/right.png" -o "$tmp/one" --shard 0/2 -q
expect_err "--shard needs --pairs" "--pairs"
check "--shard of one sequence refused" 2 "$cli" track "$tmp/S/seq0" -o "$tmp/t1" --shard 0/2 -q
expect_err "one sequence is not split" "one sequence is not split"

# --- merge refuses missing, overlapping, mismatched shards ---------------------------------------
cp -r "$tmp/S3" "$tmp/M1" && rm -r "$tmp/M1/shard-1-of-3" "$tmp/M1/summary.json"
check "merge, shard 1 missing" 2 "$cli" merge "$tmp/M1" -q
expect_err "names the missing shard" "missing shard(s) 1 of 3"
[ ! -e "$tmp/M1/summary.json" ] && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAIL: merge wrote after a refusal" >&2; }
cp -r "$tmp/S3" "$tmp/M2"
python3 - "$tmp/M2" <<'PY'
import json, sys
# pair0 (shard 0) copied into shard 1 as well
a, b = (f"{sys.argv[1]}/shard-{k}-of-3/summary.json" for k in (0, 1))
s0, s1 = json.load(open(a)), json.load(open(b))
s1["results"].append(s0["results"][0]); s1["pairs"] += 1
json.dump(s1, open(b, "w"))
PY
check "merge, a pair in two shards" 2 "$cli" merge "$tmp/M2" -q
expect_err "names the pair twice" "'pair0' is in shard 0 and in shard 1"
cp -r "$tmp/S3" "$tmp/M3"
check "shard 2 with other settings" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/M3" --shard 2/3 --max-disparity 12 --iterations 4 -q
check "merge, mismatched settings" 2 "$cli" merge "$tmp/M3" -q
expect_err "names the settings" "shards differ in settings"
cp -r "$tmp/S3" "$tmp/M4"
check "a shard of another N" 0 "$cli" stereo --pairs "$tmp/P" -o "$tmp/M4" --shard 0/2 "${common[@]}"
check "merge, shards of 2 and 3" 2 "$cli" merge "$tmp/M4" -q
expect_err "names both N" "holds shards of"
mkdir -p "$tmp/M5/shard-0-of-2" && cp -r "$tmp/S3/shard-1-of-3" "$tmp/M5/shard-1-of-2"
check "merge, a shard folder renamed" 2 "$cli" merge "$tmp/M5" -q
check "merge, no shards" 2 "$cli" merge "$tmp/P" -q
expect_err "no shard folders" "no shard folders"

# --- track --sequences: unsharded and 2 shards ----------------------------------------------------
check "track sequences unsharded" 0 "$cli" track --sequences "$tmp/S" -o "$tmp/TU" -q
py_check "track totals pooled" -c '
import json, sys; s = json.load(open(sys.argv[1])); t = s["totals"]; r = s["results"]
assert s["sequences"] == 3 and t["frames"] == 18, s
n = sum(x["tip_error"]["frames"] for x in r)
mean = sum(x["tip_error"]["mean_px"] * x["tip_error"]["frames"] for x in r) / n
assert t["tip_error"]["frames"] == n and abs(t["tip_error"]["mean_px"] - mean) < 1e-12, t
assert t["tip_error"]["max_px"] == max(x["tip_error"]["max_px"] for x in r)' "$tmp/TU/summary.json"
for k in 0 1; do
  check "track shard $k/2" 0 "$cli" track --sequences "$tmp/S" -o "$tmp/TS" --shard "$k/2" -q
done
py_check "track shards partition the sequences" "$tmp/partition.py" "$tmp/TU/summary.json" 2 "$tmp/TS" sequences
check "merge track shards" 0 "$cli" merge "$tmp/TS" -q
py_check "merged track equals unsharded" "$tmp/compare.py" "$tmp/TU/summary.json" "$tmp/TS/summary.json"
check "track --sequences without -o" 2 "$cli" track --sequences "$tmp/S" -q
finish
