"""Per-cell learned power and the SINR of their joint predictive distribution.

Each cell's received power (``rsrp_dbm``, from the serving rows and the
neighbour table, by PCI) is learned apart. At a point the cells' powers are
Gaussian in dBm with each map's mean and standard deviation; their errors
are correlated as the cells' leave-one-out residuals are at the samples
where both were measured (co-sited sectors share their shadowing, so this is far from
zero). The SINR is a Monte Carlo over that joint law, with the same seeded
draws at every point: the strongest cell of each draw serves, the others
interfere at full load, ``SINR = S / (I + N)`` per resource element.

A neighbour is logged only where it is detectable, so far from a cell's
samples its power falls back to its trend, which those samples bias
upwards; the SINR there is optimistic about interference. Learn on logs
that list the neighbours.

With the scenario as the trend (``trend="scenario"``), each cell's trend is
its own received power in the scenario's radio model (its level corrected
by the cell's samples, its slope held at 1), and the cells of
the scenario that are not learned still interfere: at their power in the
model, moved by the median correction of the learned cells' levels
(``LearnedMap.background``). Without it, a cell nobody logged would not
exist for the SINR.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InvalidInputError
from ..radio.noise import noise_power_dbm

#: Noise per resource element: thermal -174 dBm/Hz over one 15 kHz LTE subcarrier, plus a UE noise figure
#: of 9 dB (3GPP TR 36.777's UAV UE): about -123.2 dBm.
SUBCARRIER_MHZ = 0.015
NOISE_FIGURE_DB = 9.0
#: Samples two cells must share for their residuals' correlation; fewer: taken as 0.
MIN_COMMON = 10
#: Points of one Monte Carlo batch (bounds memory at points x draws x cells).
_SINR_BATCH = 2048


def default_noise_dbm() -> float:
    """The noise power of one resource element, dBm (see `SUBCARRIER_MHZ`, `NOISE_FIGURE_DB`)."""
    return noise_power_dbm(SUBCARRIER_MHZ, NOISE_FIGURE_DB)


def _long_table(meas) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rows, PCIs and RSRPs of the serving cells and of the neighbours, one (row, PCI) once (the serving one first)."""
    rows, pcis, powers = [], [], []
    table = meas.table
    if "pci" in table.columns and "rsrp_dbm" in table.columns:
        pci = table["pci"].to_numpy(dtype=float, na_value=np.nan)
        rsrp = meas.values("rsrp_dbm")
        ok = np.isfinite(pci) & np.isfinite(rsrp)
        rows.append(np.flatnonzero(ok))
        pcis.append(pci[ok].astype(np.int64))
        powers.append(rsrp[ok])
    nb = meas.neighbours
    if nb is not None and len(nb) and "rsrp_dbm" in nb.columns:
        pci = nb["pci"].to_numpy(dtype=float, na_value=np.nan)
        rsrp = nb["rsrp_dbm"].to_numpy(dtype=float, na_value=np.nan)
        ok = np.isfinite(pci) & np.isfinite(rsrp)
        rows.append(nb["row"].to_numpy()[ok].astype(np.int64))
        pcis.append(pci[ok].astype(np.int64))
        powers.append(rsrp[ok])
    if not rows:
        raise InvalidInputError("learning by cell needs the serving cell's pci and rsrp_dbm, or a neighbour table.")
    r, c, v = np.concatenate(rows), np.concatenate(pcis), np.concatenate(powers)
    _, first = np.unique(np.column_stack([r, c]), axis=0, return_index=True)
    first = np.sort(first)
    return r[first], c[first], v[first]


def learn_cells(meas, x, y, z, dropped, options, *, frame, min_samples):
    """A per-cell LearnedMap: one map a PCI with at least `min_samples` samples, and the residuals' correlation."""
    from . import LearnedMap, Trend, fit_samples
    from ._trend import CellPowers, ScenarioTrend

    rows, pcis, powers = _long_table(meas)
    cells: dict[int, LearnedMap] = {}
    skipped: dict[int, int] = {}
    model = None
    if options.trend == "scenario":
        if options.scenario is None:
            raise InvalidInputError("trend='scenario' needs a scenario (the network's radio model).")
        model = CellPowers(options.scenario)
        n_cells = model.n_cells
        outside = np.unique(pcis[(pcis < 0) | (pcis >= n_cells)])
        if outside.size:
            raise InvalidInputError(
                f"PCI {int(outside[0])} is not a cell of the scenario's network (0 to {n_cells - 1}): with the "
                "scenario trend a log's PCI is the cell's index in the network, as skyroute campaign writes it."
            )
    for pci in np.unique(pcis):
        sel = pcis == pci
        if sel.sum() < min_samples:
            skipped[int(pci)] = int(sel.sum())
            continue
        r = rows[sel]
        try:
            cells[int(pci)] = fit_samples(x[r], y[r], z[r], powers[sel], "rsrp_dbm", {}, options, frame=frame,
                                          cell=None if model is None else int(pci), powers=model)  # fmt: skip
        except InvalidInputError:
            skipped[int(pci)] = int(sel.sum())  # too few pairs to fit a variogram: counted, not learned
    if not cells:
        raise InvalidInputError(
            f"no cell has {min_samples} samples or more to learn its power from ({len(skipped)} cells, fewer each)."
        )
    order = list(cells)
    correlation = residual_correlation(cells, order, rows, pcis)
    total = sum(c.n_samples for c in cells.values())
    background = None
    if model is not None:
        rest = tuple(c for c in range(model.n_cells) if c not in cells)
        if rest:
            # The logs' scale against the model's (per resource element, cable and body losses, the network's own
            # offsets): the median of the learned cells' corrections at their samples.
            shift = []
            for c in cells.values():
                t = c.trend
                assert isinstance(t, ScenarioTrend)
                xyz = c._xyz
                shift.append(float(np.mean(t(*xyz.T) - t.physics(*xyz.T))))
            background = ScenarioTrend(scenario=options.scenario, quantity="rsrp_dbm", cells=rest, powers=model,
                                       coef=np.array([float(np.median(shift)), 1.0]))  # fmt: skip
    return LearnedMap(
        "rsrp_dbm", options.method, Trend(), None, total, dropped, frame, options.seed, cells=cells,
        cell_correlation=correlation, skipped_cells=skipped, background=background,
    )  # fmt: skip


def residual_correlation(cells, order, rows, pcis) -> np.ndarray:
    """The correlation of the cells' leave-one-out residuals on their common samples, made positive definite.

    A leave-one-out residual is the error of the map where the sample was
    not, so its correlation between two cells is that of their prediction
    errors at one point (co-sited sectors: shared shadowing).
    """
    n = len(order)
    residual = {}
    for pci in order:
        r = rows[pcis == pci]
        residual[pci] = dict(zip(r.tolist(), cells[pci].loo_residuals().tolist(), strict=True))
    corr = np.eye(n)
    for a in range(n):
        for b in range(a):
            ra, rb = residual[order[a]], residual[order[b]]
            common = sorted(ra.keys() & rb.keys())
            if len(common) < MIN_COMMON:
                continue
            va = np.array([ra[i] for i in common])
            vb = np.array([rb[i] for i in common])
            if va.std() > 0 and vb.std() > 0:
                corr[a, b] = corr[b, a] = float(np.corrcoef(va, vb)[0, 1])
    # Pairwise estimates need not make a correlation matrix: clip the eigenvalues, restore the unit diagonal.
    w, v = np.linalg.eigh(corr)
    fixed = (v * np.maximum(w, 1e-6)) @ v.T
    d = np.sqrt(np.diag(fixed))
    return fixed / np.outer(d, d)


def sinr(lm, x_m, y_m, alt_m, threshold_db, *, noise_dbm, draws, measured, seed):
    """Mean, standard deviation (dB) and ``P(SINR < threshold_db)`` (None without a threshold) of the SINR.

    Parameters
    ----------
    lm : LearnedMap
        A map learned ``by="pci"``.
    noise_dbm : float, optional
        Noise power of one resource element, dBm (default: :func:`default_noise_dbm`, about -123.2 dBm).
    draws : int
        Monte Carlo draws, the same (seeded by `seed`) at every point.
    measured : bool
        Each cell's power with its nugget (a measured value) or without (the latent map).
    """
    from . import _points

    if int(draws) < 2:
        raise InvalidInputError(f"the SINR's Monte Carlo needs at least 2 draws, got {draws!r}.")
    noise = default_noise_dbm() if noise_dbm is None else float(noise_dbm)
    if not math.isfinite(noise):
        raise InvalidInputError(f"noise_dbm must be a finite number of dBm, got {noise_dbm!r}.")
    x, y, z, shape = _points(x_m, y_m, alt_m)
    order = list(lm.cells)
    means = np.empty((x.size, len(order)))
    stds = np.empty((x.size, len(order)))
    for c, pci in enumerate(order):
        means[:, c], stds[:, c] = lm.cells[pci].predict(x, y, z, measured=measured)
    rng = np.random.default_rng(seed)
    chol = np.linalg.cholesky(lm.cell_correlation)
    normal = rng.standard_normal((int(draws), len(order))) @ chol.T
    noise_mw = np.full(x.size, 10.0 ** (noise / 10.0))
    if lm.background is not None:
        # The cells not learned interfere at the scenario's power (see the module's notes).
        noise_mw = noise_mw + 10.0 ** (lm.background(x, y, z) / 10.0)
    out_mean, out_std = np.empty(x.size), np.empty(x.size)
    out_p = np.empty(x.size) if threshold_db is not None else None
    for start in range(0, x.size, _SINR_BATCH):
        stop = min(x.size, start + _SINR_BATCH)
        dbm = means[start:stop, None, :] + stds[start:stop, None, :] * normal[None, :, :]
        mw = 10.0 ** (dbm / 10.0)
        signal = mw.max(axis=2)
        value = 10.0 * np.log10(signal / (mw.sum(axis=2) - signal + noise_mw[start:stop, None]))
        out_mean[start:stop] = value.mean(axis=1)
        out_std[start:stop] = value.std(axis=1)
        if out_p is not None:
            out_p[start:stop] = (value < float(threshold_db)).mean(axis=1)
    return (
        out_mean.reshape(shape),
        out_std.reshape(shape),
        None if out_p is None else out_p.reshape(shape),
    )
