"""Scenes: load and validate a TOML scene, run it, and write its result.

A scene is the whole description of one run::

    model = "ring"
    seed = 1
    [params]   # the model's parameters, in the paper's symbols
    [time]     # burn_in, duration, sample_every (models that advance in time)
    [observe]  # each observable wanted: `T_g = true`, `velocity_pdf = { bins = 101 }`

Every key is checked against the model's declaration before any work starts.
"""
from __future__ import annotations

import importlib
import json
import os
import time as _time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .progress import Progress
from .spec import Budget, Param, SceneError, refuse_beyond_memory, scene_errors, validate_table

# model name -> module defining ``MODEL`` (a :class:`Model`)
REGISTRY = {
    "ring": "granukin.scenes.ring",
    "kadanoff": "granukin.scenes.kadanoff",
    "boxes": "granukin.scenes.boxes",
    "bird": "granukin.scenes.bird",
    "meanfield": "granukin.scenes.meanfield",
    "hard_spheres": "granukin.scenes.hard_spheres",
}


@dataclass
class Model:
    """What a model offers to scenes.

    ``run(scene, progress)`` returns ``{name: observable}`` for the observables the scene
    asks for: a scalar is ``{"value": x, "stderr": s}``; a curve is a dict of named 1-D
    arrays, with an optional ``"plot"`` entry (see :func:`granukin.scenes.output.plot_curve`).
    It must poll ``progress.stop`` between chunks and return what it has when it is set.
    """

    name: str
    doc: str
    params: dict[str, Param]
    observables: dict[str, dict[str, Param]]
    run: Callable[["Scene", Progress], dict[str, Any]]
    time: dict[str, Param] | None = None
    check: Callable[[dict[str, Any]], None] | None = None
    #: ``plan(params, time, observe) -> Budget``: checks across the tables (a time step
    #: against the duration, a subset against N) and the estimated memory and run time;
    #: :func:`load` refuses a scene whose memory would not fit this machine
    plan: Callable[[dict, dict, dict], Budget] | None = None


@dataclass
class Scene:
    """A validated scene: parameters with defaults filled in."""

    model: str
    seed: int
    params: dict[str, Any]
    time: dict[str, Any]
    observe: dict[str, dict[str, Any]]
    source: dict[str, Any] = field(default_factory=dict)
    #: notes a model adds while running (e.g. a step size too coarse for an observable)
    warnings: list[str] = field(default_factory=list)
    #: the model's estimate of memory and run time (None: no estimate)
    budget: Budget | None = None

    def seed_sequence(self) -> np.random.SeedSequence:
        """The root of this run's random streams (numpy SeedSequence of ``seed``)."""
        return np.random.SeedSequence(self.seed)

    def as_dict(self) -> dict[str, Any]:
        """The full scene, defaults included, as a TOML-able dict."""
        out = {"model": self.model, "seed": self.seed, "params": dict(self.params)}
        if self.time:
            out["time"] = dict(self.time)
        out["observe"] = {k: (dict(v) if v else True) for k, v in self.observe.items()}
        return out


def model(name: str) -> Model:
    """The :class:`Model` registered under ``name``."""
    if name not in REGISTRY:
        raise SceneError(f"model = {name!r}: unknown model; must be one of "
                         + ", ".join(repr(m) for m in sorted(REGISTRY)))
    return importlib.import_module(REGISTRY[name]).MODEL


def read_file(what: str, path: str | os.PathLike) -> str:
    """The text of the file ``path``; a SceneError naming ``what`` and the path if it is
    missing, a folder, unreadable or not UTF-8 text."""
    path = Path(path)
    if not path.exists():
        raise SceneError(f"{what} {str(path)!r} does not exist")
    if path.is_dir():
        raise SceneError(f"{what} {str(path)!r} is a folder; give a TOML file")
    try:
        return path.read_text()
    except OSError as err:
        raise SceneError(f"{what} {str(path)!r} cannot be read: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{what} {str(path)!r} is not UTF-8 text (a TOML file is)") from None


def read_table(what: str, source) -> tuple[Any, Path]:
    """``source`` as a table, and the folder its relative file names refer to.

    ``source`` is a dict (returned as is), a path (``os.PathLike``, or a one-line string that
    names a file or holds no ``=``) of a TOML or ``.json`` file, or TOML text (any other
    string: one-line TOML such as ``'model = "ring"'`` is text, not a file name).
    """
    if isinstance(source, os.PathLike) or (isinstance(source, str) and "\n" not in source
                                           and (os.path.isfile(source) or "=" not in source)):
        path = Path(source)
        text = read_file(f"{what} file", path)
        if path.suffix == ".json":
            try:
                return json.loads(text), path.parent
            except ValueError as err:
                raise SceneError(f"{what} file {str(path)!r} is not valid JSON: {err}") from None
        return _toml(what, text), path.parent
    return (_toml(what, source) if isinstance(source, str) else source), Path(".")


def _toml(what: str, text: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{what} is not valid TOML: {err}") from None


@scene_errors
def load(source: dict[str, Any] | str | os.PathLike) -> Scene:
    """Validate a scene given as a dict, TOML text or a path to a TOML file (see
    :func:`read_table`)."""
    source, _ = read_table("scene", source)
    if not isinstance(source, dict):
        raise SceneError(f"scene = {source!r}: must be a table")
    allowed = {"model", "seed", "params", "time", "observe"}
    unknown = sorted(set(source) - allowed)
    if unknown:
        raise SceneError(f"{unknown[0]}: unknown top-level key; allowed keys are "
                         + ", ".join(sorted(allowed)))
    if "model" not in source:
        raise SceneError("model: missing; must be one of " + ", ".join(repr(m) for m in sorted(REGISTRY)))
    if not isinstance(source["model"], str):
        raise SceneError(f"model = {source['model']!r}: must be a string")
    spec = model(source["model"])
    seed = Param(int, 0, low=0, doc="root seed of the run's random streams").validate(
        "seed", source.get("seed", 0))
    params = validate_table("params", source.get("params", {}), spec.params)
    if spec.time is None:
        if "time" in source:
            raise SceneError(f"time: model {spec.name!r} takes no [time] table")
        times = {}
    else:
        times = validate_table("time", source.get("time", {}), spec.time)
    observe_src = source.get("observe", {})
    if not isinstance(observe_src, dict):
        raise SceneError(f"observe = {observe_src!r}: must be a table")
    observe = {}
    for name, options in observe_src.items():
        if name not in spec.observables:
            raise SceneError(f"observe.{name}: unknown observable for model {spec.name!r}; "
                             "allowed: " + ", ".join(sorted(spec.observables)))
        if options is False:
            continue
        if options is True:
            options = {}
        observe[name] = validate_table(f"observe.{name}", options, spec.observables[name])
    if not observe:
        raise SceneError("observe: no observable asked for; allowed: "
                         + ", ".join(sorted(spec.observables)))
    budget = None
    if spec.plan is not None:     # before the model's own check, which may allocate per particle
        budget = spec.plan(params, times, observe)
        refuse_beyond_memory(budget)
    if spec.check is not None:
        spec.check(params)
    return Scene(spec.name, seed, params, times, observe, source, budget=budget)


def version() -> str:
    try:
        from importlib.metadata import version as _v
        return _v("granukin")
    except Exception:  # not installed: running from a checkout
        return "0+unknown"


def run(source, progress: Progress | None = None) -> dict[str, Any]:
    """Run a scene and return its result.

    Returns ``{"scene", "model", "seed", "version", "wall_time", "status", "error",
    "observables"}``; ``status`` is ``"ok"``, ``"interrupted"`` (Ctrl-C: the observables
    cover the time run) or the error is raised with the partial result attached as
    ``err.result``.
    """
    scene = source if isinstance(source, Scene) else load(source)
    spec = model(scene.model)
    progress = progress or Progress(1.0, enabled=False)
    t0 = _time.perf_counter()
    result = {"scene": scene.as_dict(), "model": scene.model, "seed": scene.seed,
              "version": version(), "status": "ok", "error": None}
    try:
        with progress:
            observables = spec.run(scene, progress)
    except Exception as err:
        partial = getattr(err, "partial", None)
        result.update(status="failed", error=f"{type(err).__name__}: {err}",
                      wall_time=_time.perf_counter() - t0, observables=partial or {})
        err.result = result
        raise
    if progress.stop:
        result["status"] = "interrupted"
    result["wall_time"] = _time.perf_counter() - t0
    result["warnings"] = list(scene.warnings)
    result["observables"] = observables
    return result


def to_json(obj):
    """Numpy-aware conversion to plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_json(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if np.isfinite(x) else (None if np.isnan(x) else ("inf" if x > 0 else "-inf"))
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write(result: dict[str, Any], out: str | os.PathLike, replaces: dict | None = None) -> Path:
    """Write ``result.json``, ``arrays.npz`` (every curve) and one PNG per curve in ``out``;
    return the path of the JSON file written.

    Each file is written to a temporary name and renamed, so a crash never leaves a torn file.
    ``replaces`` is the earlier result ``out`` holds (see :func:`granukin.scenes.output.earlier_result`),
    or None. A failed result never replaces it: it is written alone as ``result.failed.json``
    and the earlier files stay as they were. Any other result replaces it, and the earlier
    files it does not write itself (PNGs of other curves, arrays.npz, a result.failed.json)
    are removed once the new result.json is in place.
    """
    from .output import plot_curve, result_files

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if replaces is not None and result.get("status") == "failed":
        return _write_json(result, out / "result.failed.json")
    written, arrays = ["result.json"], {}
    for name, obs in result.get("observables", {}).items():
        if isinstance(obs, dict) and "value" not in obs:
            for col, val in obs.items():
                if isinstance(val, np.ndarray):
                    arrays[f"{name}.{col}"] = val
            if "plot" in obs:
                plot_curve(name, obs, out / f"{name}.tmp.png", result)
                os.replace(out / f"{name}.tmp.png", out / f"{name}.png")
                written.append(f"{name}.png")
    if arrays:
        tmp = out / "arrays.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, out / "arrays.npz")
        written.append("arrays.npz")
    path = _write_json(result, out / "result.json")
    if replaces is not None:
        for name in {*result_files(replaces), "result.failed.json"} - set(written):
            (out / name).unlink(missing_ok=True)
    return path


def _write_json(result: dict[str, Any], path: Path) -> Path:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(to_json(result), indent=1))
    os.replace(tmp, path)
    return path
