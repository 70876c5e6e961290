#!/usr/bin/env bash
# The CLI's charts (tools/plot, PLplot): every plot file a command writes is a valid PNG of the
# expected size, under the same file name as before the charts moved to PLplot.
# usage: cli_plots_test.sh PATH/TO/onlinesurg
set -u
cli=$1
source "$(dirname "$0")/check_lib.sh"
png_size() {  # png_size FILE: "WIDTHxHEIGHT" from the IHDR chunk, "not-a-png" otherwise
  python3 - "$1" <<'PY'
import struct, sys
try:
    d = open(sys.argv[1], 'rb').read()
except OSError:
    d = b''
ok = d[:8] == b'\x89PNG\r\n\x1a\n' and d[12:16] == b'IHDR' and d[-8:-4] == b'IEND'
print('%dx%d' % struct.unpack('>II', d[16:24]) if ok else 'not-a-png')
PY
}
size_is() {  # size_is FILE WxH
  local got
  got=$(png_size "$1")
  if [ "$got" = "$2" ]; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: $got, expected $2" >&2
  fi
}
check "servo" 0 "$cli" servo -o "$tmp/servo" -q
for f in image error twist rcm; do size_is "$tmp/servo/servo_$f.png" 720x480; done
check "cut" 0 "$cli" cut --mode both --duration 3 -o "$tmp/cut" -q
for f in trajectory deviation angle; do size_is "$tmp/cut/cut_$f.png" 720x480; done
check "gaze" 0 "$cli" gaze -o "$tmp/gaze.png" -q
size_is "$tmp/gaze.png" 720x1440  # three charts stacked
check "track synth" 0 "$cli" track synth -o "$tmp/seq" --frames 30 -q
check "track" 0 "$cli" track "$tmp/seq" -o "$tmp/track" -q
for a in x y; do size_is "$tmp/track/error_$a.png" 900x720; done  # positions above errors
check "experiment decoding" 0 "$cli" experiment decoding --hamming 8 --samples 1 -o "$tmp/dec" -q
size_is "$tmp/dec/decoding_chart.png" 980x282  # 44 + 8 conditions x 26 + 30 rows
# The confusion matrix: 4 gestures + null, 90 px cells below a 70 px header and above 150 px of
# labels; at least 190 + 5 x 90 + 20 px wide (wider for a long title).
check "gesture eval" 0 "$cli" gesture eval --users 1 --teacher-demos 6 --teacher-null-demos 10 \
  --user-demos 2 -o "$tmp/cm.png" -q
size=$(png_size "$tmp/cm.png")
if [ "${size#*x}" = 670 ] && [ "${size%x*}" -ge 660 ]; then passed=$((passed + 1)); else
  failed=$((failed + 1)); echo "FAIL: confusion matrix $size, expected >=660x670" >&2
fi
finish
