#!/usr/bin/env bash
# Markdown section of bench/RESULTS.md for the camera component. usage: report.sh BUILD_DIR
set -euo pipefail
build=$1
here=$(cd "$(dirname "$0")" && pwd)
echo "### camera: undistortion of full pixel grids (NanEye-like lens) vs cv::undistortPoints"
echo
echo "Command: \`$build/bench/bench_camera_undistort --benchmark_min_time=0.3\`. \`max_err_px\` is the"
echo "largest round-trip error |K·distort(x) − pixel| over the grid (goal ≤ 1e-9 px); OpenCV's default"
echo "is 5 fixed-point iterations, 'Tight' is COUNT|EPS 200, 1e-15."
echo
"$build/bench/bench_camera_undistort" --benchmark_min_time=0.3 --benchmark_format=json 2>/dev/null |
  python3 "$here/../bench_json_to_md.py" \
    --ratio BM_Camera_UndistortNewton/w:250/h:250 BM_Camera_UndistortOpenCVDefault/w:250/h:250 \
      "throughput vs cv::undistortPoints default, 250×250 (goal ≥ 2×)" \
    --ratio BM_Camera_UndistortNewton/w:720/h:576 BM_Camera_UndistortOpenCVDefault/w:720/h:576 \
      "throughput vs cv::undistortPoints default, 720×576 (goal ≥ 2×)" \
    --ratio BM_Camera_UndistortNewton/w:250/h:250 BM_Camera_UndistortOpenCVTight/w:250/h:250 \
      "throughput vs cv::undistortPoints at tight criteria, 250×250"
