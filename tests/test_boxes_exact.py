"""Exact stationary laws: detailed balance, normalisation, mean, closed forms, finite system."""
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import comb

from granukin import boxes
from granukin.boxes import master, mean_field


def _balance(rates, N, M, beta=None):
    """Largest |a_m P_m - b_{m+1} P_{m+1}| of the mean-field law (detailed balance)."""
    law = boxes.stationary(rates, N, M, beta=beta)
    eq = master._equation(rates, N, M, beta, N)
    P0, mu, win, wout, S_in, S_out = eq._parts(law.P)
    a, b = M * win / S_in, M * wout / S_out
    return law, np.abs(a[:-1] * law.P[:-1] - b[1:] * law.P[1:]).max()


@pytest.mark.parametrize("rates, beta", [("unbiased", None), ("biased", None), ("power", 0.5), ("power", 1.95)])
def test_detailed_balance_normalisation_mean(rates, beta):
    law, err = _balance(rates, 300, 100, beta)
    assert err < 1e-15
    assert abs(law.P.sum() - 1) < 1e-13 and abs(law.mean - 3.0) < 1e-12
    assert law.P0 == law.P[0]


def test_unbiased_closed_form():
    """eq. (expo): P_m = (1 - e^-c) e^-c m, c = ln(1 + 1/lambda) (N large: no truncation)."""
    lam = 2.5
    law = boxes.stationary("unbiased", 2500, 1000)
    c = np.log(1 + 1 / lam)
    m = law.m[:200]
    assert np.allclose(law.P[:200], (1 - np.exp(-c)) * np.exp(-c * m), rtol=1e-10, atol=0)


def test_biased_closed_form_and_implicit_equation():
    """eq. (expo2): P_m = A e^-alpha m/m, P0 = 1 - e^-alpha, A = lambda (e^alpha - 1)."""
    N, M = 30000, 10000
    lam = N / M
    law = boxes.stationary("biased", N, M)
    alpha = -np.log(1 - law.P0)
    A = lam * (np.exp(alpha) - 1)
    m = law.m[1:400]
    assert np.allclose(law.P[1:400], A * np.exp(-alpha * m) / m, rtol=1e-11, atol=0)
    assert abs(law.z - 1) < 1e-12
    implicit = 1 - np.exp(-alpha) - A * np.log(1 - np.exp(-alpha))
    assert abs(implicit - 1) < 1e-12
    assert abs(alpha - 0.130315) < 1e-6  # N = 300, M = 100 of the paper: lambda = 3


def test_power_form():
    law = boxes.stationary("power", 10000, 3200, beta=0.5)
    keep = law.P > 1e-12
    f = boxes.fit(law.m[keep], law.P[keep], "power")
    assert abs(f.beta - 0.5) < 1e-9 and abs(f.alpha + np.log((1 - law.P0) * law.z)) < 1e-9


@given(beta=st.floats(0.0, 2.5), N=st.integers(1, 500), M=st.integers(2, 200),
       rates=st.sampled_from(["unbiased", "biased", "power"]))
def test_laws_are_normalised_positive_with_mean_lambda(beta, N, M, rates):
    law = boxes.stationary(rates, N, M, beta=beta)
    assert np.all(law.P >= 0) and abs(law.P.sum() - 1) < 1e-12
    assert abs(law.mean - N / M) < 1e-10 * max(1.0, N / M)


def test_edge_cases_one_particle_and_one_box():
    for rates in ("unbiased", "biased", "power"):
        one = boxes.finite_law(rates, 1, 5, beta=0.5)
        assert np.allclose(one.P, [0.8, 0.2], atol=1e-14)
        assert np.allclose(boxes.stationary(rates, 1, 5, beta=0.5).P, [0.8, 0.2], atol=1e-14)
        box = boxes.stationary(rates, 7, 1, beta=0.5)
        assert box.P[7] == 1.0 and box.P[:7].sum() == 0.0
        assert boxes.finite_law(rates, 7, 1, beta=0.5).P[7] == 1.0


@pytest.mark.parametrize("average", ["time", "hop"])
def test_enumeration_agrees_with_product_measure(average):
    """Two independent exact routes to the finite law, for state-independent rates."""
    for rates in ("unbiased", {"W_in": "1/M", "W_out": "Piecewise((0, Eq(m, 0)), (1/M, True))"}):
        a = boxes.finite_law(rates, 9, 4, average)
        b = boxes.product_law(rates, 9, 4, average)
        assert np.abs(a.P - b.P).max() < 1e-13
    user = boxes.RateModel("sqrt", lambda m, P0, N, M: 1 / M + 0 * m, lambda m, P0, N, M: np.sqrt(m) / M)
    a = boxes.finite_law(user, 9, 4, average)
    b = boxes.product_law(user, 9, 4, average)
    assert np.abs(a.P - b.P).max() < 1e-13


@pytest.mark.parametrize("average", ["time", "hop"])
def test_enumeration_resolves_every_bin_however_small(average):
    """W_in = 1/M, W_out = m^12 at N = 30, M = 3: f spans 150 decades and Lambda 17. The
    enumeration (GTH, no subtraction) agrees with the product measure in every bin to rtol
    1e-12; a linear solve gives the small bins only to ~1e-16 absolute."""
    rates = {"W_in": "1/M", "W_out": "m**12"}
    a = boxes.finite_law(rates, 30, 3, average).P
    b = boxes.product_law(rates, 30, 3, average).P
    assert b.min() < 1e-140 and np.all(b > 0)
    assert np.allclose(a, b, rtol=1e-12, atol=0)


def test_unbiased_finite_law_is_uniform_over_compositions():
    N, M = 40, 7
    m = np.arange(N + 1)
    ref = comb(N - m + M - 2, M - 2) / comb(N + M - 1, M - 1)
    assert np.abs(boxes.product_law("unbiased", N, M).P - ref).max() < 1e-14


def test_finite_law_tends_to_mean_field_as_M_grows():
    tv = [0.5 * np.abs(boxes.product_law("unbiased", 3 * M, M).P - boxes.stationary("unbiased", 3 * M, M).P).sum()
          for M in (100, 1000)]
    assert 8 < tv[0] / tv[1] < 12  # O(1/M)


def test_product_law_refuses_state_dependent_rates():
    with pytest.raises(boxes.RateError, match="product measure does not apply"):
        boxes.product_law("biased", 10, 4)


def test_large_system_law():
    law = boxes.stationary("biased", 10 ** 6, 10 ** 5)
    assert abs(law.mean - 10) < 1e-9 and abs(law.P.sum() - 1) < 1e-12


def test_enumeration_refuses_a_huge_chain_before_work():
    with pytest.raises(ValueError, match="states exceed max_states"):
        boxes.finite_law("biased", 200, 100)


# --- the fast solve (issue 23) against the hybr solve it replaced -------------------------
NONSEP = {"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))", "W_out": "m/N + P0*m**2/N**2"}
# (rates, beta, N, M, P0, z, mu, m2, P_1, P_m2) of boxes.stationary at 0fd348d (scipy's hybr on
# logit P0, log mu; the law tilted to the mean at each evaluation), m2 = min(N, 5 lambda)
OLD = [
    ("unbiased", None, 2, 2,
     0.3333333333333333, 1.0, 1.0, 2, 0.3333333333333333, 0.3333333333333333),
    ("unbiased", None, 7, 3,
     0.24727324450372218, 0.7903887237079048, 1.0, 7, 0.19544198413040967, 0.047649931080678325),
    ("unbiased", None, 300, 100,
     0.24999999999999994, 0.75, 1.0, 15, 0.18749999999999997, 0.0033408652525395155),
    ("unbiased", None, 1000, 10,
     0.00989680442852712, 0.9901036652967159, 1.0, 500, 0.009798862339409471, 6.852185474458376e-05),
    ("unbiased", None, 10000, 1000,
     0.09090909090909041, 0.9090909090909096, 1.0, 50, 0.08264462809917315, 0.0007744137526818936),
    ("unbiased", None, 10000, 30,
     0.0029910269192338352, 0.9970089730807664, 1.0, 1667, 0.0029820806772022546, 2.0284531273829923e-05),
    ("unbiased", None, 100000, 10000,
     0.09090909090909041, 0.9090909090909096, 1.0, 50, 0.08264462809917315, 0.0007744137526818936),
    ("unbiased", None, 100000, 1000,
     0.009900990099009898, 0.9900990099009901, 1.0, 500, 0.009802960494069207, 6.838986318108412e-05),
    ("biased", None, 2, 2,
     0.2733011742417982, 1.6589670819169937, 1.0, 2, 0.45339765151640377, 0.273301174241798),
    ("biased", None, 7, 3,
     0.12801021478555633, 1.1389919221525435, 1.0, 7, 0.34020606805210846, 0.046648347612920235),
    ("biased", None, 300, 100,
     0.12218110705154199, 0.9999999999999992, 1.0, 15, 0.36654332115462585, 0.003941876232397593),
    ("biased", None, 1000, 10,
     0.0014649847074564599, 1.0006445056331346, 1.0, 500, 0.14659288983528718, 0.00019456140499093228),
    ("biased", None, 10000, 1000,
     0.025991729202411586, 0.9999999999999999, 1.0, 50, 0.2599172920241157, 0.0014303251003376213),
    ("biased", None, 10000, 30,
     0.00037966368639821125, 1.000009350625345, 1.0, 1667, 0.12655574549703308, 4.0959982269924475e-05),
    ("biased", None, 100000, 10000,
     0.025991729202411513, 0.9999999999999999, 1.0, 50, 0.2599172920241154, 0.0014303251003376222),
    ("biased", None, 100000, 1000,
     0.001539313249822969, 1.0, 1.0, 500, 0.15393132498229697, 0.00014272855880187598),
    ("power", 0.0, 2, 2,
     0.33333333333332743, 1.5000000000001084, 0.75000000000004, 2, 0.33333333333333376, 0.3333333333333388),
    ("power", 0.0, 7, 3,
     0.24727324450372223, 1.0500340501206111, 0.44283444277673367, 7, 0.1954419841304097, 0.04764993108067832),
    ("power", 0.0, 300, 100,
     0.24999999999999967, 0.99999999999999, 0.013333333333333187, 15, 0.18750000000000008, 0.003340865252539515),
    ("power", 0.0, 1000, 10,
     0.009896804428527086, 1.0000004744204898, 0.1009995730215591, 500, 0.009798862339409442, 6.852185474458188e-05),
    ("power", 0.0, 10000, 1000,
     0.0909090909090901, 0.9999999999999999, 0.0010999999999999996, 50, 0.08264462809917289, 0.0007744137526819033),
    ("power", 0.0, 10000, 30,
     0.0029910269192338352, 1.0000000000000004, 0.03343333333333305, 1667, 0.0029820806772022546, 2.0284531273829906e-05),
    ("power", 0.0, 100000, 10000,
     0.0909090909090908, 1.0000000000000007, 0.00010999999999999996, 50, 0.0826446280991736, 0.0007744137526818749),
    ("power", 0.0, 100000, 1000,
     0.0099009900990099, 1.0000000000000007, 0.0010100000000000007, 500, 0.009802960494069207, 6.8389863181084e-05),
    ("power", 0.5, 2, 2,
     0.30374862486069343, 1.5718841983421548, 0.6082220613075493, 2, 0.39250275027861503, 0.30374862486069143),
    ("power", 0.5, 7, 3,
     0.18732755394100242, 1.0829802311407473, 0.2554573402860884, 7, 0.2647174376732332, 0.04649967475405331),
    ("power", 0.5, 300, 100,
     0.18820096189610763, 0.9999999999999983, 0.007036928986498712, 15, 0.2674475787054213, 0.0037279707342226897),
    ("power", 0.5, 1000, 10,
     0.005228877950409824, 1.0000284407918065, 0.012183024889523013, 500, 0.042920594115635265, 0.0001423002343610507),
    ("power", 0.5, 10000, 1000,
     0.05690234941305045, 1.0, 0.0003758350954078166, 50, 0.15140243715480062, 0.0012131775045757971),
    ("power", 0.5, 10000, 30,
     0.0015466216408124632, 1.0000000002932874, 0.002254314792612962, 1667, 0.02286905754147712, 4.2499140214539836e-05),
    ("power", 0.5, 100000, 10000,
     0.056902349413051875, 0.999999999999999, 3.7583509540781946e-05, 50, 0.1514024371548033, 0.0012131775045756967),
    ("power", 0.5, 100000, 1000,
     0.005275965374679849, 1.0, 0.00012216024831297485, 500, 0.04318888875506224, 0.00013787647912955902),
    ("power", 1.0, 2, 2,
     0.27330117424179806, 1.6589670819169942, 0.5, 2, 0.45339765151640377, 0.27330117424179806),
    ("power", 1.0, 7, 3,
     0.1280102147855567, 1.138991922152543, 0.1428571428571431, 7, 0.34020606805210873, 0.04664834761292007),
    ("power", 1.0, 300, 100,
     0.12218110705154155, 1.0000000000000002, 0.0033333333333333335, 15, 0.36654332115462485, 0.003941876232397656),
    ("power", 1.0, 1000, 10,
     0.0014649847074564618, 1.0006445056331346, 0.0010000000000000002, 500, 0.14659288983528737, 0.00019456140499093269),
    ("power", 1.0, 10000, 1000,
     0.025991729202411596, 1.0, 0.0001, 50, 0.2599172920241158, 0.0014303251003376194),
    ("power", 1.0, 10000, 30,
     0.0003796636863982112, 1.000009350625345, 0.0001, 1667, 0.12655574549703308, 4.095998226992477e-05),
    ("power", 1.0, 100000, 10000,
     0.025991729202411544, 1.0, 9.999999999999997e-06, 50, 0.25991729202411573, 0.0014303251003376213),
    ("power", 1.0, 100000, 1000,
     0.0015393132498229664, 1.0, 1.0000000000000003e-05, 500, 0.15393132498229672, 0.00014272855880187826),
    ("power", 1.5, 2, 2,
     0.24282245598592206, 1.763490300175141, 0.41626403214702623, 2, 0.5143550880281572, 0.24282245598592073),
    ("power", 1.5, 7, 3,
     0.07612219402507356, 1.231777607421871, 0.07554261877132788, 7, 0.41374266850055763, 0.04852485938517766),
    ("power", 1.5, 300, 100,
     0.057343971515720085, 1.0000000011600128, 0.0011853440934725403, 15, 0.483774896234958, 0.003642939315750743),
    ("power", 1.5, 1000, 10,
     0.0001371905606452038, 1.0033282279412443, 4.1066296049348755e-05, 500, 0.33518280279528917, 0.00014694884472197313),
    ("power", 1.5, 10000, 1000,
     0.004901113660417504, 1.0, 1.1735642863336275e-05, 50, 0.41762634714534874, 0.0009284930406036887),
    ("power", 1.5, 10000, 30,
     1.441890554028468e-05, 1.0003263970738316, 1.3108813387504162e-06, 1667, 0.3667662714768173, 9.060963566904734e-06),
    ("power", 1.5, 100000, 10000,
     0.004901113660417515, 1.0, 1.1735642863336286e-06, 50, 0.417626347145349, 0.0009284930406036851),
    ("power", 1.5, 100000, 1000,
     4.66033541379692e-05, 1.000000461815657, 1.206373832351775e-07, 500, 0.38630957013777883, 3.37660886646941e-05),
    ("power", 1.95, 2, 2,
     0.21602101038121713, 1.8744931399287215, 0.3564787509312252, 2, 0.567957979237569, 0.21602101038121396),
    ("power", 1.95, 7, 3,
     0.04131445734881505, 1.3601156452672873, 0.03977839930665335, 7, 0.47087900967441765, 0.05205713222856279),
    ("power", 1.95, 300, 100,
     0.01162849096426307, 1.0003915253937572, 0.0001933265244583565, 15, 0.6017303547125251, 0.0026138885829834818),
    ("power", 1.95, 1000, 10,
     8.973764101256463e-06, 1.0066291729596415, 1.7832312663241466e-06, 500, 0.5065665293208639, 7.440240291455423e-05),
    ("power", 1.95, 10000, 1000,
     3.571544302615836e-05, 1.0002154169841708, 6.060688919428857e-08, 50, 0.5894236977691621, 0.0002892408991621378),
    ("power", 1.95, 10000, 30,
     3.2006732013807876e-07, 1.0007804567794387, 1.8926864883152296e-08, 1667, 0.5641313213175752, 1.0785529228402866e-06),
    ("power", 1.95, 100000, 10000,
     8.025872393326724e-06, 1.000012273921737, 1.359990777716837e-09, 50, 0.5901489211368335, 0.00028711805748565745),
    ("power", 1.95, 100000, 1000,
     1.4201334698973174e-07, 1.0000607251758606, 2.410409477055368e-10, 500, 0.5892026733511716, 3.3143773799450658e-06),
    ("power", 3.0, 2, 2,
     0.15854959649639194, 2.207338707820888, 0.25623974804596805, 2, 0.6829008070072832, 0.15854959649632483),
    ("power", 3.0, 7, 3,
     0.006114943142939613, 1.8678228929853493, 0.006803437775319686, 7, 0.5596009531690863, 0.06677523970454222),
    ("power", 3.0, 300, 100,
     7.991510456738797e-06, 1.0274229363980893, 1.0043281428172592e-07, 15, 0.8175277371683259, 0.0003537282328834686),
    ("power", 3.0, 1000, 10,
     8.693208478254652e-09, 1.0144093783577794, 1.1965749357889102e-09, 500, 0.7369761763016373, 7.429440883257256e-06),
    ("power", 3.0, 10000, 1000,
     1.142325061962919e-09, 1.0014029460764442, 1.3771015735733402e-12, 50, 0.8306777832359376, 7.117982731612946e-06),
    ("power", 3.0, 10000, 30,
     2.736814534806861e-11, 1.0018017029786295, 1.1399793257440493e-12, 1667, 0.8016944985432615, 3.472350879704137e-09),
    ("power", 3.0, 100000, 10000,
     1.1092483523603054e-11, 1.0001651744495248, 1.333805992924778e-15, 50, 0.8317788177076054, 6.708300922577073e-06),
    ("power", 3.0, 100000, 1000,
     9.4830137691511e-13, 1.0001912374664363, 1.1414135101673696e-15, 500, 0.8309720528266518, 7.31334526738644e-09),
    ("nonsep", None, 2, 2,
     0.26693115428325187, 1.9793531739179366, 1.0, 2, 0.46613769143349626, 0.2669311542832518),
    ("nonsep", None, 7, 3,
     0.12260899492990034, 1.205421974461801, 1.0, 7, 0.33891996908056055, 0.04308251918714826),
    ("nonsep", None, 300, 100,
     0.12144934738004425, 1.0032600831327354, 1.0, 15, 0.3653879266293268, 0.00396560577304281),
    ("nonsep", None, 1000, 10,
     0.0014399335172128192, 1.0010991986661506, 1.0, 500, 0.14415142145296522, 0.0002029295358363165),
    ("nonsep", None, 10000, 1000,
     0.02597515150109973, 1.0000996305752856, 1.0, 50, 0.2597767194299049, 0.0014329959485856003),
    ("nonsep", None, 10000, 30,
     0.0003747941358240422, 1.0000870180708255, 1.0, 1667, 0.12494224521280403, 4.404280643239574e-05),
    ("nonsep", None, 100000, 10000,
     0.02599006275494095, 1.0000099962580538, 1.0, 50, 0.2599031580341573, 0.0014305942511083135),
    ("nonsep", None, 100000, 1000,
     0.0015384150072767092, 1.0000099367144313, 1.0, 500, 0.15384302703998703, 0.00014314402880488057),
]


@pytest.mark.parametrize("rates, beta, N, M, P0, z, mu, m2, P1, Pm2", OLD)
def test_agrees_with_the_old_solve(rates, beta, N, M, P0, z, mu, m2, P1, Pm2):
    """P0, z, mu and two bins as the old solve gave them (its own precision: ~1e-13)."""
    law = boxes.stationary(NONSEP if rates == "nonsep" else rates, N, M, beta=beta)
    new = [law.P0, law.z, law.mu, law.P[1], law.P[m2]]
    assert np.allclose(new, [P0, z, mu, P1, Pm2], rtol=1e-12, atol=0), np.array(new) / [P0, z, mu, P1, Pm2] - 1


@pytest.mark.parametrize("rates, beta, M, P0, z, mu", [
    ("biased", None, 1000, 0.00010964608494828713, 0.9999999999999999, 1.0),
    ("power", 1.5, 1000, 6.794709014046604e-07, 1.0000014082823698, 1.7748065996277918e-09),
    ("power", 1.95, 10000, 1.651624515565907e-08, 1.0000058938475698, 2.79906540374038e-12)])
def test_agrees_with_the_old_solve_at_a_million_particles(rates, beta, M, P0, z, mu):
    """N = 10^6, the support reaching m = N (old: 1.7, 3.9 and 22.8 s; benchmarks/boxes.md)."""
    law = boxes.stationary(rates, 10 ** 6, M, beta=beta)
    assert np.allclose([law.P0, law.z, law.mu], [P0, z, mu], rtol=1e-12, atol=0)


@pytest.mark.parametrize("rates, beta", [("unbiased", None), ("biased", None), ("power", 0.0),
                                         ("power", 0.5), ("power", 1.95), ("power", 3.0)])
@pytest.mark.parametrize("N, M", [(300, 100), (10 ** 5, 10 ** 3), (10 ** 5, 10 ** 4), (10 ** 5, 10)])
def test_normalised_with_mean_lambda_and_self_consistent_to_round_off(rates, beta, N, M):
    """Sums exact (fsum) of the law as returned: 1, lambda and M mu sum P_m m^beta = 1."""
    law = boxes.stationary(rates, N, M, beta=beta)
    lam = N / M
    assert abs(math.fsum(law.P) - 1) < 1e-15
    assert abs(math.fsum(law.m * law.P) / lam - 1) < 1e-14
    assert law.P0 == law.P[0] and np.all(law.P >= 0)
    model = boxes.make(rates, beta)
    if model.mu_beta is not None:
        assert abs(M * law.mu * math.fsum(law.P * model.mu_weights(N)) - 1) < 1e-13


def test_lambda_beyond_the_first_window():
    """lambda = 10^4 (the old solve refused it: its first window held 4096 boxes' worth):
    eq. (expo), z = lambda / (1 + lambda), P0 = 1 / (1 + lambda)."""
    law = boxes.stationary("unbiased", 10 ** 6, 100)
    assert abs(law.z / (1e4 / (1 + 1e4)) - 1) < 1e-14 and abs(law.P0 * (1 + 1e4) - 1) < 1e-12
    power = boxes.stationary("power", 10 ** 6, 100, beta=0.5)
    assert abs(math.fsum(power.m * power.P) / 1e4 - 1) < 1e-14


def test_separable_rates_take_the_fast_solve_and_others_hybr(monkeypatch):
    """The Newton of mean_field._separable for the built-in models; a W_out that is not g(P0) h(m)
    fails its check at the solution (TOL) and goes to scipy's hybr."""
    calls = []
    hybr = mean_field._hybr
    monkeypatch.setattr(mean_field, "_hybr", lambda *a: calls.append(a) or hybr(*a))
    for rates, beta in (("biased", None), ("power", 0.5), ("power", 1.95)):
        boxes.stationary(rates, 10 ** 4, 100, beta=beta)
    assert not calls
    model = boxes.make(NONSEP).bind(1000, 100)
    fast = mean_field._separable(model, 1000, 100, False)
    assert fast is not None  # a law is found, but not the rates' own:
    P, _ = mean_field._law(model, 1000, 100, fast[0], 1.0, fast[2])
    assert abs(mean_field._residual(P, fast[0], 1.0, 100, None)[0]) > 1e-6
    boxes.stationary(NONSEP, 1000, 100)
    assert len(calls) == 1


@pytest.mark.parametrize("rates, beta, N, M", [("biased", None, 3000, 100), ("power", 1.5, 20000, 100),
                                               ("power", 0.5, 10 ** 5, 1000)])
def test_the_separable_solve_keeps_the_law_of_the_rates(rates, beta, N, M):
    """For rates g(P0, mu) h(m) (sympy's form) the solve keeps its own law, built from the
    rates at its first state; the law of the rates at the solved state is the same to
    round-off (~1e-14 of the largest term; the tail ~1e-13 relative)."""
    law = boxes.stationary(rates, N, M, beta=beta)
    P, s = mean_field._law(boxes.make(rates, beta).bind(N, M), N, M, law.P0, law.mu)
    assert np.abs(P - law.P).max() < 1e-13 * P.max() and abs(s - np.log(law.z)) < 1e-13


@pytest.mark.parametrize("rates, beta", [("biased", None), ("power", 0.0), ("power", 1.5), ("power", 1.95),
                                         ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))",
                                           "W_out": "m/N"}, None)])
def test_the_end_steps_in_sympy_are_the_rates(rates, beta):
    """The separable solve's (P0, mu) Newton takes the steps at k = 0, 1 and their
    derivatives from one sympy function: the rates' own values and derivatives to round-off."""
    N, M = 1000, 30
    model = boxes.make(rates, beta).bind(N, M)
    fun, k = mean_field._end_steps(model), np.array([0.0, 1.0])
    for P0, mu in [(0.1, 1e-3), (0.5, 0.02), (0.93, 7.0)]:
        v = np.array(fun(P0, mu, N, M), dtype=float)
        win, wout = model.w_in(k, P0, mu, N, M), model.w_out(k + 1, P0, mu, N, M)
        din, dout = model.d_in(k, P0, mu, N, M), model.d_out(k + 1, P0, mu, N, M)
        want = np.r_[np.log(win / wout), din[0] / win - dout[0] / wout, din[1] / win - dout[1] / wout]
        assert np.allclose(v, want, rtol=1e-14, atol=1e-15 * np.abs(want).max())
