"""The boxes scene: the keys as written, the three methods agreeing, clear errors,
reproducibility, and the section IV paper checks (quick size)."""
import numpy as np
import pytest

from granukin import scenes
from granukin.scenes.spec import SceneError

TOML = """
model = "boxes"
seed = 9
[params]
N = 300
M = 100
rates = "biased"
method = "{method}"
hops = 2000000
average = "{average}"
[observe]
density_pdf = true
P0 = true
alpha = true
"""


def test_three_methods_agree():
    """exact and master to round-off; Gillespie (seed 9, 2e6 hops, finite M = 100) within
    4 standard errors of the mean-field alpha plus its O(1/M) finite-size shift, 0.01."""
    out = {(m, a): scenes.run(TOML.format(method=m, average=a))["observables"]
           for m in ("exact", "master", "gillespie") for a in ("hop", "time")}
    ex = out["exact", "hop"]
    assert ex["P0"]["stderr"] == 0.0 and ex["alpha"]["stderr"] == 0.0
    assert abs(ex["alpha"]["value"] - 0.1303149788923) < 1e-10
    for a in ("hop", "time"):
        ms = out["master", a]
        assert abs(ms["P0"]["value"] - ex["P0"]["value"]) < 1e-12
        n = ms["density_pdf"]["P"].size
        assert np.abs(ms["density_pdf"]["P"] - ex["density_pdf"]["P"][:n]).max() < 1e-12
        g = out["gillespie", a]
        assert g["density_pdf"]["stderr"][0] > 0
        assert abs(g["alpha"]["value"] - ex["alpha"]["value"]) < 4 * g["alpha"]["stderr"] + 0.01
    assert set(ex) == {"density_pdf", "P0", "alpha"}
    assert set(ex["density_pdf"]) >= {"m", "P", "stderr", "plot"}


def test_only_asked_observables_and_user_rates():
    res = scenes.run({"model": "boxes", "params": {"N": 40, "M": 10, "method": "exact",
                      "rates": {"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))", "W_out": "m/N"}},
                      "observe": {"P0": True}})
    ref = scenes.run({"model": "boxes", "params": {"N": 40, "M": 10, "method": "exact"},
                      "observe": {"P0": True}})
    assert set(res["observables"]) == {"P0"}
    assert abs(res["observables"]["P0"]["value"] - ref["observables"]["P0"]["value"]) < 1e-14


def test_finite_law_and_power_keys():
    for rates, law in (("unbiased", "finite"), ("power", "finite"), ("power", "mean_field")):
        obs = scenes.run({"model": "boxes", "params": {"N": 8, "M": 4, "rates": rates, "beta": 0.5,
                          "method": "exact", "law": law, "average": "time"},
                          "observe": {"density_pdf": {"m_max": 8}}})["observables"]
        assert abs(obs["density_pdf"]["P"].sum() - 1) < 1e-12 and obs["density_pdf"]["m"][-1] == 8


def test_same_seed_same_result():
    text = TOML.format(method="gillespie", average="hop").replace("2000000", "100000")
    a = scenes.run(text)["observables"]
    b = scenes.run(text)["observables"]
    assert np.array_equal(a["density_pdf"]["P"], b["density_pdf"]["P"])
    assert a["alpha"] == b["alpha"]


@pytest.mark.parametrize("change, words", [
    ({"rates": "flat"}, "params.rates = 'flat'"),
    ({"rates": {"W_in": "3/M", "W_out": "m/N"}}, "landing normalisation"),
    ({"method": "monte_carlo"}, "params.method"),
    ({"average": "ensemble"}, "params.average"),
    ({"N": 0}, "params.N = 0"),
    ({"hops": 10}, "params.hops = 10"),
    ({"method": "master", "M": 1}, "params.M = 1"),
    ({"method": "gillespie", "rates": {"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))",
                                       "W_out": "m/N + P0*m**2/N**2"}}, "separable"),
    ({"method": "gillespie", "rates": "power", "beta": 1.5, "sampler": "slots"},
     "sampler = 'slots' needs W_out and W_in of the form"),
    ({"method": "gillespie", "sampler": "alias"}, "params.sampler"),
])
def test_bad_scenes_are_refused_before_work(change, words):
    with pytest.raises(SceneError, match=words):
        scenes.scene.load({"model": "boxes", "params": {"N": 30, "M": 10, **change}, "observe": {"P0": True}})
    with pytest.raises(SceneError, match="takes no"):
        scenes.scene.load({"model": "boxes", "time": {"duration": 1.0}, "observe": {"P0": True}})


#: the quick sizes' verdicts: "not judged" where a claim needs the full size to be decided, or
#: where there is no claim (sec4_coarse_particles: the paper gives no number, its rows are findings)
QUICK_VERDICTS = {"sec4_unbiased": "passed", "sec4_biased": "passed", "sec4_coarse_poisson": "passed",
                  "sec4_power": "passed", "sec4_local_equilibrium": "passed",
                  "sec4_coarse_particles": "not judged", "sec4_fit_ring": "passed"}


def test_paper_checks_quick_verdicts(tmp_path):
    from granukin import paper_checks
    for name, verdict in QUICK_VERDICTS.items():
        check = paper_checks.run(name, "quick", tmp_path)
        assert check.verdict == verdict, check.table()
        assert check.figure.exists()
        assert all(r.agrees is not None for r in check.rows if r.claim) or verdict == "not judged"
