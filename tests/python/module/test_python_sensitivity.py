"""combine: sobol and torsim.sensitivity: the Sobol points are scipy's (and
stay a net when scrambled), the expansion is Saltelli's A/B/AB_i scheme with
N (d + 2) runs, and the estimators give the Ishigami function's known indices
within their bootstrap intervals; a real study records the structure."""
import time

import numpy as np
import pytest
from scipy.stats import qmc

import torsim
from conftest import PAPER

ISHIGAMI_KEYS = ["scenario.object_position.0", "contact.friction.mu", "t_end"]  # stand-ins: nothing runs


def sobol_spec(n, axes, seed=3):
    return {"base": PAPER, "combine": "sobol", "samples": n, "seed": seed, "axes": axes}


def test_the_sobol_points_are_scipys_unscrambled_in_all_21_dimensions():
    u = torsim._torsim.sobol_points(21, 4096, False, 0)
    assert np.array_equal(u, qmc.Sobol(21, scramble=False).random(4096))


def test_scrambled_points_stay_a_net_and_follow_the_seed():
    u = torsim._torsim.sobol_points(6, 4096, True, 7)
    for k in range(1, 13):  # every dyadic interval of width 2^-k holds 4096 / 2^k points
        for j in range(6):
            counts = np.bincount((u[:, j] * 2**k).astype(int), minlength=2**k)
            assert (counts == 4096 // 2**k).all(), (k, j)
    # and pairs: the scramble maps each dyadic box to another of the same
    # level, so the boxes' counts are the unscrambled net's, permuted (its
    # quality, the t-value of every 2-D projection, is kept)
    plain = torsim._torsim.sobol_points(6, 4096, False, 0)

    def box_counts(p, a, b, ka, kb):
        boxes = (p[:, a] * 2**ka).astype(int) * 2**kb + (p[:, b] * 2**kb).astype(int)
        return np.sort(np.bincount(boxes, minlength=2 ** (ka + kb)))

    for a in range(6):
        for b in range(a + 1, 6):
            for ka, kb in ((6, 6), (4, 8), (8, 4)):
                assert np.array_equal(box_counts(u, a, b, ka, kb), box_counts(plain, a, b, ka, kb))
    assert np.array_equal(u, torsim._torsim.sobol_points(6, 4096, True, 7))
    assert not np.array_equal(u, torsim._torsim.sobol_points(6, 4096, True, 8))
    assert not np.array_equal(u, torsim._torsim.sobol_points(6, 4096, False, 7))


def test_the_expansion_is_saltellis_scheme_with_n_times_d_plus_2_runs():
    axes = [{"key": "contact.torsion.params.k_omega", "range": [10, 1000], "log": True},
            {"key": "contact.friction.mu", "range": [0.3, 2]},
            {"key": "scenario.approach_angle.0", "range": [-0.3, 0.3]}]
    ex = torsim.expand_study(sobol_spec(64, axes))
    d, n = 3, 64
    assert ex.sizes["run"] == n * (d + 2)
    m, j = ex.sobol_matrix.values, ex.sobol_row.values
    assert (np.bincount(m) == n).all() and (np.bincount(j) == d + 2).all()
    keys = [a["key"] for a in axes]
    x = np.stack([ex[k].values for k in keys], axis=1)
    for row in range(n):
        at = {int(mm): x[(j == row) & (m == mm)][0] for mm in range(d + 2)}
        A, B = at[0], at[1]
        for i in range(d):
            want = A.copy()
            want[i] = B[i]
            assert np.array_equal(at[2 + i], want), (row, i)
    lo, hi = x.min(axis=0), x.max(axis=0)
    assert lo[0] >= 10 and hi[0] <= 1000 and lo[1] >= 0.3 and hi[1] <= 2
    # log axis: uniform in log10
    assert abs(np.mean(np.log10(x[m == 0, 0])) - 2.0) < 0.05


@pytest.mark.parametrize("bad, words", [
    ({"axes": [{"key": "t_end", "values": [1, 2]}]}, "combine: sobol takes axes with a range"),
    ({"samples": 1}, "combine: sobol needs samples ≥ 2"),
    ({"axes": [{"key": k, "range": [0.1, 1]} for k in
               ["t_end", "output.dt", "contact.friction.mu", "hand.fingertip_radius",
                "scenario.object_position.0", "scenario.object_position.1",
                "scenario.object_position.2", "hand.link_lengths.0", "hand.link_lengths.1",
                "hand.link_lengths.2", "task.grasp_force"]]}, "combine: sobol takes at most 10 axes"),
])
def test_bad_sobol_specs_are_errors(bad, words):
    spec = sobol_spec(8, [{"key": "t_end", "range": [0.1, 0.2]}])
    spec.update(bad)
    with pytest.raises(torsim.ConfigError, match=words):
        torsim.expand_study(spec)


def test_the_ishigami_indices_are_within_their_bootstrap_intervals_at_n_4096():
    # Ishigami (a = 7, b = 0.1) on [-pi, pi]^3: S1 = 0.314, 0.442, 0; ST = 0.558, 0.442, 0.244
    a, b = 7.0, 0.1
    v = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * np.pi**8 * (1 / 18 - 1 / 50)
    s1 = np.array([v1, v2, 0]) / v
    st = np.array([v1 + v13, v2, v13]) / v
    ex = torsim.expand_study(sobol_spec(4096, [{"key": k, "range": [-np.pi, np.pi]} for k in ISHIGAMI_KEYS]))
    assert ex.sizes["run"] == 4096 * 5
    x1, x2, x3 = (ex[k].values for k in ISHIGAMI_KEYS)
    ex["ishigami"] = ("run", np.sin(x1) + a * np.sin(x2) ** 2 + b * x3**4 * np.sin(x1))
    r = torsim.sensitivity(ex, "ishigami", bootstrap=1000)
    for i in range(3):
        assert r.S1_low.values[i] <= s1[i] <= r.S1_high.values[i], (i, r.S1.values, s1)
        assert r.ST_low.values[i] <= st[i] <= r.ST_high.values[i], (i, r.ST.values, st)
        assert r.S1_high.values[i] - r.S1_low.values[i] < 0.12
    assert r.attrs["rows"] == 4096 and r.attrs["rows_dropped"] == 0
    np.testing.assert_allclose(s1, [0.314, 0.442, 0], atol=5e-4)
    np.testing.assert_allclose(st, [0.558, 0.442, 0.244], atol=5e-4)


def test_a_1000_row_analysis_takes_under_a_second():
    ex = torsim.expand_study(sobol_spec(1024, [{"key": k, "range": [0, 1]} for k in ISHIGAMI_KEYS]))
    x = np.stack([ex[k].values for k in ISHIGAMI_KEYS])
    ex["f"] = ("run", x[0] + 2 * x[1] ** 2 + x[0] * x[2])
    t0 = time.perf_counter()
    torsim.sensitivity(ex, "f", bootstrap=1000)
    assert time.perf_counter() - t0 < 1.0


def test_a_sobol_study_records_its_structure_and_is_analysed(tmp_path):
    spec = sobol_spec(8, [{"key": "contact.torsion.params.k_omega", "range": [10, 1000], "log": True},
                          {"key": "contact.friction.mu", "range": [0.5, 2]}])
    spec["set"] = {"t_end": 0.4, "output.series": False}
    ds = torsim.study(spec, jobs=2, output=tmp_path / "s.h5")
    assert ds.sizes["run"] == 8 * 4
    assert ds.sobol_matrix.dtype.kind in "fi" and set(ds.sobol_matrix.values.astype(int)) == {0, 1, 2, 3}
    ex = torsim.expand_study(spec)
    assert np.array_equal(ds["contact.friction.mu"].values, ex["contact.friction.mu"].values)
    assert np.array_equal(ds.sobol_row.values.astype(int), ex.sobol_row.values)
    r = torsim.sensitivity(ds, lambda d: d["contact.torsion.params.k_omega"] * 2 + d["contact.friction.mu"],
                           bootstrap=50)
    assert list(r.key.values) == ["contact.torsion.params.k_omega", "contact.friction.mu"]
    assert r.ST.values[0] > 0.9 and r.ST.values[1] < 0.05  # k_omega's range dwarfs mu's
    with pytest.raises(ValueError, match="combine: sobol"):
        torsim.sensitivity(torsim.study({"base": PAPER, "set": {"t_end": 0.01, "output.series": False},
                                         "axes": [{"key": "t_end", "values": [0.01, 0.02]}]}),
                           "max_audit_residual")
