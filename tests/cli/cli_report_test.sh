#!/usr/bin/env bash
# The main job's page (issue 13): `demo` writes report.html, one self-contained file that a
# browser opens with every picture decoded. Headless Chromium loads it and the page's own script
# counts the decoded pictures; skipped (exit 77) where Chromium is not installed.
# usage: cli_report_test.sh PATH/TO/onlinesurg
set -u
cli=$1
source "$(dirname "$0")/check_lib.sh"
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
if [ -z "$browser" ]; then echo "no chromium: skipped"; exit 77; fi
check "demo" 0 "$cli" demo -o "$tmp/demo" --quiet
page="$tmp/demo/report.html"
# Self-contained: every src/href is a data URI or a fragment, nothing is fetched.
if python3 - "$page" <<'PY'
import re, sys
html = open(sys.argv[1], encoding="utf-8").read()
refs = re.findall(r'(?:src|href)="([^"]*)"', html)
assert refs and all(r.startswith("data:") or r.startswith("#") for r in refs), refs[:5]
for section in ("Steps", "State timeline", "Laparoscope following", "Visual servoing",
                "micro stereo camera", "Guided cut"):
    assert section in html, section
assert "<svg" in html and "done" in html
# the point cloud view of step 4 (issue 13: "the disparity map and point cloud view")
assert html.count('alt="tissue point cloud"') == 1, "no point cloud view"
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: report.html content" >&2; fi
# Chromium decodes every picture of the page, at least eleven (the tracked-instrument overlay
# and the centring chart of the following, servo, five of the depth step: left image, disparity,
# true disparity, extracted structure, point cloud; three of the cut).
images=$(grep -o '<img ' "$page" | wc -l)
profile="$tmp/profile"
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --user-data-dir="$profile" \
  --virtual-time-budget=5000 --dump-dom "file://$page" >"$tmp/dom" 2>"$tmp/chromium.err"
loaded=$(sed -n 's/.*data-images-loaded="\([0-9]*\)".*/\1/p' "$tmp/dom" | head -1)
if [ "$images" -ge 11 ] && [ "${loaded:-0}" -eq "$images" ]; then passed=$((passed + 1)); else
  failed=$((failed + 1)); echo "FAIL: chromium decoded ${loaded:-no} of $images pictures of report.html" >&2
  head -5 "$tmp/chromium.err" >&2
fi
# The numbers on the rendered page are demo.json's (formatted as the page formats them).
if python3 - "$tmp/dom" "$tmp/demo/demo.json" <<'PY'
import json, sys
dom = open(sys.argv[1], encoding="utf-8").read()
p = json.load(open(sys.argv[2]))["program"]
expected = ["Final state <b>%s</b>" % p["state"],
            "Deviation %.4g mm RMS" % p["cut"]["rms_mm"],
            "final error %.4g px" % p["servo"]["final_error_px"],
            "RMS %.3f px over %d pixels" % (p["depth"]["rms_px"], p["depth"]["evaluated_pixels"]),
            "tracked tip error %.2f px RMS" % p["follow"]["tip_error_rms_px"],
            "centring error after the last frame %.2f px" % p["follow"]["final_centre_error_px"],
            "%d ray-traced laparoscope frames, %d trusted" % (p["follow"]["frames"],
                                                             p["follow"]["tracked_frames"]),
            "%d tissue points" % p["depth"]["surface_points"]]
expected += ["<td>%s</td><td>%s</td>" % (s["name"], s["outcome"]) for s in p["steps"]]
missing = [e for e in expected if e not in dom]
assert not missing, missing
PY
then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: report numbers differ from demo.json" >&2; fi
finish
