"""python -m granukin.paper_checks [--full] [NAME ...] [-o DIR]: run the paper checks."""
import argparse
import json
import sys
from dataclasses import asdict

from . import names, run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m granukin.paper_checks", description=__doc__)
    parser.add_argument("checks", nargs="*", help=f"checks to run (default all): {', '.join(names())}")
    parser.add_argument("--full", action="store_true", help="the paper's sizes (slow)")
    parser.add_argument("-o", "--out", default="paper_checks_out", help="folder for PNGs and summary.json")
    args = parser.parse_args(argv)
    chosen = args.checks or names()
    unknown = [c for c in chosen if c not in names()]
    if unknown:
        parser.error(f"unknown check {unknown[0]!r}; known: {', '.join(names())}")
    summary, ok = [], True
    for name in chosen:
        check = run(name, "full" if args.full else "quick", args.out)
        print(check.table(), flush=True)
        ok &= check.passed
        summary.append({**asdict(check), "figure": str(check.figure), "passed": check.passed})
    with open(f"{args.out}/summary.json", "w") as fh:
        json.dump(summary, fh, indent=1, default=float)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
