"""The result types every model returns: estimates, curves, and the results of one run.

They are dicts (what ``result.json`` holds, key for key) with attribute access and a
conversion to xarray, the same for ``langevin``, ``boxes`` and ``meanfield``:

- :class:`Estimate`: a measured number, ``value``, ``stderr`` (its standard error; 0 for a
  deterministic solution, NaN where no error can be given) and ``samples``.
- :class:`Curve`: named columns over one coordinate (``plot["x"]``), with how to draw them
  (``plot``) and scalars that belong to the curve (e.g. ``T`` of a velocity pdf).
- :class:`Results`: observable name -> Estimate, Curve or a plain dict (fits, notes).

``to_xarray()`` needs xarray (``pip install 'granukin[sweep]'``).
"""
from __future__ import annotations

import numbers

import numpy as np


def _xarray():
    try:
        import xarray
    except ImportError:
        raise ImportError("to_xarray needs xarray: python3 -m pip install 'granukin[sweep]'") from None
    return xarray


class Estimate(dict):
    """A measured number: ``value``, ``stderr`` and ``samples`` (``{"value", "stderr",
    "samples"}`` as a dict)."""

    def __init__(self, value: float, stderr: float, samples: int | None = None, **more):
        super().__init__(value=float(value), stderr=float(stderr), **more)
        if samples is not None:
            self["samples"] = int(samples)

    value = property(lambda self: self["value"], doc="the estimate")
    stderr = property(lambda self: self["stderr"], doc="its standard error")
    samples = property(lambda self: self.get("samples"), doc="the samples it averages (None: not a sample mean)")

    def __repr__(self):
        return f"Estimate({self['value']:.6g} ± {self['stderr']:.2g})"

    def to_xarray(self):
        """A 0-d ``xarray.DataArray`` of the value, with ``stderr`` and ``samples`` as attributes."""
        return _xarray().DataArray(self["value"], attrs={k: v for k, v in self.items() if k != "value"})


class Curve(dict):
    """Named columns over the coordinate ``plot["x"]``, with ``plot`` saying how to draw
    them; other entries are the curve's scalars and arrays."""

    @property
    def x(self) -> str:
        """The name of the coordinate column."""
        return self["plot"]["x"]

    def to_xarray(self):
        """An ``xarray.Dataset``: 1-d columns as long as the coordinate along it, 2-d arrays
        with one axis that long along it and an index dimension (``NAME_index``), other
        arrays along their own dimension (``NAME_dimK``), scalars and estimates (NAME,
        NAME_stderr) as attributes."""
        xr = _xarray()
        x = self.x
        n = len(self[x])
        data, attrs = {}, {}
        for key, val in self.items():
            if key in ("plot", x):
                continue
            if isinstance(val, (numbers.Number, str, bool)) or val is None:
                attrs[key] = val
                continue
            if isinstance(val, dict) and "value" in val and "stderr" in val:   # an estimate of the curve
                attrs[key], attrs[f"{key}_stderr"] = val["value"], val["stderr"]
                continue
            arr = np.asarray(val)
            if arr.ndim == 1 and arr.size == n:
                data[key] = (x, arr)
            elif arr.ndim == 2 and n in arr.shape:
                data[key] = ((x, f"{key}_index") if arr.shape[0] == n else (f"{key}_index", x), arr)
            elif arr.dtype != object:
                data[key] = ([f"{key}_dim{i}" for i in range(arr.ndim)], arr)
        return xr.Dataset(data, coords={x: np.asarray(self[x])}, attrs=attrs)


class Results(dict):
    """The observables of one run: name -> :class:`Estimate`, :class:`Curve` or dict;
    ``warnings``, sentences about what the numbers may lack (e.g. unknown errors)."""

    warnings: tuple | list = ()

    def estimates(self) -> dict[str, Estimate]:
        """The observables that are numbers."""
        return {k: v for k, v in self.items() if isinstance(v, Estimate)}

    def curves(self) -> dict[str, Curve]:
        """The observables that are curves."""
        return {k: v for k, v in self.items() if isinstance(v, Curve)}

    def to_xarray(self):
        """One ``xarray.Dataset``: each estimate a 0-d variable NAME (with NAME_stderr), each
        curve's columns NAME.COLUMN along the dimension NAME.X (its coordinate)."""
        xr = _xarray()
        parts = [xr.Dataset({k: e["value"], f"{k}_stderr": e["stderr"]}) for k, e in self.estimates().items()]
        for name, curve in self.curves().items():
            ds = curve.to_xarray()
            ds = ds.rename({d: f"{name}.{d}" for d in ds.dims} | {v: f"{name}.{v}" for v in ds.data_vars})
            parts.append(ds)
        return xr.merge(parts) if parts else xr.Dataset()


def typed(value):
    """``value`` as its result type: a dict with ``plot`` a :class:`Curve`, one with
    ``value`` and ``stderr`` an :class:`Estimate`, anything else as it is."""
    if isinstance(value, (Estimate, Curve)) or not isinstance(value, dict):
        return value
    if "plot" in value:
        return Curve(value)
    if "value" in value and "stderr" in value:
        more = {k: v for k, v in value.items() if k not in ("value", "stderr", "samples")}
        return Estimate(value["value"], value["stderr"], value.get("samples"), **more)
    return value


def results(observables: dict) -> Results:
    """A :class:`Results` of ``observables``, each entry :func:`typed`."""
    return Results({k: typed(v) for k, v in observables.items()})
