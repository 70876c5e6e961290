#!/usr/bin/env bash
# Two processes over UDP on loopback (the gtest suites stay inside one process, where Cyclone
# delivers locally): bench_adapters_dds_latency pong echoes PoseStamped, ping sends 1000 at 500 Hz
# with reliable QoS; every one must come back. CYCLONEDDS_URI comes from CTest (loopback only).
# usage: two_process_test.sh BENCH_ADAPTERS_DDS_LATENCY
set -euo pipefail
bin=$1
[ -n "${CYCLONEDDS_URI:-}" ] || { echo "CYCLONEDDS_URI must be set (loopback config)" >&2; exit 2; }
prefix="/onlinesurg_ctest_$$"
"$bin" pong --seconds 60 --domain 77 --prefix "$prefix" &
pong=$!
trap 'kill "$pong" 2>/dev/null || true; wait "$pong" 2>/dev/null || true' EXIT
out=$("$bin" ping --seconds 2 --rate 500 --domain 77 --prefix "$prefix")
echo "$out"
python3 - "$out" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
assert r["sent"] == 1000, r
assert r["received"] == r["sent"] and r["lost"] == 0, f"lost {r['lost']} of {r['sent']}"
assert 0 < r["one_way_us"]["p50"] < 100000 and 0 < r["half_rtt_us"]["p50"] < 100000, r
print("two processes: 1000 of 1000 echoed")
PY
