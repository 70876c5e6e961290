#!/usr/bin/env bash
# Two processes over UDP on loopback, the streams of bench_adapters_dds_stream for 1 s each:
# JointState at 1.5 kHz with reliable QoS must arrive complete and in order; 250x250 stereo pairs
# at 60 Hz with sensor-data QoS (best effort) must mostly arrive whole, with both images of a pair
# carrying one stamp. CYCLONEDDS_URI comes from CTest (loopback only).
# usage: stream_test.sh BENCH_ADAPTERS_DDS_STREAM
set -euo pipefail
bin=$1
[ -n "${CYCLONEDDS_URI:-}" ] || { echo "CYCLONEDDS_URI must be set (loopback config)" >&2; exit 2; }
run() {  # run KIND: prints the publisher's and the subscriber's JSON, one line each
  local prefix="/onlinesurg_ctest_$$_$1" sub pub_out sub_out
  sub_out=$(mktemp)
  "$bin" sub --kind "$1" --seconds 1 --domain 77 --prefix "$prefix" >"$sub_out" &
  sub=$!
  pub_out=$("$bin" pub --kind "$1" --seconds 1 --domain 77 --prefix "$prefix")
  sleep 1
  kill -TERM "$sub" 2>/dev/null || true  # it ends by itself once every sample arrived
  wait "$sub"
  python3 -c 'import json,sys; print(json.dumps(json.loads(sys.argv[1]))); print(json.dumps(json.load(open(sys.argv[2]))))' \
    "$pub_out" "$sub_out"
  rm -f "$sub_out"
}
joints=$(run joints)
stereo=$(run stereo)
echo "$joints"
echo "$stereo"
python3 - "$joints" "$stereo" <<'PY'
import json, sys
jp, js = (json.loads(l) for l in sys.argv[1].splitlines())
assert jp["sent"] == 1500 and jp["failed_writes"] == 0, jp
assert js["expected"] == 1500 and js["received"] == 1500 and js["lost"] == 0 and js["gaps"] == 0, js
assert js["duplicates"] == 0 and js["out_of_order"] == 0 and js["refused"] == 0, js
assert 0 < js["latency_us"]["p50"] < 100000, js
sp, ss = (json.loads(l) for l in sys.argv[2].splitlines())
assert sp["sent"] == 60 and ss["expected"] == 60, (sp, ss)
assert ss["received"] >= 30 and ss["stamp_mismatch"] == 0 and ss["refused"] == 0, ss
assert ss["received"] + ss["lost"] == 60 and ss["width"] == 250 and ss["encoding"] == "mono8", ss
assert 0 < ss["latency_us"]["p50"] < 1000000, ss
print(f"joints: 1500 of 1500; stereo: {ss['received']} of 60 pairs whole")
PY
