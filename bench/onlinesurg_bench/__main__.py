"""usage: python3 -m onlinesurg_bench COMPONENT BUILD_DIR [--save FILE] [--load FILE]

Prints COMPONENT's Markdown section of bench/RESULTS.md. Measures with the binaries of BUILD_DIR,
or with --load renders the raw data saved by an earlier --save (a fixture of the unit tests)."""
import argparse
import importlib
import json
import sys

from . import COMPONENTS, common


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m onlinesurg_bench", description=__doc__.splitlines()[2])
    parser.add_argument("component", choices=COMPONENTS)
    parser.add_argument("build_dir", nargs="?", default="build/release")
    parser.add_argument("--save", metavar="FILE", help="also write the measured raw data as JSON")
    parser.add_argument("--load", metavar="FILE", help="render saved raw data instead of measuring")
    parser.add_argument("--goals", metavar="FILE", default=str(common.GOALS_FILE))
    args = parser.parse_args(argv)
    module = importlib.import_module(f"{__package__}.{args.component}")
    if args.load:
        with open(args.load) as f:
            data = json.load(f)
    else:
        data = module.measure(args.build_dir)
    if args.save:
        with open(args.save, "w") as f:
            json.dump(data, f, indent=1)
    print("\n".join(module.render(data, common.load_goals(args.goals))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
