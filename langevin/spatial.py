"""Spatial observables of the particle models (paper sections II and III), for positions
of shape (N,) (the ring) or (N, d) (the Bird process) on a torus of side L.

Pure functions of one configuration, and :class:`~langevin.observables.Observer` s that
average them over the samples of a run, with standard errors from contiguous blocks of
samples (:func:`langevin.stats.block_means`):

* :func:`correlation_integral` C(R) (eq. co_fun; ordered pairs i != j, minimum image) on a
  grid of R, and :func:`fit_d2` the correlation dimension d2, the slope of log C against
  log R over a stated or detected range. O(N log N) per sample in 1D (sorting), cell
  lists in 2D/3D, never all pairs.
* :func:`box_counts`, :func:`entropy_h` h_M = -sum_j (m_j/N) log(m_j/N), and
  :func:`entropy_uniform` its exact expectation for N independent uniform particles
  (binomial occupancies): H_M = exp(<h_M>), H_M* = exp(<h_M*>).
* f_M(m) (:class:`DensityPdf`): the fraction of the M boxes holding m particles;
  Poisson(N/M) in a homogeneous gas (binomial exactly).
* T_M(m) (:func:`box_temperature`): (1/(m d)) sum_{j in box} |v_j - <v>_box|^2, averaged
  over boxes holding m particles (paper's T_M, per degree of freedom), and about zero
  (``T_zero``: the variances eq. (numerica) mixes; this reading gives the paper's exponents
  in Figs. 10, 23, 24).
* :func:`neighbour_counts`: the velocity pdf restricted to particles with m others within
  radius R (paper Fig. 20).
* :func:`sonine_a2` a2 = d <|v|^4> / ((d+2) <|v|^2>^2) - 1, 0 for a Maxwellian.
* snapshots: a 2D scatter (Fig. 11) or a 1D histogram (Fig. 4).
* :func:`tau_c_measured`: the measured collision time.

M boxes in d dimensions form the grid :func:`box_grid` (k_1 x ... x k_d = M, as close to
cubic as M's divisors allow), so M need not be a d-th power (the paper's M = 3200 in 2D).
"""
from __future__ import annotations

import math

import numpy as np

from scenes.output import pyplot, save

from . import _spatial_kernels as SK
from .observables import Observer, Series
from .stats import block_means, scalar


def as_points(x) -> np.ndarray:
    """Positions as a float (N, d) array ((N,) becomes (N, 1))."""
    x = np.asarray(x, dtype=float)
    return x[:, None] if x.ndim == 1 else x


def log_grid(R_min: float, R_max: float, points: int) -> np.ndarray:
    """``points`` radii evenly spaced in log R from R_min to R_max."""
    if not 0 < R_min < R_max:
        raise ValueError(f"R_min = {R_min!r}, R_max = {R_max!r}: need 0 < R_min < R_max")
    return np.geomspace(R_min, R_max, points)


def _cells(L: float, d: int, N: int, R: float) -> int:
    """Cells per side for radius R: side >= R, about one particle per cell at most."""
    n = min(int(math.floor(L / R)), max(1, int(math.floor(N ** (1.0 / d) + 1e-9))))
    return n if n >= 3 else 1


def pair_counts(x, L: float, R) -> np.ndarray:
    """Number of unordered pairs closer than each R_k (minimum image), R ascending.

    1D: sort the folded positions, then for each R one searchsorted over the positions
    continued by one period (O(K N log N)). 2D/3D: a cell list of side >= R_max
    (O(N (1 + n R_max^d)), n = N/L^d).
    """
    x = as_points(x)
    R = np.asarray(R, dtype=float)
    N, d = x.shape
    if d == 1:
        xs = np.sort(np.mod(x[:, 0], L))
        ext = np.concatenate([xs, xs + L])
        counts = np.empty(R.size, np.int64)
        for k, Rk in enumerate(R):
            if Rk > L / 2:  # every minimum-image distance is <= L/2
                counts[k] = N * (N - 1) // 2
                continue
            # j ahead of i (cyclically) with 0 <= x_j - x_i < R: each close pair once
            ahead = np.searchsorted(ext, xs + Rk, side="left") - np.arange(1, N + 1)
            counts[k] = int(np.minimum(ahead, N - 1).sum())
        return counts
    R2 = R * R
    return np.cumsum(SK.pair_histogram(x, float(L), R2, _cells(L, d, N, float(R[-1]))))


def correlation_integral(x, L: float, R) -> np.ndarray:
    """C(R_k): the fraction of ordered pairs i != j closer than R_k (eq. co_fun without the
    diagonal i = j; minimum image). ``x`` (N,) or (N, d), ``R`` ascending."""
    N = as_points(x).shape[0]
    return 2.0 * pair_counts(x, L, R) / (N * (N - 1.0))


def fit_d2(R, C, fit_range=None, min_decades: float = 1.0, R_floor: float = 0.0):
    """Correlation dimension: the least-squares slope of log C against log R.

    ``fit_range = (R_lo, R_hi)`` uses the grid points inside it; ``None`` detects it: among
    windows of consecutive grid points with C > 0 spanning at least ``min_decades``
    decades (or the whole usable grid if shorter) and starting at R >= ``R_floor``, the
    one whose points lie closest to a straight line (smallest RMS residual). The Bird
    process passes R_floor = l: no fractal scaling is expected below the collision range
    (paper section III). Returns ``(d2, (R_lo, R_hi))``.
    """
    R = np.asarray(R, dtype=float)
    C = np.asarray(C, dtype=float)
    ok = (C > 0) & ((R >= R_floor) | (fit_range is not None))
    lr, lc = np.log(R[ok]), np.log(C[ok])
    if fit_range is not None:
        sel = (R[ok] >= fit_range[0]) & (R[ok] <= fit_range[1])
        if sel.sum() < 2:
            raise ValueError(f"fit_range = {tuple(fit_range)}: fewer than 2 grid points with C > 0")
        slope = np.polyfit(lr[sel], lc[sel], 1)[0]
        return float(slope), (float(R[ok][sel][0]), float(R[ok][sel][-1]))
    n = lr.size
    if n < 2:
        return float("nan"), (float("nan"), float("nan"))
    span = min_decades * math.log(10.0)
    windows = [(a, int(np.searchsorted(lr, lr[a] + span - 1e-12))) for a in range(n)]
    windows = [(a, b) for a, b in windows if b < n] or [(0, n - 1)]
    best = None
    for a, b in windows:
        p = np.polyfit(lr[a:b + 1], lc[a:b + 1], 1)
        rms = float(np.sqrt(np.mean((np.polyval(p, lr[a:b + 1]) - lc[a:b + 1]) ** 2)))
        if best is None or rms < best[0]:
            best = (rms, p[0], a, b)
    _, slope, a, b = best
    return float(slope), (float(math.exp(lr[a])), float(math.exp(lr[b])))


def box_grid(M: int, d: int) -> tuple[int, ...]:
    """Boxes per side (k_1, ..., k_d) with product M, as close to equal as the divisors of
    M allow (largest first)."""
    if M < 1:
        raise ValueError(f"M = {M!r}: must be an integer >= 1")
    if d == 1:
        return (M,)
    best = None
    for k in range(1, M + 1):
        if M % k:
            continue
        rest = box_grid(M // k, d - 1)
        sides = tuple(sorted((k,) + rest, reverse=True))
        if best is None or sides[0] / sides[-1] < best[0] / best[-1]:
            best = sides
    return best


def box_index(x, L: float, M: int) -> np.ndarray:
    """Box (0..M-1) of each particle for M equal boxes of the torus (grid :func:`box_grid`)."""
    x = as_points(x)
    sides = box_grid(M, x.shape[1])
    idx = np.zeros(x.shape[0], np.int64)
    for k, n in enumerate(sides):
        q = np.floor(np.mod(x[:, k], L) * (n / L)).astype(np.int64)
        idx = idx * n + np.minimum(q, n - 1)
    return idx


def box_counts(x, L: float, M: int) -> np.ndarray:
    """Occupancies m_j of the M boxes."""
    return np.bincount(box_index(x, L, M), minlength=M)


def entropy_h(counts) -> float:
    """h_M = -sum_j (m_j/N) log(m_j/N) of box occupancies (empty boxes give 0)."""
    m = np.asarray(counts, dtype=float)
    q = m[m > 0] / m.sum()
    return float(-(q * np.log(q)).sum())


def entropy_uniform(N: int, M: int) -> float:
    """<h_M*>: exact expectation of h_M for N independent uniform particles in M boxes,
    -M sum_m Binom(m; N, 1/M) (m/N) log(m/N). H_M* = exp of it (N=200, M=80: 64.16;
    the Poisson approximation of eq. poissonh gives 64.00)."""
    from scipy.stats import binom

    m = np.arange(1, N + 1)
    q = m / N
    return float(-M * np.sum(binom.pmf(m, N, 1.0 / M) * q * np.log(q)))


def density_pdf_uniform(N: int, M: int, m) -> tuple[np.ndarray, np.ndarray]:
    """f_M(m) of independent uniform particles: (binomial(N, 1/M), Poisson(N/M))."""
    from scipy.stats import binom, poisson

    return binom.pmf(m, N, 1.0 / M), poisson.pmf(m, N / M)


BOX_MEANS = ("box", "zero")


def box_temperature(x, v, L: float, M: int, about: str = "box") -> tuple[np.ndarray, np.ndarray]:
    """Per occupied box: (m, T_M).

    ``about = "box"``: T = (1/(m d)) sum |v_j - <v>_box|^2, the paper's formula read with
    <v>_m the box's own mean (its expectation for independent velocities of variance T_g is
    T_g (m-1)/m); ``"zero"``: T = (1/(m d)) sum |v_j|^2, the variance of the zero-mean
    Gaussians that eq. (numerica) mixes (<v>_m read as the mean over all boxes holding m,
    zero by symmetry; unbiased, m = 1 included).
    """
    if about not in BOX_MEANS:
        raise ValueError(f"about = {about!r}: must be one of {', '.join(BOX_MEANS)}")
    m, T_box, T_zero = _box_temperatures(x, v, L, M)
    return m, T_box if about == "box" else T_zero


def _box_temperatures(x, v, L: float, M: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per occupied box: (m, T about the box's mean, T about zero) (:func:`box_temperature`)."""
    v = as_points(v)
    d = v.shape[1]
    idx = box_index(x, L, M)
    m = np.bincount(idx, minlength=M)
    occ = m > 0
    s2 = np.bincount(idx, weights=(v * v).sum(axis=1), minlength=M)[occ]
    s1sq = sum(np.bincount(idx, weights=v[:, k], minlength=M)[occ] ** 2 for k in range(d))
    m = m[occ]
    return m, np.maximum((s2 - s1sq / m) / (m * d), 0.0), s2 / (m * d)


def neighbour_counts(x, L: float, R: float) -> np.ndarray:
    """For each particle, the number of others within minimum-image distance R (< L/2)."""
    x = as_points(x)
    N, d = x.shape
    if d == 1:
        xs_order = np.argsort(np.mod(x[:, 0], L))
        xs = np.mod(x[:, 0], L)[xs_order]
        ext = np.concatenate([xs - L, xs, xs + L])
        hi = np.searchsorted(ext, xs + R, side="left")
        lo = np.searchsorted(ext, xs - R, side="right")
        out = np.empty(N, np.int64)
        out[xs_order] = np.minimum(hi - lo - 1, N - 1)
        return out
    return SK.neighbour_counts(x, float(L), float(R), _cells(L, d, N, R))


def sonine_a2(v) -> float:
    """a2 = d <|v|^4> / ((d+2) <|v|^2>^2) - 1 over the particles (moments about 0).
    For N independent Maxwellian velocities its expectation is exactly -2/(N d + 2)."""
    v = as_points(v)
    d = v.shape[1]
    q = (v * v).sum(axis=1)
    return float(d * np.mean(q * q) / ((d + 2) * np.mean(q) ** 2) - 1.0)


def plot_snapshot(x, L: float, path, title: str = "", bins: int = 50):
    """PNG of one configuration: scatter of the first two coordinates (d >= 2, Fig. 11)
    or a histogram of the positions (d = 1, Fig. 4)."""
    plt = pyplot()

    x = np.mod(as_points(x), L)
    fig, ax = plt.subplots(figsize=(5, 5) if x.shape[1] > 1 else (6, 3.5))
    if x.shape[1] == 1:
        ax.hist(x[:, 0], bins=bins, range=(0, L), histtype="step")
        ax.axhline(x.shape[0] / bins, ls="--", c="k", lw=0.8)
        ax.set_xlabel("x")
        ax.set_ylabel("particles per bin")
    else:
        ax.plot(x[:, 0], x[:, 1], ",", c="k") if x.shape[0] > 20000 else \
            ax.scatter(x[:, 0], x[:, 1], s=1, c="k")
        ax.set_xlim(0, L)
        ax.set_ylim(0, L)
        ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    save(fig, path)
    return path


# ---------------------------------------------------------------- observers

def _block_of(k: int, n_chunks: int, n_blocks: int) -> int:
    return min(n_blocks - 1, k * n_blocks // max(n_chunks, 1))


def _grow(a: np.ndarray, width: int) -> np.ndarray:
    """``a`` (blocks, k) widened with zero columns to at least ``width``."""
    return a if a.shape[1] >= width else np.pad(a, ((0, 0), (0, width - a.shape[1])))


def _block_stderr(values: np.ndarray) -> np.ndarray:
    """Standard error of the mean of per-block estimates (rows)."""
    if values.shape[0] < 2:
        return np.full(values.shape[1:], np.nan)
    return values.std(axis=0, ddof=1) / math.sqrt(values.shape[0])


class CorrelationIntegral(Observer):
    """C(R) averaged over samples, with block errors, and d2 (:func:`fit_d2`).

    ``include_self``: count the N pairs i = j too, normalised by N^2, as the paper's eq.
    (co_fun) does: C_paper = 1/N + (1 - 1/N) C. The constant 1/N flattens log C at small R,
    so d2 fitted on it is lower than on the pairs i != j (DESIGN.md's definition, the default).
    """

    def __init__(self, L, R, fit_range=None, R_floor: float = 0.0, n_blocks: int = 16,
                 include_self: bool = False):
        self.L, self.R, self.fit_range, self.n_blocks = L, np.asarray(R, float), fit_range, n_blocks
        self.R_floor = R_floor
        self.include_self = include_self
        self.rows: list[np.ndarray] = []

    def observe(self, sim, chunk):
        C = correlation_integral(sim.x, self.L, self.R)
        if self.include_self:
            C = 1.0 / sim.N + (1.0 - 1.0 / sim.N) * C
        self.rows.append(C)

    def result(self):
        rows = np.array(self.rows)
        C = rows.mean(axis=0)
        blocks = block_means(rows, self.n_blocks)
        d2, rng = fit_d2(self.R, C, self.fit_range, R_floor=self.R_floor)
        slopes = [fit_d2(self.R, b, rng)[0] for b in blocks if np.sum(b > 0) >= 2] \
            if math.isfinite(d2) else []
        sel = (self.R >= rng[0]) & (self.R <= rng[1]) & (C > 0) if math.isfinite(d2) else self.R < 0
        fit = np.full_like(C, np.nan)
        if sel.any():
            p = np.polyfit(np.log(self.R[sel]), np.log(C[sel]), 1)
            fit[sel] = np.exp(np.polyval(p, np.log(self.R[sel])))
        return {"R": self.R, "C": C, "stderr": _block_stderr(blocks), "fit": fit,
                "d2": d2, "d2_stderr": float(np.std(slopes, ddof=1) / math.sqrt(len(slopes)))
                if len(slopes) > 1 else float("nan"),
                "fit_range": list(rng), "samples": len(self.rows),
                "plot": {"x": "R", "y": ["C", "fit"], "yerr": {"C": "stderr"}, "logx": True,
                         "logy": True, "style": {"C": "o", "fit": "-"},
                         "xlabel": "R", "ylabel": "C(R)"}}


class Entropy(Observer):
    """h_M per sample; result: H_M/H_M* with H_M = exp<h_M>, H_M* = exp<h_M*> (exact)."""

    def __init__(self, L, M, N):
        self.L, self.M, self.N = L, M, N
        self.h: list[float] = []

    def observe(self, sim, chunk):
        self.h.append(entropy_h(box_counts(sim.x, self.L, self.M)))

    def result(self):
        h = scalar(self.h)
        H = math.exp(h["value"])
        H_star = math.exp(entropy_uniform(self.N, self.M))
        return {"value": H / H_star, "stderr": H * h["stderr"] / H_star, "H_M": H,
                "H_M_stderr": H * h["stderr"], "H_M_star": H_star, "h_M": h["value"],
                "M": self.M, "samples": h["samples"]}


class DensityPdf(Observer):
    """f_M(m), the fraction of boxes holding m particles, with the homogeneous laws."""

    def __init__(self, L, M, N, n_chunks, n_blocks: int = 16):
        self.L, self.M, self.N = L, M, N
        self.n_chunks, self.n_blocks = n_chunks, n_blocks
        self.hist = np.zeros((n_blocks, 1))   # [block, m], widened as larger m appear
        self.k = 0

    def observe(self, sim, chunk):
        b = _block_of(self.k, self.n_chunks, self.n_blocks)
        c = np.bincount(box_counts(sim.x, self.L, self.M))
        self.hist = _grow(self.hist, c.size)
        self.hist[b, :c.size] += c
        self.k += 1

    def result(self):
        used = self.hist.sum(axis=1) > 0
        per_block = self.hist[used] / self.hist[used].sum(axis=1, keepdims=True)
        f = self.hist.sum(axis=0) / max(self.hist.sum(), 1)
        top = int(np.nonzero(f)[0].max()) + 1 if f.any() else 1
        m = np.arange(top + 1)
        binomial, poisson = density_pdf_uniform(self.N, self.M, m)
        f = np.append(f, 0.0)[:top + 1]
        return {"m": m, "f": f, "stderr": np.append(_block_stderr(per_block), 0.0)[:top + 1],
                "binomial": binomial, "poisson": poisson, "M": self.M,
                "plot": {"x": "m", "y": ["f", "poisson"], "yerr": {"f": "stderr"},
                         "logy": True, "style": {"f": "o", "poisson": "--"},
                         "xlabel": "m", "ylabel": "f_M(m)"}}


class BoxTemperature(Observer):
    """T_M(m) averaged over boxes and samples, both readings of :func:`box_temperature`:
    ``T`` about each box's mean (the paper's formula; ``T_unbiased`` = T m/(m-1)) and
    ``T_zero`` about zero, each with its block standard error."""

    def __init__(self, L, M, n_chunks, n_blocks: int = 16):
        self.L, self.M = L, M
        self.n_chunks, self.n_blocks = n_chunks, n_blocks
        self.sums = {about: np.zeros((n_blocks, 1)) for about in BOX_MEANS}  # [block, m], widened
        self.num = np.zeros((n_blocks, 1))
        self.k = 0

    def observe(self, sim, chunk):
        b = _block_of(self.k, self.n_chunks, self.n_blocks)
        m, *Ts = _box_temperatures(sim.x, sim.v, self.L, self.M)
        width = int(m.max()) + 1
        for about, T in zip(BOX_MEANS, Ts):
            self.sums[about] = _grow(self.sums[about], width)
            self.sums[about][b, :width] += np.bincount(m, weights=T, minlength=width)
        self.num = _grow(self.num, width)
        self.num[b, :width] += np.bincount(m, minlength=width)
        self.k += 1

    def result(self):
        num = self.num.sum(axis=0)
        m = np.nonzero(num)[0]
        m = m[m >= 1]
        used = self.num.sum(axis=1) > 0
        out = {"m": m, "boxes": num[m], "M": self.M}
        for about, key in (("box", "T"), ("zero", "T_zero")):
            s = self.sums[about]
            with np.errstate(invalid="ignore", divide="ignore"):
                per_block = s[:, m] / self.num[:, m]
            out[key] = s.sum(axis=0)[m] / num[m]
            out["stderr" if about == "box" else "stderr_zero"] = np.array(
                [_block_stderr(col[np.isfinite(col)][:, None])[0] if np.isfinite(col).sum() > 1
                 else np.nan for col in per_block[used].T]) if m.size else np.zeros(0)
        # the (m-1)/m bias of subtracting the box's own mean, undone
        out["T_unbiased"] = np.where(m >= 2, out["T"] * m / np.maximum(m - 1, 1), np.nan)
        out["plot"] = {"x": "m", "y": ["T", "T_unbiased", "T_zero"],
                       "yerr": {"T": "stderr", "T_zero": "stderr_zero"}, "logx": True, "logy": True,
                       "style": {"T": "o", "T_unbiased": "x", "T_zero": "s"}, "xlabel": "m",
                       "ylabel": "T_M(m): about the box mean (T), about zero (T_zero)"}
        return out


class VelocityPdfAtDensity(Observer):
    """Velocity pdf (components pooled) of particles with exactly m others within R, and
    its flatness a2_1 = <v^4>/(3 <v^2>^2) - 1 per component (0 for a Gaussian). Histogram
    range +-vmax u, u the rms velocity component of all particles at the first sample."""

    def __init__(self, L, R, ms, bins, vmax, n_chunks, n_blocks: int = 16):
        self.L, self.R, self.ms = L, R, list(ms)
        self.bins, self.vmax = bins, vmax
        self.edges = None
        self.n_chunks, self.n_blocks = n_chunks, n_blocks
        self.hist = np.zeros((len(self.ms), n_blocks, bins))
        self.n = np.zeros((len(self.ms), n_blocks))
        self.v2 = np.zeros(len(self.ms))
        self.v4 = np.zeros(len(self.ms))
        self.k = 0

    def observe(self, sim, chunk):
        b = _block_of(self.k, self.n_chunks, self.n_blocks)
        counts = neighbour_counts(sim.x, self.L, self.R)
        v = as_points(sim.v)
        if self.edges is None:
            u = math.sqrt(float(np.mean(v * v))) or 1.0
            self.edges = np.linspace(-self.vmax * u, self.vmax * u, self.bins + 1)
        for a, m in enumerate(self.ms):
            sel = v[counts == m].reshape(-1)
            self.hist[a, b] += np.histogram(sel, self.edges)[0]
            self.n[a, b] += sel.size
            self.v2[a] += float(sel @ sel)
            self.v4[a] += float((sel * sel) @ (sel * sel))
        self.k += 1

    def result(self):
        if self.edges is None:
            return {}
        width = np.diff(self.edges)
        centres = 0.5 * (self.edges[1:] + self.edges[:-1])
        out = {"v": centres, "m": np.array(self.ms), "R": self.R}
        ys = []
        for a, m in enumerate(self.ms):
            n = self.n[a].sum()
            pdf = self.hist[a].sum(axis=0) / max(n, 1) / width
            used = self.n[a] > 0
            per_block = self.hist[a][used] / self.n[a][used][:, None] / width
            T = self.v2[a] / n if n else float("nan")
            out[f"pdf_m{m}"] = pdf
            out[f"stderr_m{m}"] = _block_stderr(per_block)
            out[f"gaussian_m{m}"] = np.exp(-centres ** 2 / (2 * T)) / math.sqrt(2 * math.pi * T) \
                if n else np.full_like(centres, np.nan)
            out[f"T_m{m}"] = T
            out[f"a2_m{m}"] = self.v4[a] / n / (3 * T * T) - 1 if n else float("nan")
            out[f"samples_m{m}"] = int(n)
            ys += [f"pdf_m{m}", f"gaussian_m{m}"]
        out["plot"] = {"x": "v", "y": ys, "yerr": {f"pdf_m{m}": f"stderr_m{m}" for m in self.ms},
                       "logy": True, "xlabel": "v", "ylabel": "P(v | m neighbours within R)"}
        return out


class Snapshot(Observer):
    """The configuration at the sample nearest to a fraction ``at`` of the run."""

    def __init__(self, L, at, n_chunks, bins):
        self.L, self.bins = L, bins
        self.when = min(n_chunks - 1, int(round(at * (n_chunks - 1))))
        self.k = 0
        self.x = None
        self.t = float("nan")

    def observe(self, sim, chunk):
        if self.k == self.when or self.x is None:
            self.x = np.mod(as_points(sim.x), self.L)
            self.t = sim.t
        self.k += 1

    def result(self):
        if self.x is None:
            return {}
        if self.x.shape[1] == 1:
            edges = np.linspace(0, self.L, self.bins + 1)
            counts = np.histogram(self.x[:, 0], edges)[0].astype(float)
            return {"x": 0.5 * (edges[1:] + edges[:-1]), "particles": counts,
                    "mean": np.full(self.bins, self.x.shape[0] / self.bins), "t": self.t,
                    "plot": {"x": "x", "y": ["particles", "mean"], "step": True,
                             "xlabel": "x", "ylabel": "particles per bin"}}
        return {"x": self.x[:, 0], "y": self.x[:, 1], "positions": self.x, "t": self.t,
                "plot": {"x": "x", "y": ["y"], "style": {"y": ","},
                         "xlabel": "x", "ylabel": "y"}}


class A2Series(Observer):
    """a2 at every sample (scale free, so stationary in free cooling too)."""

    def __init__(self):
        self.t: list[float] = []
        self.a2: list[float] = []

    def observe(self, sim, chunk):
        self.t.append(sim.t)
        self.a2.append(sonine_a2(sim.v))

    def result(self):
        return {"t": np.array(self.t), "a2": np.array(self.a2),
                "plot": {"x": "t", "y": ["a2"], "logx": True, "xlabel": "t", "ylabel": "a2(t)"}}


def sonine_a2_series() -> Series:
    """a2 averaged over samples, with its block standard error."""
    return Series(lambda sim, c: sonine_a2(sim.v))


def tau_c_measured(per_collision: int) -> Series:
    """Measured collision time tau_c* = N t / (per_collision x collisions).

    ``per_collision = 2`` counts every collision for both partners: tau_c* = 1/chi
    (the ring's mean free time). ``per_collision = 1`` counts it for the initiator only:
    the Bird process's analogue of the imposed tau_c = dt/p, so tau_c* >= tau_c, with
    equality when every initiator finds a partner (paper section III); it is 2/chi.
    """
    return Series(lambda sim, c: sim.N * c.time / (per_collision * c.collisions)
                  if c.collisions else float("inf"))


def _default_M(N: int) -> int:
    return max(1, int(round(N / 2.5)))


def make_spatial_observers(observe: dict, sim, n_chunks: int) -> dict:
    """Observers for the spatial observables named in ``observe`` (name -> validated
    options of :data:`scenes.spatial.SPATIAL_OBSERVABLES`) on model ``sim``."""
    out = {}
    N, L, d = sim.N, sim.L, sim.d
    spacing = L / N ** (1.0 / d)
    if "correlation_integral" in observe:
        o = observe["correlation_integral"]
        R_max = o["R_max"] if o["R_max"] is not None else (L / 4 if d == 1 else min(L / 4, 10 * spacing))
        R_min = o["R_min"] if o["R_min"] is not None else min(0.01 * spacing, R_max / 10)
        fit = None if o["fit_min"] is None and o["fit_max"] is None else \
            (o["fit_min"] if o["fit_min"] is not None else R_min, o["fit_max"] if o["fit_max"] is not None else R_max)
        out["correlation_integral"] = CorrelationIntegral(L, log_grid(R_min, R_max, o["points"]), fit,
                                                          R_floor=getattr(sim, "l", 0.0),
                                                          include_self=o["include_self"])
    if "density_pdf" in observe:
        out["density_pdf"] = DensityPdf(L, observe["density_pdf"]["M"] or _default_M(N), N, n_chunks)
    if "box_temperature" in observe:
        out["box_temperature"] = BoxTemperature(L, observe["box_temperature"]["M"] or _default_M(N),
                                                n_chunks)
    if "entropy" in observe:
        out["entropy"] = Entropy(L, observe["entropy"]["M"] or _default_M(N), N)
    if "velocity_pdf_at_density" in observe:
        o = observe["velocity_pdf_at_density"]
        R = o["R"] if o["R"] is not None else 2.0 * spacing
        out["velocity_pdf_at_density"] = VelocityPdfAtDensity(L, R, o["m"], o["bins"], o["v_max"],
                                                              n_chunks)
    if "snapshot" in observe:
        o = observe["snapshot"]
        out["snapshot"] = Snapshot(L, o["at"], n_chunks, o["bins"])
    if "a2" in observe:
        out["a2"] = sonine_a2_series()
    if "a2_series" in observe:
        out["a2_series"] = A2Series()
    return out
