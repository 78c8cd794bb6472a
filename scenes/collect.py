"""Collected results of a sweep: its scalar observables as a labelled table.

:func:`collect` reads a sweep folder into a :class:`Table` (one array per observable over the
grid, NaN where a point failed or has not run). :func:`write` saves it as
``DIR/results.csv`` (tidy: one row per point, the axes as columns) and, where xarray is
installed, ``DIR/results.nc``: a Dataset with the axes as dimension coordinates, companion
keys (e.g. ``dt`` following ``tau``) as coordinates along their axis, and for each scalar
observable ``NAME`` and ``NAME_stderr``.
"""
from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import sweep as SW
from .spec import SceneError


@dataclass
class Table:
    """Scalars of a sweep over its grid (arrays of shape ``sweep.shape``)."""

    sweep: SW.Sweep
    status: np.ndarray              # "ok", "failed" or "left"
    values: dict[str, np.ndarray]   # observable -> value, NaN where missing
    stderr: dict[str, np.ndarray]
    errors: dict[int, str]

    @property
    def dims(self) -> list[str]:
        return [a.name for a in self.sweep.axes]


def collect(out) -> Table:
    """Read the sweep folder ``out`` (see :mod:`granukin.scenes.sweep`)."""
    out = Path(out)
    record = out / "sweep.json"
    if not record.exists():
        raise SceneError(f"DIR {str(out)!r}: not a sweep folder (no sweep.json); give the "
                         "-o folder of a granular sweep")
    sweep = SW.load(json.loads(record.read_text()))
    shape = sweep.shape
    status = np.full(shape, "left", dtype=object)
    values, stderr, errors = {}, {}, {}
    for i in range(len(sweep)):
        path = SW.point_dir(out, i) / "result.json"
        if not path.exists():
            continue
        result = json.loads(path.read_text())
        k = sweep.index(i)
        status[k] = result["status"]
        if result["status"] != "ok":
            errors[i] = result.get("error")
            continue
        for name, obs in result["observables"].items():
            if isinstance(obs, dict) and "value" in obs:
                if name not in values:
                    values[name] = np.full(shape, np.nan)
                    stderr[name] = np.full(shape, np.nan)
                values[name][k] = np.nan if obs["value"] is None else float(obs["value"])
                stderr[name][k] = np.nan if obs.get("stderr") is None else float(obs["stderr"])
    return Table(sweep, status.astype(str), values, stderr, errors)


def rows(table: Table) -> list[dict]:
    """The tidy table: one dict per point (axes, seed, status, observables, error)."""
    out = []
    for i in range(len(table.sweep)):
        k = table.sweep.index(i)
        row = {"point": i, **table.sweep.coords(i), "seed": table.sweep.point_seed(i),
               "status": table.status[k]}
        for name in table.values:
            row[name] = table.values[name][k]
            row[f"{name}_stderr"] = table.stderr[name][k]
        row["error"] = table.errors.get(i, "")
        out.append(row)
    return out


def to_dataset(table: Table):
    """The table as an xarray Dataset (axes as coordinates)."""
    import xarray as xr

    coords = {}
    for a in table.sweep.axes:
        coords[a.name] = (a.name, np.asarray(a.values))
        for key, vals in a.companions.items():
            coords[key] = (a.name, np.asarray(vals))
    dims = table.dims
    data = {"status": (dims, table.status)}
    for name in table.values:
        data[name] = (dims, table.values[name])
        data[f"{name}_stderr"] = (dims, table.stderr[name])
    attrs = {"sweep": json.dumps(table.sweep.as_dict()), "model": table.sweep.base["model"]}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write(out) -> list[Path]:
    """Write ``results.csv`` and, with xarray, ``results.nc`` in ``out``; return their paths."""
    out = Path(out)
    table = collect(out)
    table_rows = rows(table)
    paths = [out / "results.csv"]
    tmp = out / "results.csv.tmp"
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(table_rows[0]))
        writer.writeheader()
        writer.writerows(table_rows)
    os.replace(tmp, paths[0])
    try:
        import xarray  # noqa: F401
    except ImportError:
        return paths
    tmp = out / "results.nc.tmp"
    to_dataset(table).to_netcdf(tmp)
    os.replace(tmp, out / "results.nc")
    return paths + [out / "results.nc"]
