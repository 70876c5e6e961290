"""camera: undistortion of full pixel grids against cv::undistortPoints (bench_camera_undistort)."""
from . import common

TITLE = "camera"
FLAGS = ["--benchmark_min_time=0.3"]
# Counters that restate a benchmark's arguments: the name already shows them.
PARAMETERS = ("w", "h")
_NEWTON = "BM_Camera_UndistortNewton"
_PEERS = (("BM_Camera_UndistortOpenCVDefault", "cv::undistortPoints default", "speedup_vs_opencv_default"),
          ("BM_Camera_UndistortOpenCVTight", "cv::undistortPoints at tight criteria", None))


def measure(build):
    return {"undistort": common.run_benchmark(f"{build}/bench/bench_camera_undistort", *FLAGS)}


def generic_table(runs, skip=PARAMETERS):
    """Every run with its times and every counter it reports (the format of bench_json_to_md.py)."""
    counters = []
    for b in runs.rows:
        for k in b:
            if k not in _NOT_COUNTERS and k not in skip and k not in counters:
                counters.append(k)
    rows = []
    for b in runs.rows:
        unit = b["time_unit"]
        cells = [b["name"], f"{b['real_time']:.4g} {unit}", f"{b['cpu_time']:.4g} {unit}"]
        cells += ["" if b.get(k) is None else f"{b[k]:.4g}" for k in counters]
        rows.append(cells)
    return common.table(["benchmark", "time", "CPU", *counters], rows, ["---"] + ["---:"] * (2 + len(counters)))


_NOT_COUNTERS = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
                 "real_time", "cpu_time", "time_unit", "family_index", "per_family_instance_index",
                 "aggregate_name", "aggregate_unit", "error_occurred", "error_message", "label"}


def render(data, goals):
    g = goals["camera"]
    runs = common.Runs(data["undistort"])
    err = g["max_round_trip_error"]
    out = ["### camera: undistortion of full pixel grids (NanEye-like lens) vs cv::undistortPoints", "",
           "Command: `bench_camera_undistort --benchmark_min_time=0.3`. `max_err_px` is the largest round-trip "
           f"error |K·distort(x) − pixel| over the grid (goal {err.bound()}); OpenCV's default is 5 fixed-point "
           "iterations, 'Tight' is COUNT|EPS 200, 1e-15.", ""]
    out += generic_table(runs)
    out.append("")
    newton = runs.family(_NEWTON + "/")
    for peer_family, peer_text, goal_name in _PEERS:
        for ours in newton:
            peer = runs.get(ours["name"].replace(_NEWTON, peer_family, 1))
            if peer is None:
                continue
            ratio = peer["cpu_time"] / ours["cpu_time"]
            grid = f"{common.counter(ours, 'w')}×{common.counter(ours, 'h')}"
            verdict = f"; goal {g[goal_name].bound()}: {g[goal_name].verdict(ratio)}" if goal_name else ""
            out.append(f"- throughput vs {peer_text}, {grid}: **{ratio:.2f}×** (CPU time of {peer['name']} / "
                       f"{ours['name']}, same run{verdict})")
    worst = max((b["max_err_px"] for b in newton), default=float("nan"))
    out.append(f"- largest round-trip error of ours over the grids: {worst:.3g} px (goal {err.bound()}: "
               f"{err.verdict(worst)})")
    return out
