#!/usr/bin/env bash
# One-command set-up for a fresh Debian/Ubuntu machine (see README):
#   tools/setup.sh demo   installs what is missing, builds, runs `onlinesurg demo` on the embedded data
#   tools/setup.sh test   the same set-up, then every test: release and ASan/UBSan builds, the
#                         install + find_package check, a short fuzzing run (with clang), the
#                         threaded paths under ThreadSanitizer, the formatting check
# Idempotent: packages already present are not touched, builds are incremental.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
mode=${1:-demo}
case "$mode" in demo|test) ;; *) echo "usage: tools/setup.sh demo|test" >&2; exit 2 ;; esac

log() { printf '\n== %s\n' "$*" >&2; }

install_packages() {  # install_packages MODE: demo skips the list's test-only packages
  local wanted missing=() skips=""
  wanted=$(grep -v '^\s*#' cmake/debian-packages.txt | grep -v '^\s*$' | sort -u)
  [ "$1" = demo ] && skips=$(sed -n 's/^# demo-skips://p' cmake/debian-packages.txt)
  for s in $skips; do wanted=$(printf '%s\n' "$wanted" | grep -vx -- "$s" || true); done
  for p in $wanted; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    log "all $(echo "$wanted" | wc -l) packages present"
    return
  fi
  log "installing: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

jobs=$(nproc 2>/dev/null || echo 2)
build_preset() {  # build_preset PRESET [TARGET...]: all of the preset's targets by default
  local preset=$1
  shift
  log "configure + build: $preset${*:+ ($*)}"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs" ${*:+--target "$@"}
}

# Tests that measure time (device timeouts, DDS rates and latencies, the multi-process runs) run
# alone after the others, so that no other test competes for the 2 cores they time; one that fails
# runs once more (ctest prints both runs): a shared machine can deschedule any process for longer
# than a 100 ms timeout, a real fault fails twice.
realtime='^(adapters|adapters_dds|multi_process)$'
run_tests() {  # run_tests PRESET
  ctest --preset "$1" -j "$jobs" -LE "$realtime"
  ctest --preset "$1" -L "$realtime" --repeat until-pass:2
}

install_packages "$mode"

if [ "$mode" = demo ]; then
  # The demo needs the CLI only: preset demo (build/demo) configures no tests, benchmarks,
  # fuzzers or DDS transport, so the build is the CLI and the libraries it links (125 steps on
  # 2 cores instead of release's 147 for the CLI with the DDS transport and `node`).
  build_preset demo
  log "onlinesurg demo"
  exec build/demo/tools/onlinesurg demo -o onlinesurg-demo
fi

build_preset release

log "tests: release"
run_tests release

build_preset debug
log "tests: debug (AddressSanitizer + UBSan)"
run_tests debug

log "install + find_package(onlinesurg) from a downstream project"
rm -rf build/install-prefix build/downstream
cmake --install build/release --prefix build/install-prefix >/dev/null
cmake -S tests/install -B build/downstream -G Ninja -DCMAKE_PREFIX_PATH="$root/build/install-prefix" >/dev/null
cmake --build build/downstream
build/downstream/downstream_demo "$root/build/install-prefix/share/onlinesurg/calibration/naneye_stereo.yaml"
if [ -x build/downstream/downstream_dds ]; then  # the optional adapters_dds component, when built
  CYCLONEDDS_URI="file://$root/tests/adapters_dds/cyclonedds-loopback.xml" build/downstream/downstream_dds
fi

if command -v clang++ >/dev/null; then
  build_preset fuzz  # only the harnesses and the libraries they link
  log "fuzzers: seed corpora, regressions and 3000 fixed-seed inputs each (tests/fuzz/run.sh)"
  tests/fuzz/run.sh build/fuzz 60 --runs 3000
fi

log "ThreadSanitizer: parallel_for, the threaded renderer and the stereo --jobs batch (build/tsan, 3 targets only)"
cmake --preset tsan >/dev/null
cmake --build --preset tsan -j "$jobs"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/tsan.supp"
# core::parallel_for itself, then every renderer test that renders with threads = 2.
build/tsan/tests/onlinesurg_core_tests --gtest_filter='ParallelFor.*' --gtest_brief=1
build/tsan/tests/onlinesurg_sim_tests \
  --gtest_filter='StereoRenderer.*:ProceduralScene.*:DecodingExperiment.*' --gtest_brief=1
tsan_tmp=$(mktemp -d)
trap 'rm -rf "$tsan_tmp"' EXIT
for scene in plane tilted; do  # two small pairs, rendered with 2 threads
  build/tsan/tools/onlinesurg simulate --scene "$scene" --resolution 48 --samples 1 --threads 2 \
    -o "$tsan_tmp/pairs/$scene" -q
done
# The --jobs batch of tools/stereo_commands.cpp (on parallel_for): two pairs on two threads.
build/tsan/tools/onlinesurg stereo --pairs "$tsan_tmp/pairs" -o "$tsan_tmp/out" --jobs 2 \
  --max-disparity 16 --iterations 2 --levels 2 -q
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['pairs'] == 2 and j['failed'] == 0, j" \
  "$tsan_tmp/out/summary.json"
unset TSAN_OPTIONS

log "function length: nothing in src/ or tools/ over 80 lines (tools/check_function_length.py)"
python3 tools/check_function_length.py src tools

log "formatting (clang-format, .clang-format)"
mapfile -t sources < <(git ls-files '*.hpp' '*.cpp')
clang-format --dry-run -Werror "${sources[@]}"

log "all checks passed"
