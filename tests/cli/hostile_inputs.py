#!/usr/bin/env python3
"""The hostile-input set of issue 14, rebuilt so it can be rerun: every command that reads a file
gets broken versions of a valid input (empty, garbage, NUL bytes, truncated, a flipped byte, one
number made NaN / 1e400 / -1 / 99999999999 / 1e300, deep nesting, a folder, a missing file,
/dev/zero, a symlink loop), each run with a 60 s limit and an 8 GB address-space limit (not under
AddressSanitizer, whose shadow memory needs more). A case passes when the command ends by itself
(no signal, no hang), answers bad input with exit 2 naming the file (exit 0 where the change left
the file valid), never exit 1 for input that is merely bad, and leaves its input unchanged.

    tests/cli/hostile_inputs.py BIN DATA_DIR [--markdown FILE] [--only SLOT]...

Prints one line per finding and a summary per slot; exits 1 on any finding.
"""
import argparse
import hashlib
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

LIMIT_SECONDS = 60
LIMIT_BYTES = 8 << 30


def sha(path):
    if not os.path.isfile(path):
        return None
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def numbers_in(data):
    return [m for m in re.finditer(rb"(?<![\w.])-?\d+(\.\d+)?(e-?\d+)?(?![\w.])", data)]


def variants(seed_bytes, suffix, nestable):
    """(name, bytes) pairs of broken versions of a valid file."""
    out = [("empty", b""), ("one-byte", b"\x01"),
           ("garbage", bytes((i * 97 + 13) % 256 for i in range(4096))),
           ("nul-bytes", b"\0" * 1024),
           ("truncated-half", seed_bytes[: len(seed_bytes) // 2]),
           ("truncated-tenth", seed_bytes[: len(seed_bytes) // 10]),
           ("long-line", b"a" * (4 << 20))]
    for k, at in enumerate((0.25, 0.5, 0.75)):
        b = bytearray(seed_bytes)
        if b:
            b[int(len(b) * at)] ^= 0x5A
        out.append((f"flipped-byte-{k}", bytes(b)))
    nums = numbers_in(seed_bytes)
    if nums:
        for label, text in (("nan", b"nan"), ("1e400", b"1e400"), ("minus-one", b"-1"),
                            ("huge-int", b"99999999999"), ("1e300", b"1e300")):
            for which in (0, len(nums) // 2, len(nums) - 1):
                m = nums[which]
                out.append((f"number{which}-{label}",
                            seed_bytes[: m.start()] + text + seed_bytes[m.end():]))
    if nestable == "json":
        out.append(("deep-nesting", b'{"a":' + b"[" * 200000 + b"]" * 200000 + b"}"))
    elif nestable == "yaml":
        out.append(("deep-nesting", b"%YAML:1.0\n---\na: " + b"[" * 40000 + b"]" * 40000 + b"\n"))
    return [(name, data) for name, data in out]


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bin")
    parser.add_argument("data")
    parser.add_argument("--markdown")
    parser.add_argument("--only", action="append", default=[])
    parser.add_argument("--verbose", action="store_true", help="print every case's verdict")
    args = parser.parse_args()
    cli = os.path.abspath(args.bin)
    data = os.path.abspath(args.data)
    asan = b"__asan_init" in open(cli, "rb").read()
    work = tempfile.mkdtemp(prefix="onlinesurg-hostile-")
    try:
        return run(cli, data, work, asan, args)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def write_gray_png(path, width, height):
    """An 8-bit grey PNG (Middlebury-style ground truth: disparity × scale, 0 unknown)."""
    import struct
    import zlib

    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload +
                struct.pack(">I", zlib.crc32(kind + payload)))
    rows = b"".join(b"\x00" + bytes((x // 10) % 60 for x in range(width)) for _ in range(height))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" +
                chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def make_seeds(cli, data, work):
    """Valid inputs of every kind, from data/ and from the CLI itself."""
    def call(*argv):
        subprocess.run([cli, "-q", *argv], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=600)
    seeds = os.path.join(work, "seeds")
    os.makedirs(seeds)
    call("simulate", "--scene", "plane", "--samples", "1", "-o", os.path.join(seeds, "sim"))
    call("track", "synth", "--frames", "3", "--joint-space", "-o", os.path.join(seeds, "seq"))
    call("handeye", "--make-example", os.path.join(seeds, "stations.yaml"))
    call("gesture", "synth", "--users", "1", "--teacher-demos", "1", "--teacher-null-demos", "1",
         "--user-demos", "1", "-o", os.path.join(seeds, "demos"))
    write_gray_png(os.path.join(seeds, "gt.png"), 250, 250)
    with open(os.path.join(seeds, "points.csv"), "w") as f:
        f.write("u,v\n100,120\n30.5,40\n")
    with open(os.path.join(seeds, "gcps.csv"), "w") as f:
        f.write("x,y,disparity\n100,100,10\n120,80,12\n")
    with open(os.path.join(seeds, "hmm.json"), "w") as f:
        f.write('{"states": 2, "symbols": 2, "initial": [0.6, 0.4],'
                ' "transition": [[0.7, 0.3], [0.4, 0.6]], "emission": [[0.9, 0.1], [0.2, 0.8]]}')
    with open(os.path.join(seeds, "sequences.txt"), "w") as f:
        f.write("0 1 1 0\n1 1 0\n")
    with open(os.path.join(seeds, "program.json"), "w") as f:  # quick: no depth step, a short cut
        f.write('{"pattern": "none", "max_seconds": 40, "cut": {"length_mm": 20}}')
    demo = next(os.path.join(r, n) for r, _, ns in os.walk(os.path.join(seeds, "demos"))
                for n in sorted(ns) if n.endswith(".csv"))
    return seeds, demo


def slots(cli, data, seeds, demo):
    """name → (seed file, nestable kind, argv with {IN} for the input and {OUT} for outputs)."""
    sim = os.path.join(seeds, "sim")
    cal = os.path.join(data, "calibration")
    pat = os.path.join(data, "pattern", "pattern_125_7_8.png")
    seq = os.path.join(seeds, "seq")
    L, R = os.path.join(sim, "left.png"), os.path.join(sim, "right.png")
    return {
        "undistort-camera": (os.path.join(cal, "naneye_left.yaml"), "yaml",
                             ["undistort", "--camera", "{IN}", "--points",
                              os.path.join(seeds, "points.csv"), "-o", "{OUT}.csv"]),
        "undistort-points": (os.path.join(seeds, "points.csv"), None,
                             ["undistort", "--camera", os.path.join(cal, "naneye_left.yaml"),
                              "--points", "{IN}", "-o", "{OUT}.csv"]),
        "stereo-left": (L, None, ["stereo", "{IN}", R, "--iterations", "2", "-o", "{OUT}"]),
        "stereo-calib": (os.path.join(cal, "naneye_stereo.yaml"), "yaml",
                         ["stereo", L, R, "--calib", "{IN}", "--iterations", "2", "-o", "{OUT}"]),
        "stereo-gcps": (os.path.join(seeds, "gcps.csv"), None,
                        ["stereo", L, R, "--gcps", "{IN}", "--iterations", "2", "-o", "{OUT}"]),
        "stereo-gt": (os.path.join(seeds, "gt.png"), None,
                      ["stereo", L, R, "--gt", "{IN}", "--gt-scale", "1", "--iterations", "2",
                       "-o", "{OUT}"]),
        "simulate-scene": (os.path.join(data, "sim", "example_scene.json"), "json",
                           ["simulate", "--scene", "{IN}", "--samples", "1", "-o", "{OUT}"]),
        "simulate-calibration": (os.path.join(cal, "naneye_stereo.yaml"), "yaml",
                                 ["simulate", "--calibration", "{IN}", "--samples", "1",
                                  "-o", "{OUT}"]),
        "simulate-mesh": (os.path.join(data, "sim", "icosphere.ply"), None,
                          ["simulate", "--scene", "{SCENE}", "--samples", "1", "-o", "{OUT}"]),
        "pattern-decode-image": (L, None, ["pattern", "decode", "{IN}", "--pattern", pat,
                                           "-o", "{OUT}.png"]),
        "pattern-sidecar": (os.path.join(data, "pattern", "pattern_125_7_8.json"), "json",
                            ["pattern", "decode", L, "--pattern", "{PATTERN}", "-o", "{OUT}.png"]),
        "hmm-model": (os.path.join(seeds, "hmm.json"), "json",
                      ["hmm", "score", "--model", "{IN}", "--sequences",
                       os.path.join(seeds, "sequences.txt")]),
        "hmm-sequences": (os.path.join(seeds, "sequences.txt"), None,
                          ["hmm", "score", "--model", os.path.join(seeds, "hmm.json"),
                           "--sequences", "{IN}"]),
        "gesture-model": (os.path.join(data, "gesture", "default_model.json"), "json",
                          ["gesture", "recognize", "--model", "{IN}", demo]),
        "gesture-demo": (demo, None, ["gesture", "recognize", "{IN}"]),
        "track-kinematics": (os.path.join(seq, "kinematics.csv"), None,
                             ["track", "{SEQ}", "-o", "{OUT}"]),
        "track-robot": (os.path.join(seq, "robot.json"), "json",
                        ["track", seq, "--robot", "{IN}", "-o", "{OUT}"]),
        "track-joints": (os.path.join(seq, "joints.csv"), None,
                         ["track", seq, "--robot", os.path.join(seq, "robot.json"), "--joints",
                          "{IN}", "-o", "{OUT}"]),
        "handeye-stations": (os.path.join(seeds, "stations.yaml"), "yaml", ["handeye", "{IN}"]),
        "run-program": (os.path.join(seeds, "program.json"), "json", ["run", "{IN}", "-o", "{OUT}"]),
    }


def place(slot, case_dir, seed, data_bytes, kind, seeds, data):
    """Writes the broken input where the slot's command reads it; returns (input path, extra)."""
    base = os.path.basename(seed)
    extra = {}
    if slot == "simulate-mesh":
        target = os.path.join(case_dir, "mesh.ply")
        with open(os.path.join(case_dir, "scene.json"), "w") as f:
            f.write('{"objects": [{"type": "mesh", "file": "mesh.ply", "size": 3}]}')
        extra["SCENE"] = os.path.join(case_dir, "scene.json")
    elif slot == "pattern-sidecar":
        shutil.copy(os.path.join(data, "pattern", "pattern_125_7_8.png"),
                    os.path.join(case_dir, "pattern.png"))
        target = os.path.join(case_dir, "pattern.json")
        extra["PATTERN"] = os.path.join(case_dir, "pattern.png")
    elif slot == "track-kinematics":
        seq = os.path.join(case_dir, "seq")
        shutil.copytree(os.path.join(seeds, "seq"), seq)
        target = os.path.join(seq, "kinematics.csv")
        extra["SEQ"] = seq
    else:
        target = os.path.join(case_dir, "in-" + base)
        if slot == "simulate-scene":  # the mesh the example scene names, beside it
            shutil.copy(os.path.join(data, "sim", "icosphere.ply"), case_dir)
    if os.path.lexists(target):
        os.remove(target)
    if kind == "folder":
        os.makedirs(target)
    elif kind == "missing":
        pass
    elif kind == "dev-zero":
        os.symlink("/dev/zero", target)
    elif kind == "symlink-loop":
        os.symlink(target, target)
    else:
        with open(target, "wb") as f:
            f.write(data_bytes)
    return target, extra


def run(cli, data, work, asan, args):
    seeds, demo = make_seeds(cli, data, work)
    table = slots(cli, data, seeds, demo)
    findings, rows, total = [], [], 0
    started = time.monotonic()
    for slot, (seed, nestable, argv) in table.items():
        if args.only and slot not in args.only:
            continue
        seed_bytes = open(seed, "rb").read()
        cases = variants(seed_bytes, os.path.splitext(seed)[1], nestable)
        cases += [("folder", None), ("missing", None), ("dev-zero", None), ("symlink-loop", None)]
        counts = {"exit 0": 0, "exit 2": 0}
        for n, (case, case_bytes) in enumerate(cases):
            case_dir = os.path.join(work, slot, str(n))
            os.makedirs(case_dir)
            kind = case if case_bytes is None else "bytes"
            target, extra = place(slot, case_dir, seed, case_bytes, kind, seeds, data)
            before = sha(target)
            subst = {"IN": target, "OUT": os.path.join(case_dir, "out"), **extra}
            command = [cli, "-q"] + [re.sub(r"\{(\w+)\}", lambda m: subst[m.group(1)], a)
                                     for a in argv]
            verdict = judge(command, target, before, asan, case_dir, ALLOWED_FAILURES.get(slot))
            if args.verbose:
                print(f"  {slot} / {case}: {verdict}")
            total += 1
            if verdict in ("exit 0", "exit 2"):
                counts[verdict] += 1
            else:
                findings.append(f"{slot} / {case}: {verdict}")
                print(f"FINDING {slot} / {case}: {verdict}", file=sys.stderr)
            shutil.rmtree(case_dir, ignore_errors=True)
        rows.append((slot, len(cases), counts["exit 0"], counts["exit 2"],
                     len(cases) - counts["exit 0"] - counts["exit 2"]))
        print(f"{slot:24s} {len(cases):4d} cases: exit 0 {rows[-1][2]:3d}, exit 2 {rows[-1][3]:3d},"
              f" findings {rows[-1][4]}")
    seconds = time.monotonic() - started
    print(f"{total} cases in {seconds:.0f} s, {len(findings)} findings")
    if args.markdown:
        write_markdown(args.markdown, rows, total, len(findings), seconds, asan)
    return 1 if findings else 0


# Documented exit 1 of a slot (a failure of the data, not of the file): undistort writes NaN and
# fails for points outside the lens's invertible region (README, Command line); run fails when a
# valid program ends in the safe state or runs out of its time (e.g. a far longer cut).
ALLOWED_FAILURES = {"undistort-points": "could not be undistorted",
                    "run-program": "the program ended in state"}


def judge(command, target, before, asan, case_dir, allowed_failure):
    try:
        proc = subprocess.run(command, capture_output=True, timeout=LIMIT_SECONDS, cwd=case_dir,
                              preexec_fn=None if asan else limit_memory)
    except subprocess.TimeoutExpired:
        return f"hang (> {LIMIT_SECONDS} s)"
    err = proc.stderr.decode(errors="replace")
    if proc.returncode < 0 or proc.returncode >= 128:
        return f"killed by signal / crashed (code {proc.returncode}): {err[-300:]}"
    if before is not None and sha(target) != before:
        return "the input was changed"
    if proc.returncode == 2:
        name = os.path.basename(target)
        if name not in err:
            return f"exit 2 without naming {name}: {err.strip()[:300]}"
        return "exit 2"
    if proc.returncode == 0:
        return "exit 0"
    if proc.returncode == 1 and allowed_failure and allowed_failure in err:
        return "exit 0"  # counted with the valid ones: the file was read correctly
    return f"exit {proc.returncode} for bad input (expected 2): {err.strip()[:300]}"


def write_markdown(path, rows, total, findings, seconds, asan):
    with open(path, "a") as f:
        f.write(f"\nHostile-input run of {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                f"`tests/cli/hostile_inputs.py` ({'AddressSanitizer build' if asan else 'release build, 8 GB address-space limit'}, "
                f"{LIMIT_SECONDS} s per case): {total} cases in {seconds:.0f} s, {findings} findings.\n\n")
        f.write("| command / input | cases | exit 0 (still valid) | exit 2 naming the file | findings |\n")
        f.write("|---|---:|---:|---:|---:|\n")
        for slot, cases, ok, refused, bad in rows:
            f.write(f"| {slot} | {cases} | {ok} | {refused} | {bad} |\n")


if __name__ == "__main__":
    sys.exit(main())
