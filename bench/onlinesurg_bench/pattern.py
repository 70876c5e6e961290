"""pattern: generator, codeword indexes and decoder (bench_pattern_*), and the largest reachable d
with the CLI (`onlinesurg pattern generate` counted up in d, the last success checked by
`onlinesurg pattern check`)."""
import json
import os
import subprocess
import tempfile

from . import common

TITLE = "pattern"
# (method, size, first d, time limit s) of the largest-d search.
LARGEST_D_RUNS = (("search", 125, 11, 20), ("search", 250, 10, 20),
                  ("pseudo-random-array", 125, 8, 60), ("pseudo-random-array", 250, 8, 60))
MAX_D = 49


def _load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def largest_d(cli, method, size, start_d, limit, tmp):
    """Counts d up from start_d until `pattern generate` fails; checks the last success exactly."""
    d, last, out = start_d, None, None
    while d <= MAX_D:
        out = os.path.join(tmp, f"run_{method}_{size}_{d}")
        with open(out + ".result", "w") as f:
            done = subprocess.run([cli, "-q", "pattern", "generate", "--method", method, "--size", str(size),
                                   "--word", "7", "--min-distance", str(d), "--time-limit", str(limit),
                                   "--no-verify", "-o", out + ".png", "--json"],
                                  stdout=f, stderr=subprocess.DEVNULL, check=False)
        if done.returncode != 0:
            break
        last, d = out, d + 1
    check = {}
    if last:
        result = common.run_json([cli, "-q", "pattern", "check", last + ".png", "--word", "7", "--json"], check=False)
        check = result if result is not None else {}
    return {"method": method, "size": size, "limit": float(limit), "ok": _load(f"{last}.result") if last else None,
            "fail": _load(out + ".result") if out else None, "check": check}


def measure(build):
    bench = f"{build}/bench"
    data = {"generator": common.run_benchmark(f"{bench}/bench_pattern_generator", "--benchmark_min_time=0.3"),
            "index": common.run_benchmark(f"{bench}/bench_pattern_index", "--benchmark_min_time=0.2"),
            "decoder": common.run_benchmark(f"{bench}/bench_pattern_decoder", "--benchmark_min_time=0.3"),
            "largest_d": []}
    cli = f"{build}/tools/onlinesurg"
    if os.access(cli, os.X_OK):
        with tempfile.TemporaryDirectory() as tmp:
            data["largest_d"] = [largest_d(cli, *run, tmp) for run in LARGEST_D_RUNS]
    return data


def _m(b):
    m = common.counter(b, "m")
    return "auto" if m == 0 else str(m)


def _generation(gen, g):
    goals = {(125, 8): g["generate_125_d8"], (250, 8): g["generate_250_d8"]}
    out = ["#### Generation (Sec. 3.3.4) and check, seed 1", "", "Search method (Sec. 3.3.4 / Fig. 3.15, the default):", ""]
    rows = []
    for b in gen.family("BM_Pattern_Generate/"):
        size, d = common.counter(b, "size"), common.counter(b, "d")
        goal = goals.get((size, d))
        cell = ""
        if goal is not None:
            cell = goal.bound()
            if b.get("label") == "multi-index-hash":
                cell += f": {goal.verdict(b['cpu_time'])}"
        rows.append([f"{size}x{size}", common.counter(b, "n"), d, b.get("label", ""), f"{b['cpu_time']:.1f}",
                     f"{b['real_time']:.1f}", common.counter(b, "tries"), common.counter(b, "backtracks"),
                     "yes" if b["ok"] else "no", cell])
    out += common.table(["pattern", "n", "d", "index", "CPU ms", "wall ms", "tries", "dead ends", "ok", "goal"], rows)
    out += ["", "Search method (Sec. 3.3.4, the default): multi-index hash with the generator's substring count m "
            "(auto = about round(log2 windows) - 5 bits per substring: m = 6 for 125², 5 for 250²) against other m, "
            "Norouzi's rule being m = 4:", ""]
    out += common.table(["pattern", "d", "m", "CPU ms", "wall ms"],
                        [[f"{common.counter(b, 'size')}x{common.counter(b, 'size')}", common.counter(b, "d"), _m(b),
                          f"{b['cpu_time']:.1f}", f"{b['real_time']:.1f}"]
                         for b in gen.family("BM_Pattern_GenerateSubstrings")])
    out += ["", "Pseudo-random array method (folded m-sequence, `--method pseudo-random-array`): time to find a "
            "primitive polynomial whose 7x7 window code has minimum weight >= d and to fill the pattern; 'no' = every "
            "polynomial of the degree searched and none reaches d:", ""]
    rows = []
    for b in gen.family("BM_Pattern_GeneratePseudoRandomArray"):
        w = common.counter(b, "code_min_weight")
        rows.append([f"{common.counter(b, 'size')}x{common.counter(b, 'size')}", common.counter(b, "d"),
                     f"{b['cpu_time']:.3f}", f"{b['real_time']:.3f}", common.counter(b, "codes"),
                     w if w >= 0 else "-", "yes" if b["ok"] else "no"])
    out += common.table(["pattern", "d", "CPU ms", "wall ms", "codes tried", "code min weight", "ok"], rows)
    for b in gen.family("BM_Pattern_Check"):
        out += ["", f"Independent brute-force checker, 125x125 / 7x7 (100,259,880 pairs): {b['cpu_time']:.1f} ms CPU "
                f"({b['real_time']:.1f} ms wall)."]
    return out


def _next_result(r, fail):
    if fail["status"] == "time_limit":
        return f"time limit {r['limit']:.0f} s: {fail['placed']} of {fail['windows']} windows placed"
    if fail["status"] == "no_code":
        return f"no code: all {fail['tries']} polynomial/torus pairs searched in {fail['seconds']:.2f} s"
    return f"{fail['status']} after {fail['seconds']:.1f} s"


def _largest(largest, g):
    goal = g["largest_d_125"]
    out = ["", f"#### Largest d, 7x7 words (stretch goal: d {goal.bound()} on 125x125 within 60 s)", ""]
    if not largest:
        return out + ["Not measured: no CLI binary in the build directory."]
    out += ["`onlinesurg pattern generate --method M --size S --word 7 --min-distance d --time-limit L --no-verify`, "
            "d counted up until a run fails; the last success checked by brute force with `onlinesurg pattern check` "
            "(exact minimum distance over all window pairs). Times are wall clock of the generator on the shared "
            "machine.", ""]
    rows, best_125 = [], None
    for r in largest:
        ok, fail, check = r["ok"], r["fail"], r["check"]
        exact = check.get("min_distance", "-") if check else "-"
        if check and not check.get("unique", True):
            exact = "NOT UNIQUE"
        if ok and r["size"] == 125 and r["limit"] <= 60 and isinstance(exact, int):
            if best_125 is None or exact > best_125[0]:
                best_125 = (exact, r["method"])
        rows.append([r["method"], f"{r['size']}x{r['size']}", ok["min_distance"] if ok else "-",
                     f"{ok['seconds']:.4f}" if ok else "-", exact, fail["min_distance"] if fail else "-",
                     _next_result(r, fail) if fail else "-"])
    out += common.table(["method", "pattern", "largest d reached", "its time s", "exact min distance (check)",
                         "next d", "result of next d"], rows)
    if best_125 is not None:
        out += ["", f"Stretch goal d {goal.bound()} on 125x125 within 60 s: largest checked d {best_125[0]} "
                f"({best_125[1]}): {goal.verdict(best_125[0])}."]
    return out


def _index(index):
    out = ["", "#### Index queries, 14,161 stored 49-bit words (125x125 / 7x7 / d=8 windows)", "",
           "Queries: half pattern windows with 0-5 flipped bits, half random words. Baseline: the text's naive "
           "per-pixel comparison against every stored word.", ""]
    naive = {common.counter(b, "radius"): b["items_per_second"] for b in index.family("BM_Pattern_IndexNaivePerPixel")}
    rows = []
    for b in index.rows:
        r = common.counter(b, "radius")
        if b["name"].startswith("BM_Pattern_IndexNaivePerPixel"):
            rows.append(["nearest", r, "naive per-pixel", "-", f"{b['items_per_second']:.3g}", "1.0"])
            continue
        kind = "contains" if b["name"].startswith("BM_Pattern_IndexContains") else "nearest"
        m = _m(b) if b.get("label") == "multi-index-hash" else "-"
        ratio = b["items_per_second"] / naive[r] if r in naive else float("nan")
        rows.append([kind, r, b.get("label", ""), m, f"{b['items_per_second']:.3g}", f"{ratio:.1f}"])
    return out + common.table(["query", "radius", "index", "m", "queries/s (CPU)", "× naive"], rows)


def _decoder(dec, g):
    goal = g["decode_250"]
    out = ["", f"#### Decoding one 250x250 camera image (α = 0.5, t = 3), goal {goal.bound()}", ""]
    rows, after = [], []
    for b in dec.rows:
        if b["name"].startswith("BM_Pattern_Decode/"):
            label = b.get("label", "")
            cell = goal.verdict(b["cpu_time"]) if label.startswith("multi-index-hash") else ""
            if "rotation" in b:
                cell = f"found {b['rotation']:.1f}°" if "search" in label and "no rotation" not in label else ""
            rows.append([label, f"{b['cpu_time']:.2f}", f"{b['real_time']:.2f}",
                         f"{common.counter(b, 'decoded')} / {common.counter(b, 'windows')}", cell])
        elif "Setup" in b["name"]:
            after += ["", f"Decoder set-up (index of the 14,161 pattern words, once per pattern): "
                      f"{b['cpu_time']:.2f} ms CPU."]
    return out + common.table(["index", "CPU ms", "wall ms", "decoded / windows", "goal"], rows) + after


def render(data, goals):
    g = goals["pattern"]
    gen, index, dec = (common.Runs(data[k]) for k in ("generator", "index", "decoder"))
    ctx = gen.context
    out = ["### Pattern (generator, codeword indexes, decoder)", "",
           f"Measured by `python3 -m onlinesurg_bench pattern` on {ctx.get('num_cpus')} CPUs at "
           f"{ctx.get('mhz_per_cpu')} MHz ({ctx.get('date')}). CPU time is the time of the benchmark thread (the "
           "machine is shared, wall time is also given).", ""]
    return out + _generation(gen, g) + _largest(data.get("largest_d", []), g) + _index(index) + _decoder(dec, g)
