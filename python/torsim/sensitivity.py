"""Global sensitivity from a `combine: sobol` study: first-order and total
Sobol indices with bootstrap confidence intervals.

The study's runs come in rows j = 0..N-1 of Saltelli's matrices (the file's
`sobol_matrix`: 0 A, 1 B, 2 + i AB_i, A with axis i taken from B; `sobol_row`:
j). For a per-run metric f, with V the variance of f over the A and B runs:

    S_i  = mean_j f(B_j) (f(AB_i,j) - f(A_j)) / V          (Saltelli et al. 2010, Eq. (b))
    ST_i = mean_j (f(A_j) - f(AB_i,j))^2 / (2 V)            (Jansen 1999)

The intervals are percentiles of the same estimators over `bootstrap`
resamplings of the rows (with replacement). A row with a run that did not
finish ok, or whose metric is not finite, is left out (and counted).
"""
import numpy as _np
import xarray as _xr


def sobol_indices(f_a, f_b, f_ab):
    """S1, ST of each axis from f(A) (N,), f(B) (N,), f(AB) (N, d)."""
    both = _np.concatenate([f_a, f_b])
    var = both.var(ddof=1)
    if not var > 0:
        raise ValueError("the metric does not vary over the A and B runs: no variance to attribute")
    s1 = (f_b[:, None] * (f_ab - f_a[:, None])).mean(axis=0) / var
    st = 0.5 * ((f_a[:, None] - f_ab) ** 2).mean(axis=0) / var
    return s1, st


def sensitivity(ds, metric, bootstrap=1000, confidence=0.95, seed=0):
    """First-order and total Sobol indices of `metric` over a combine: sobol study.

    ds          the study's Dataset (torsim.study(...) or torsim.open(file))
    metric      a per-run variable's name (e.g. "mu_needed_max"), a DataArray
                along `run`, or a function ds -> DataArray along `run`
    bootstrap   resamplings of the rows for the intervals (0: none)
    confidence  the intervals' level

    Returns an xarray.Dataset along `key` (the swept keys): S1, ST and their
    intervals S1_low, S1_high, ST_low, ST_high, with attributes rows (N used),
    rows_dropped and the metric's name.
    """
    for need in ("sobol_matrix", "sobol_row"):
        if need not in ds:
            raise ValueError(f"the Dataset has no '{need}': torsim.sensitivity needs a study "
                             "with combine: sobol")
    name = metric if isinstance(metric, str) else getattr(metric, "name", None) or "metric"
    if isinstance(metric, str):
        if metric not in ds:
            raise KeyError(f"no per-run variable '{metric}' in the study")
        values = ds[metric]
    elif callable(metric):
        values = metric(ds)
    else:
        values = metric
    values = _xr.DataArray(values)
    if values.dims != ("run",):
        raise ValueError(f"the metric must be one number per run (dims ('run',)), got {values.dims}")
    keys = [k for k in str(ds.attrs.get("swept", "")).split("\n") if k]
    d = len(keys)
    f = _np.asarray(values.values, dtype=float)
    m = _np.asarray(ds["sobol_matrix"].values).astype(int)
    j = _np.asarray(ds["sobol_row"].values).astype(int)
    ok = _np.isfinite(f)
    if "status" in ds:
        status = ds["status"].values
        ok &= status == 0 if _np.issubdtype(status.dtype, _np.integer) else status == "ok"
    n_rows = int(j.max()) + 1 if j.size else 0
    table = _np.full((n_rows, d + 2), _np.nan)
    table[j, m] = _np.where(ok, f, _np.nan)
    good = _np.isfinite(table).all(axis=1)
    t = table[good]
    if len(t) < 2:
        raise ValueError(f"fewer than 2 complete rows of the Saltelli matrices ({len(t)} of "
                         f"{n_rows}): nothing to estimate")
    s1, st = sobol_indices(t[:, 0], t[:, 1], t[:, 2:])
    out = {"S1": s1, "ST": st}
    if bootstrap:
        rng = _np.random.default_rng(seed)
        b1, bt = _np.empty((bootstrap, d)), _np.empty((bootstrap, d))
        for k in range(bootstrap):
            r = t[rng.integers(0, len(t), len(t))]
            b1[k], bt[k] = sobol_indices(r[:, 0], r[:, 1], r[:, 2:])
        lo, hi = 50 * (1 - confidence), 50 * (1 + confidence)
        out["S1_low"], out["S1_high"] = _np.percentile(b1, [lo, hi], axis=0)
        out["ST_low"], out["ST_high"] = _np.percentile(bt, [lo, hi], axis=0)
    res = _xr.Dataset({k: ("key", v) for k, v in out.items()}, coords={"key": keys})
    res.attrs.update(metric=str(name), rows=int(len(t)), rows_dropped=int(n_rows - len(t)),
                     bootstrap=int(bootstrap), confidence=float(confidence),
                     estimators="S1: Saltelli et al. 2010; ST: Jansen 1999")
    return res
