#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for SECONDS on its seed corpus plus
# tests/fuzz/regressions/<reader>/, prints per fuzzer executions, corpus size and findings, and
# exits 1 on any finding (a crash, sanitizer report, leak, timeout or out-of-memory input).
#
#   tests/fuzz/run.sh BUILD_DIR SECONDS [--runs N] [--timeout S] [--markdown FILE] [--only READER]...
#
# --runs N: at most N inputs per fuzzer with a fixed seed (-seed=1), so the run is repeatable and
# a CI result does not depend on the machine's speed (SECONDS stays the cap). tools/setup.sh test
# uses it; the long acceptance runs are timed (no --runs).
# --timeout S: an input running longer than S seconds (wall clock, default 20) is a hang; raise it
# on a loaded machine, where a starved process can exceed 20 s without hanging.
#
# BUILD_DIR is the fuzz preset's build folder (build/fuzz: `cmake --preset fuzz && cmake --build
# --preset fuzz`). New corpus inputs go to BUILD_DIR/fuzz-corpus/<reader>/ (not into the source
# tree); findings to BUILD_DIR/fuzz-findings/<reader>/: copy each into
# tests/fuzz/regressions/<reader>/ once fixed. --markdown appends a table (date, machine, commit,
# per fuzzer seconds/executions/findings) for bench/RELIABILITY.md.
set -u
here=$(cd "$(dirname "$0")" && pwd)
usage() { echo "usage: $0 BUILD_DIR SECONDS [--runs N] [--timeout S] [--markdown FILE] [--only READER]..." >&2; exit 2; }
[ $# -ge 2 ] || usage
build=$1
seconds=$2
shift 2
[[ $seconds =~ ^[0-9]+$ ]] && [ "$seconds" -ge 1 ] || usage
markdown=""
runs=()
timeout=20
only=()
while [ $# -gt 0 ]; do
  case $1 in
    --markdown) [ $# -ge 2 ] || usage; markdown=$2; shift 2 ;;
    --runs) [[ ${2:-} =~ ^[0-9]+$ ]] || usage; runs=(-runs="$2" -seed=1); shift 2 ;;
    --only) [ $# -ge 2 ] || usage; only+=("$2"); shift 2 ;;
    --timeout) [[ ${2:-} =~ ^[0-9]+$ ]] || usage; timeout=$2; shift 2 ;;
    *) usage ;;
  esac
done
bin=$build/fuzzers
[ -d "$bin" ] || { echo "no fuzzers in $bin (build with: cmake --build --preset fuzz)" >&2; exit 2; }

readers=()
for f in "$here"/*_fuzz.cpp; do
  r=$(basename "$f" _fuzz.cpp)
  if [ ${#only[@]} -gt 0 ] && [[ ! " ${only[*]} " == *" $r "* ]]; then continue; fi
  readers+=("$r")
done

total_findings=0
rows=()
printf '%-14s %8s %12s %8s %9s\n' fuzzer seconds executions corpus findings
for r in "${readers[@]}"; do
  exe=$bin/${r}_fuzz
  if [ ! -x "$exe" ]; then
    echo "missing $exe" >&2
    total_findings=$((total_findings + 1))
    rows+=("| $r | 0 | 0 | 0 | not built |")
    continue
  fi
  corpus=$build/fuzz-corpus/$r
  findings=$build/fuzz-findings/$r
  mkdir -p "$corpus" "$findings" "$here/regressions/$r"
  dict=()
  [ -f "$here/$r.dict" ] && dict=(-dict="$here/$r.dict")
  log=$build/fuzz-findings/$r.log
  count_findings() { find "$findings" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l; }
  before=$(count_findings)
  # -timeout: one input taking longer is a hang; -rss_limit_mb: runaway memory is a finding.
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1} \
    "$exe" -max_total_time="$seconds" "${runs[@]}" -timeout="$timeout" -rss_limit_mb=2560 -print_final_stats=1 \
    -artifact_prefix="$findings/" "${dict[@]}" \
    "$corpus" "$here/corpus/$r" "$here/regressions/$r" </dev/null >"$log" 2>&1
  status=$?
  after=$(count_findings)
  found=$((after - before))
  [ $status -ne 0 ] && [ $found -eq 0 ] && found=1  # died without an artifact
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  size=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$')
  printf '%-14s %8s %12s %8s %9s\n' "$r" "$seconds" "${executions:-?}" "${size:-?}" "$found"
  [ $found -gt 0 ] && echo "  see $log and $findings/" >&2
  total_findings=$((total_findings + found))
  rows+=("| $r | $seconds | ${executions:-?} | ${size:-?} | $found |")
done

if [ -n "$markdown" ]; then
  commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
  cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
  {
    echo
    echo "Fuzzing run of $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -n) ($(nproc) cores, ${cpu:-?}),"
    echo "commit $commit, $(clang++ --version 2>/dev/null | head -1), ASan + UBSan, ${seconds} s each."
    echo
    echo "| fuzzer | seconds | executions | corpus | findings |"
    echo "|---|---:|---:|---:|---:|"
    printf '%s\n' "${rows[@]}"
  } >>"$markdown"
fi
echo "findings: $total_findings"
[ $total_findings -eq 0 ]
