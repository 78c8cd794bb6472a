"""The ``granular`` command::

    granular run [SCENE.toml] -o DIR     run a scene (default: the embedded Fig. 8 scene);
                                         --overwrite to replace the result DIR holds
    granular describe [MODEL]            list the models, or one model's keys and observables
    granular sweep SWEEP.toml -o DIR     run a parameter sweep (process pool, or Dask)
    granular sweep --status DIR          what is done, failed and left in a sweep folder
    granular plot DIR                    each scalar observable of a sweep against its axes
    granular --version                   the package version

An output folder is checked before any work (README, "Reliability"); a refusal is one line
on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys
from importlib import resources

from . import scene as S
from .glossary import OBSERVABLES
from .output import OutputError, check_folder, earlier_result
from .progress import Progress
from .spec import REQUIRED, SceneError, duration_words


def default_scene() -> str:
    """The embedded default scene (TOML text)."""
    return resources.files(__package__).joinpath("defaults/default.toml").read_text()


def _bar(args) -> bool | None:
    """The progress bar's ``enabled``: off with -q, on with --progress, else on a terminal."""
    return False if args.quiet else (True if args.progress else None)


def _run(args) -> int:
    try:
        scene = S.load(args.scene if args.scene else default_scene())
    except SceneError as err:
        print(f"granular: bad scene: {err}", file=sys.stderr)
        return 2
    try:
        check_folder("-o", args.out)
        earlier = earlier_result("-o", args.out, args.overwrite)
    except OutputError as err:
        print(f"granular: {err}", file=sys.stderr)
        return 2
    _say_cost(scene)
    try:
        result = S.run(scene, Progress(1.0, label=scene.model, enabled=_bar(args)))
    except Exception as err:  # the partial result is still written
        result = getattr(err, "result", None)
        if result is None:
            raise
        path = _write(result, args.out, earlier)
        if path is not None:
            kept = "" if earlier is None else f" (the earlier result in {args.out} is kept)"
            print(f"granular: {result['error']}\npartial result written to {path}{kept}",
                  file=sys.stderr)
        return 1
    for name, obs in result["observables"].items():   # before writing: a full disk loses nothing
        if isinstance(obs, dict) and "value" in obs:
            print(f"{name:>16} = {obs['value']:.6g} ± {obs['stderr']:.2g}")
    for w in result.get("warnings", []):
        print(f"warning: {w}", file=sys.stderr)
    path = _write(result, args.out, earlier)
    if path is None:
        return 1
    print(f"{result['status']}: {path} ({result['wall_time']:.1f} s)")
    return 0 if result["status"] == "ok" else 130


def _write(result, out, earlier):
    """Write ``result`` in ``out`` (see :func:`granukin.scenes.scene.write`); None, said in one line,
    if the folder stopped taking files during the run (full disk, removed, permissions)."""
    try:
        return S.write(result, out, replaces=earlier)
    except OSError as err:
        print(f"granular: -o {str(out)!r}: cannot write the result: {err}", file=sys.stderr)
        return None


def _say_cost(scene, at_least: float = 60.0) -> None:
    """Tell a run's estimated length before it starts, where it is over ``at_least`` seconds."""
    b = scene.budget
    if b is not None and b.seconds > at_least:
        print(f"granular: estimated run time {duration_words(b.seconds)} on one core "
              f"({b.time_basis}); Ctrl-C or SIGTERM stops it with the work done kept",
              file=sys.stderr)


def _describe(args) -> int:
    if not args.model:
        for name in sorted(S.REGISTRY):
            print(f"{name:>10}  {S.model(name).doc}")
        return 0
    try:
        m = S.model(args.model)
    except SceneError as err:
        print(f"granular: {err}", file=sys.stderr)
        return 2
    print(f"model = {m.name!r}: {m.doc}\n[params]")
    for key, p in m.params.items():
        default = "required" if p.default is REQUIRED else f"default {p.default!r}"
        print(f"  {key:<24} {p.allowed()}; {default}. {p.doc}")
    if m.time is not None:
        print("[time]")
        for key, p in m.time.items():
            default = "required" if p.default is REQUIRED else f"default {p.default!r}"
            print(f"  {key:<24} {p.allowed()}; {default}. {p.doc}")
    print("[observe]")
    for name, opts in m.observables.items():
        options = ("; options { " + ", ".join(f"{k}: {p.allowed()}" for k, p in opts.items()) + " }"
                   if opts else "")
        print(f"  {name:<24} {OBSERVABLES[name]}{options}")
    return 0


def _sweep(args) -> int:
    from pathlib import Path

    from . import collect
    from . import sweep as SW

    try:
        if args.status:
            st = SW.status(args.status)
            print(SW.describe_status(st))
            return 0 if st["left"] == 0 else 1
        if not args.sweep:
            print("granular sweep: give a sweep file (or --status DIR)", file=sys.stderr)
            return 2
        sweep = SW.load(args.sweep)
        out = args.out or Path(args.sweep).stem
        try:
            summary = SW.run(sweep, out, workers=args.workers, scheduler=args.scheduler,
                             dask=args.dask == "local", retry_failed=args.retry_failed,
                             overwrite=args.overwrite, bar=_bar(args))
        except OSError as err:   # the folder stopped taking files (a full disk)
            print(f"granular: -o {str(out)!r}: cannot write a point: {err}; the points written "
                  "are kept, rerun to go on", file=sys.stderr)
            return 1
    except OutputError as err:
        print(f"granular: {err}", file=sys.stderr)
        return 2
    except SceneError as err:
        print(f"granular: bad sweep: {err}", file=sys.stderr)
        return 2
    paths = collect.write(out)
    print(f"{summary['points']} points: {summary['done']} done, {summary['failed']} failed, "
          f"{summary['left']} left ({summary['ran']} run now"
          + (f" on {summary['runner']})" if "runner" in summary else ")"))
    print("results: " + ", ".join(str(p) for p in paths))
    if summary["lost"]:
        i, error = next(iter(summary["lost"].items()))
        print(f"{len(summary['lost'])} points lost by the runner (left for a rerun); "
              f"point {i}: {error}", file=sys.stderr)
    if summary["interrupted"]:
        print(f"interrupted: rerun the same command to run the {summary['left']} points left",
              file=sys.stderr)
        return 130
    return 1 if summary["failed"] else 0


def _plot(args) -> int:
    from .plot import plot

    try:
        paths = plot(args.dir, x=args.x)
    except SceneError as err:
        print(f"granular: {err}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="granular", description="Kinetic models of driven granular gases.")
    parser.add_argument("--version", action="version", version=f"granular {S.version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run one scene")
    p.add_argument("scene", nargs="?", help="scene TOML file (default: the embedded Fig. 8 scene)")
    p.add_argument("-o", "--out", default="out", help="output folder (default: out)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the result an -o folder already holds (default: refuse it)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--progress", action="store_true",
                   help="draw the progress bar even when stderr is not a terminal (log files)")
    p.set_defaults(func=_run)
    p = sub.add_parser("describe", help="list models, or the keys of one model")
    p.add_argument("model", nargs="?")
    p.set_defaults(func=_describe)
    p = sub.add_parser("default-scene", help="print the embedded default scene")
    p.set_defaults(func=lambda a: print(default_scene()) or 0)
    p = sub.add_parser("sweep", help="run a parameter sweep, or report on one (--status)")
    p.add_argument("sweep", nargs="?", help="sweep TOML file (see docs/sweeps.md)")
    p.add_argument("-o", "--out", help="output folder (default: the sweep file's name)")
    p.add_argument("--status", metavar="DIR", help="say what is done, failed and left in DIR")
    p.add_argument("--workers", type=int, help="local worker processes (default: all cores)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on this dask.distributed scheduler")
    where.add_argument("--dask", choices=["local"], help="run on a dask.distributed LocalCluster")
    p.add_argument("--retry-failed", action="store_true", help="run the failed points again")
    p.add_argument("--overwrite", action="store_true",
                   help="replace a different sweep the -o folder holds (the same sweep resumes)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--progress", action="store_true",
                   help="draw the progress bar even when stderr is not a terminal (log files)")
    p.set_defaults(func=_sweep)
    p = sub.add_parser("plot", help="plot the scalar observables of a sweep against its axes")
    p.add_argument("dir", help="sweep output folder")
    p.add_argument("--x", help="axis along the abscissa (default: the last one)")
    p.set_defaults(func=_plot)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
