#!/usr/bin/env bash
# End-to-end test of `onlinesurg pattern generate|check|bound|decode`: usage BIN.
set -u
bin="$1"
source "$(dirname "$0")/../cli/fail_lib.sh"
json() {  # json FILE PYTHON-EXPRESSION-ON-j: fails unless the file is JSON and the expression holds
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if ($2) else 1)" "$1"
}
expect_exit() {  # expect_exit CODE CMD...: exit code CODE and a message on stderr
  local want=$1
  shift
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  [ $rc -eq "$want" ] || fail "expected exit $want, got $rc: $* ($(cat "$tmp/err"))"
  [ -s "$tmp/err" ] || fail "no error message: $*"
}

"$bin" pattern generate --help | grep -q -- "--method" || fail "generate --help lacks --method"

# generate: exit 0, JSON on stdout, PNG + sidecar written.
"$bin" pattern generate --size 40 --word 5 --min-distance 4 -o "$tmp/p.png" --json \
  >"$tmp/gen.json" 2>"$tmp/err" || fail "generate failed: $(cat "$tmp/err")"
json "$tmp/gen.json" "j['status']=='ok' and j['windows']==1296 and j['placed']==1296 and \
j['achieved_min_distance']>=4 and j['sidecar'].endswith('p.json')" || fail "bad generate JSON"
[ -s "$tmp/p.png" ] || fail "no PNG"
json "$tmp/p.json" "j['word_size']==5 and j['min_distance']==4 and j['width']==40" || fail "bad sidecar"

# check: unique, distance at least d, window count.
"$bin" pattern check "$tmp/p.png" --word 5 --json >"$tmp/check.json" || fail "check failed"
json "$tmp/check.json" "j['unique'] is True and j['min_distance']>=4 and j['windows']==1296" \
  || fail "bad check JSON"

# bound: the corrected (3.45) for 7x7 words, d = 8: t = 3, ball 19,650, |C| <= 2.86e10.
"$bin" pattern bound --word 7 --json >"$tmp/bound.json" || fail "bound failed"
json "$tmp/bound.json" "j['required']==14161 and any(r['d']==8 and r['t']==3 and r['ball']==19650 \
and abs(r['bound']-2.864e10)<1e8 for r in j['rows'])" || fail "bad bound JSON"

# Impossible request: 3x3 words cannot give 14,161 unique windows; nothing written.
expect_exit 2 "$bin" pattern generate --size 125 --word 3 --min-distance 1 -o "$tmp/x.png"
grep -q "512" "$tmp/err" || fail "impossible request message does not name the 512 words"
[ -e "$tmp/x.png" ] && fail "x.png written for an impossible request"

# decode must not overwrite its input.
sum_before=$(cksum <"$tmp/p.png")
expect_exit 2 "$bin" pattern decode "$tmp/p.png" --pattern "$tmp/p.png" --alpha 1 -o "$tmp/p.png"
[ "$(cksum <"$tmp/p.png")" = "$sum_before" ] || fail "decode overwrote its input"

# Decoding the exact pattern image decodes every window.
"$bin" pattern decode "$tmp/p.png" --pattern "$tmp/p.png" --alpha 1 -o "$tmp/d.png" --json \
  >"$tmp/dec.json" 2>"$tmp/err" || fail "decode failed: $(cat "$tmp/err")"
json "$tmp/dec.json" "j['decoded']==j['total']==1296 and j['matched']==1296" || fail "not 100% decoded"
[ -s "$tmp/d.png" ] && [ -s "$tmp/d.csv" ] || fail "decode outputs missing"
"$bin" -q pattern decode "$tmp/p.png" --pattern "$tmp/p.png" --alpha 1 --max-rotation 3 \
  -o "$tmp/r.png" --json >"$tmp/rot.json" || fail "decode --max-rotation failed"
json "$tmp/rot.json" "j['decoded']==1296 and j['rotation_deg']==0" || fail "rotation search moved a straight image"
[ "$(wc -l <"$tmp/d.csv")" -eq 1297 ] || fail "CSV should have a header and 1296 rows"

# A corrupt PNG: exit 2, the file named.
printf 'not a png at all' >"$tmp/bad.png"
expect_exit 2 "$bin" pattern check "$tmp/bad.png" --word 5
grep -q "bad.png" "$tmp/err" || fail "check error does not name bad.png"
expect_exit 2 "$bin" pattern decode "$tmp/bad.png" --pattern "$tmp/p.png" -o "$tmp/e.png"
grep -q "bad.png" "$tmp/err" || fail "decode error does not name bad.png"

# The pseudo-random array method: d = 12 on the reference design; d = 15 has no code (exit 1).
"$bin" -q pattern generate --method pseudo-random-array --size 125 --word 7 --min-distance 12 \
  -o "$tmp/pr.png" --json >"$tmp/prgen.json" || fail "pseudo-random-array generate failed"
json "$tmp/prgen.json" "j['status']=='ok' and j['achieved_min_distance']>=12 and \
j['sequence']['degree']==14" || fail "bad pseudo-random-array JSON"
expect_exit 1 "$bin" -q pattern generate --method pseudo-random-array --size 125 --min-distance 15 \
  --no-verify -o "$tmp/pr15.png"
expect_exit 2 "$bin" pattern generate --method magic -o "$tmp/m.png"
echo "ok"
