"""The backend stands alone (issue 21): its modules never import the scene layer or the paper
checks, plotting never sets or switches the matplotlib backend, and the split of
langevin.spatial into measures and observers left every number as it was."""
import ast
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from granukin.langevin import spatial as S

ROOT = Path(__file__).resolve().parents[1]
BACKEND = ("langevin", "boxes", "meanfield")


def package_of(name: str, names=()) -> list[str]:
    """The toolkit package (or other top-level package) a dotted import names: under the
    import root, ``granukin.scenes.x`` is ``scenes`` and ``from granukin import scenes`` too."""
    parts = name.split(".")
    if parts[0] != "granukin":
        return [parts[0]]
    return [parts[1]] if len(parts) > 1 else list(names)


def imported_packages(path: Path) -> list[tuple[int, str]]:
    """(line, package) of every import statement in the file, relative imports resolved
    against the file's own package."""
    package = path.relative_to(ROOT).parent.parts
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, top) for alias in node.names for top in package_of(alias.name)]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                found += [(node.lineno, top) for top in package_of(node.module, [a.name for a in node.names])]
            else:
                base = package[:len(package) - (node.level - 1)]
                found.append((node.lineno, base[0] if base else "<above the top package>"))
    return found


@pytest.mark.parametrize("package", BACKEND)
def test_backend_never_imports_the_scene_layer(package):
    """No module of langevin, boxes, meanfield imports scenes or paper_checks, at any depth
    of the file (a function-level import counts too)."""
    files = sorted((ROOT / package).rglob("*.py"))
    assert files
    bad = [f"{path.relative_to(ROOT)}:{line} imports {top}"
           for path in files for line, top in imported_packages(path)
           if top in ("scenes", "paper_checks", "<above the top package>")]
    assert not bad, "\n".join(bad)


def test_imports_and_plots_leave_the_matplotlib_backend_alone(tmp_path):
    """In a fresh interpreter with backend "svg" set: import every module of langevin, boxes,
    meanfield and scenes, run a ring scene with curve and spatial observables, write it with
    its PNGs and draw a 2D snapshot; the backend is still "svg" and pyplot was never imported."""
    script = textwrap.dedent(f"""
        import importlib, pkgutil, sys
        import matplotlib
        import numpy as np
        matplotlib.rcParams["backend"] = "svg"
        for name in {BACKEND + ("scenes",)!r}:
            package = importlib.import_module("granukin." + name)
            for module in pkgutil.walk_packages(package.__path__, "granukin." + name + "."):
                if not module.name.endswith("__main__"):
                    importlib.import_module(module.name)
        from granukin import scenes
        from granukin.langevin.plotting import plot_snapshot
        from granukin.scenes.scene import write
        result = scenes.run({{"model": "ring", "seed": 3,
                              "params": {{"N": 40, "tau": 1.0, "r": 0.9, "dt": 0.05}},
                              "time": {{"burn_in": 5.0, "duration": 20.0, "sample_every": 1.0}},
                              "observe": {{"velocity_pdf": {{"bins": 11}}, "snapshot": {{}},
                                           "correlation_integral": {{"points": 5}}}}}})
        out = {str(tmp_path)!r}
        write(result, out)
        plot_snapshot(np.random.default_rng(0).uniform(0, 5.0, (50, 2)), 5.0, out + "/snap.png")
        print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["svg", "False"]
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == ["correlation_integral.png", "snap.png", "snapshot.png", "velocity_pdf.png"]
    for png in pngs:
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# Numbers of the functions and observers of langevin.spatial, computed with the module
# before its split (commit a6cf57d), on this input: numpy default_rng(21), drawn in order.

def sample():
    rng = np.random.default_rng(21)
    x1, v1 = rng.uniform(0, 10.0, 30), rng.standard_normal(30)
    x2, v2 = rng.uniform(0, 4.0, (25, 2)), rng.standard_normal((25, 2))
    return x1, v1, x2, v2


R = np.geomspace(0.05, 2.0, 6)


def brute_C(x, L, R):
    """C(R) from all N (N - 1) ordered pairs i != j, minimum image."""
    x = S.as_points(x)
    dx = x[:, None, :] - x[None, :, :]
    dx -= L * np.round(dx / L)
    dist = np.sqrt((dx * dx).sum(axis=2))[~np.eye(len(x), dtype=bool)]
    return np.array([(dist < r).mean() for r in R])


def test_correlation_integral_and_d2_as_before_the_split():
    x1, _, x2, _ = sample()
    C1 = [0.009195402298850575, 0.020689655172413793, 0.05057471264367816, 0.10574712643678161,
          0.1793103448275862, 0.3563218390804598]
    C2 = [0.0, 0.0, 0.02, 0.056666666666666664, 0.15666666666666668, 0.7866666666666666]
    np.testing.assert_allclose(S.correlation_integral(x1, 10.0, R), C1, rtol=1e-13)
    np.testing.assert_allclose(S.correlation_integral(x2, 4.0, R), C2, rtol=1e-13)
    np.testing.assert_allclose(S.correlation_integral(x1, 10.0, R), brute_C(x1, 10.0, R), rtol=1e-13)
    np.testing.assert_allclose(S.correlation_integral(x2, 4.0, R), brute_C(x2, 4.0, R), rtol=1e-13)
    d2, window = S.fit_d2(R, C2)
    assert d2 == pytest.approx(1.6310035899420363, rel=1e-12)
    assert window == pytest.approx((0.2186724147886556, 2.0), rel=1e-12)


def test_boxes_entropy_and_neighbours_as_before_the_split():
    x1, v1, x2, v2 = sample()
    assert S.box_grid(3200, 2) == (64, 50)
    assert S.box_grid(12, 3) == (3, 2, 2)
    assert S.box_counts(x1, 10.0, 6).tolist() == [3, 6, 6, 4, 6, 5]
    assert S.box_counts(x2, 4.0, 6).tolist() == [3, 4, 2, 4, 8, 4]
    assert S.entropy_h(S.box_counts(x2, 4.0, 6)) == pytest.approx(1.7007479891081372, rel=1e-13)
    assert S.entropy_uniform(200, 80) == pytest.approx(4.161434726585684, rel=1e-13)
    binomial, poisson = S.density_pdf_uniform(30, 6, np.arange(4))
    np.testing.assert_allclose(binomial, [0.004212720233087436, 0.025276321398524624,
                                          0.07330133205572116, 0.13682915317067965], rtol=1e-12)
    np.testing.assert_allclose(poisson, [0.006737946999085467, 0.03368973499542734,
                                         0.08422433748856832, 0.1403738958142805], rtol=1e-12)
    m, T = S.box_temperature(x2, v2, 4.0, 6, about="box")
    assert m.tolist() == [3, 4, 2, 4, 8, 4]
    np.testing.assert_allclose(T, [0.43628216115450763, 0.24537309095732257, 0.03879411247379011,
                                   0.9091024654760544, 0.9137455354332514, 0.6730280519236431],
                               rtol=1e-12)
    m, T = S.box_temperature(x1, v1, 10.0, 6, about="zero")
    assert m.tolist() == [3, 6, 6, 4, 6, 5]
    np.testing.assert_allclose(T, [0.9870639002940825, 0.8510038441084623, 0.8790963138465177,
                                   0.7102577337397742, 0.6009117715954758, 0.25486424903931126],
                               rtol=1e-12)
    assert S.neighbour_counts(x1, 10.0, 0.7).tolist() == [
        1, 4, 5, 1, 6, 4, 4, 1, 4, 6, 5, 7, 4, 5, 0, 6, 5, 4, 4, 0, 4, 7, 4, 4, 4, 4, 3, 5, 4, 5]
    assert S.neighbour_counts(x2, 4.0, 0.7).tolist() == [
        3, 1, 2, 0, 1, 1, 1, 4, 4, 5, 0, 3, 2, 2, 5, 1, 3, 0, 6, 3, 3, 4, 0, 2, 0]
    assert S.sonine_a2(v1) == pytest.approx(-0.2808741355147998, rel=1e-12)
    assert S.sonine_a2(v2) == pytest.approx(-0.11175602821782182, rel=1e-12)


def test_observers_as_before_the_split():
    """Four 2D frames of 25 particles (L = 4) from numpy default_rng(21)."""
    rng = np.random.default_rng(21)
    frames = [(rng.uniform(0, 4.0, (25, 2)), rng.standard_normal((25, 2))) for _ in range(4)]
    C = S.CorrelationIntegral(4.0, R, n_blocks=2)
    H = S.Entropy(4.0, 6, 25)
    f = S.DensityPdf(4.0, 6, 25, 4, n_blocks=2)
    T = S.BoxTemperature(4.0, 6, 4, n_blocks=2)
    P = S.VelocityPdfAtDensity(4.0, 0.7, [1, 2], 5, 3.0, 4, n_blocks=2)
    for x, v in frames:
        for observer in (C, H, f, T, P):
            observer.observe(SimpleNamespace(x=x, v=v, N=25, t=0.0), None)
    c = C.result()
    np.testing.assert_allclose(c["C"], [0.0008333333333333334, 0.0033333333333333335,
                                        0.010833333333333334, 0.04583333333333334,
                                        0.19249999999999998, 0.7941666666666667], rtol=1e-12)
    assert (c["d2"], c["d2_stderr"]) == pytest.approx((1.8306201670664581, 0.2545113689687226),
                                                       rel=1e-12)
    h = H.result()
    assert (h["value"], h["stderr"]) == pytest.approx((0.9327165623275616, 0.03174675878793186),
                                                      rel=1e-12)
    np.testing.assert_allclose(f.result()["f"], np.array([1, 2, 4, 2, 5, 4, 2, 2, 0, 2, 0]) / 24,
                               rtol=1e-12)
    t = T.result()
    assert t["m"].tolist() == [1, 2, 3, 4, 5, 6, 7, 9]
    np.testing.assert_allclose(t["T"], [0.0, 0.3771006719135778, 0.5542776659699923,
                                        0.6286980732213007, 0.6768838020954141, 0.6792937714850307,
                                        0.3821994470551415, 0.5786699954209584], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(t["T_zero"], [0.16695128796006467, 1.1973613362091515,
                                             0.6902665907712262, 0.7811075186987229,
                                             0.7300626189249939, 0.7438222803411638,
                                             0.4361777917387939, 0.7491257307595776], rtol=1e-12)
    p = P.result()
    assert (p["samples_m1"], p["samples_m2"]) == (34, 66)
    assert (p["T_m1"], p["a2_m1"]) == pytest.approx((0.7785527695020169, -0.20658906546372746), rel=1e-12)
    np.testing.assert_allclose(p["pdf_m2"], [0.046646742315368805, 0.2487826256819669,
                                             0.450918509048565, 0.2176847974717211,
                                             0.046646742315368805], rtol=1e-12)
