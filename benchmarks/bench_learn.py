"""Learned maps at scale: learning, prediction and a volume, against scikit-learn's kNN and gstools' kriging.

A synthetic campaign over 2 km x 2 km at 9 altitudes (20 to 180 m): a
Gaussian random field of exponential covariance (sd 3 dB, 50 m
horizontally, 30 m vertically) on a per-altitude mean, sampled at uniformly
random points with 2 dB of noise. Reported:

- ``learn`` of `--samples` samples (default 100 000), kriging and kNN:
  seconds and the process's peak resident memory;
- prediction at `--points` random points (default 1 000 000): points a
  second, exact kriging (on `--exact-points`), kriging on a lattice of a
  sixth of the length scales (``--lattice 6 8``: and of an eighth; its
  error against exact kriging), and kNN;
- ``to_volume`` of the whole area at 10 m and the 9 altitudes (360 000 cells);
- peers in this process: scikit-learn's ``KNeighborsRegressor`` (distance
  weights, the same neighbours and metric) against skyroute's kNN, and
  gstools' global simple kriging (``gstools.krige.Simple``, the same
  covariance, on `--peer-samples` samples) against skyroute's local kriging:
  the speed ratio and the largest difference of their means.

Run: ``python benchmarks/bench_learn.py [--samples 100000] [--points 1000000] [--threads N]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np


def campaign(n: int, seed: int = 0):
    import gstools as gs
    import pandas as pd

    from skyroute.measurements import Measurements

    rng = np.random.default_rng(seed)
    x, y = rng.uniform(0, 2000, n), rng.uniform(0, 2000, n)
    z = rng.choice(np.arange(20.0, 181.0, 20.0), n)
    srf = gs.SRF(gs.Exponential(dim=3, var=9.0, len_scale=[50.0, 50.0, 30.0]), seed=seed)
    truth = 0.05 * z - 4.0 + srf((x, y, z))
    table = pd.DataFrame({"x_m": x, "y_m": y, "alt_m": z, "sinr_db": truth + rng.normal(0, 2.0, n)})
    return Measurements(table), srf


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


#: The CPU seconds of the last `timed` call, all threads: on a shared machine the wall clock counts the others' load.
LAST_CPU_S = [0.0]


def timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    LAST_CPU_S[0] = time.process_time() - c0
    return out, time.perf_counter() - t0


def load() -> str:
    """The machine's load average over the last minute, and its cores (the wall clock's context)."""
    return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--exact-points", type=int, default=100_000)
    ap.add_argument("--lattice", type=int, nargs="+", default=[6], help="lattice spacings, as fractions of L")
    ap.add_argument("--peer-samples", type=int, default=500)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--kriging-peer-only", action="store_true", help="only gstools' kriging against skyroute's")
    args = ap.parse_args()
    if args.threads:
        import numba

        numba.set_num_threads(args.threads)
    from skyroute.learn import learn

    small, _ = campaign(2000, seed=1)
    (_, warm) = timed(lambda: learn(small).predict([0.0], [0.0], [20.0]))
    print(f"warm-up (imports, compiled kernels from the cache): {warm:.1f} s; peak memory so far {rss_mb():.0f} MB")
    meas, srf = campaign(args.samples)
    if args.kriging_peer_only:
        kriging_peer(meas, args.peer_samples, (50.0, 30.0))
        return
    base = rss_mb()
    krig, t_krig = timed(lambda: learn(meas, trend="altitude"))
    print(f"learn kriging, {args.samples:,} samples: {t_krig:.1f} s (CPU {LAST_CPU_S[0]:.1f} s, {load()}); peak "
          f"memory {rss_mb():.0f} MB (campaign loaded: {base:.0f} MB)  {krig!r}")  # fmt: skip
    knn, t_knn = timed(lambda: learn(meas, method="knn"))
    print(f"learn kNN, {args.samples:,} samples: {t_knn:.1f} s")

    rng = np.random.default_rng(2)
    px, py = rng.uniform(0, 2000, args.points), rng.uniform(0, 2000, args.points)
    pz = rng.uniform(20, 180, args.points)
    exact_n = min(args.points, args.exact_points)
    (mean_e, _), t_pk = timed(lambda: krig.predict(px[:exact_n], py[:exact_n], pz[:exact_n]))
    print(f"predict kriging, exact: {exact_n / t_pk:,.0f} points/s ({t_pk:.1f} s for {exact_n:,})")
    c = krig.covariance
    for div in args.lattice:
        lattice, t_lat = timed(lambda div=div: krig.on_lattice((c.length_h_m / div, c.length_v_m / div)))
        (mean_k, _), t_pl = timed(lambda lattice=lattice: lattice.predict(px, py, pz))
        (m_l, s_l), (m_e, s_e) = (
            lattice.predict(px[:exact_n], py[:exact_n], pz[:exact_n]),
            krig.predict(px[:exact_n], py[:exact_n], pz[:exact_n]),
        )
        print(f"predict kriging on a lattice of L/{div} ({lattice.residual.size:,} nodes, built in {t_lat:.1f} s): "
              f"{args.points / t_pl:,.0f} points/s (CPU {LAST_CPU_S[0]:.2f} s, {load()}); against exact at "
              f"{exact_n:,} points: mean RMS "
              f"{np.sqrt(np.mean((m_l - m_e) ** 2)):.3f} dB, max {np.abs(m_l - m_e).max():.3f} dB; std max "
              f"{np.abs(s_l - s_e).max():.3f} dB")  # fmt: skip
    (mean_n, _), t_pn = timed(lambda: knn.predict(px, py, pz))
    print(f"predict kNN: {args.points / t_pn:,.0f} points/s ({t_pn:.1f} s)")
    sub = slice(0, exact_n)
    truth = 0.05 * pz[sub] - 4.0 + srf((px[sub], py[sub], pz[sub]))
    for name, m in (("kriging", mean_e), ("kriging on the last lattice", mean_k[sub]), ("kNN", mean_n[sub])):
        print(f"  RMSE against the field, {name}: {np.sqrt(np.mean((m - truth) ** 2)):.3f} dB")

    altitudes = np.arange(20.0, 181.0, 20.0)
    qv, t_vol = timed(lambda: krig.to_volume(10.0, altitudes, -3.0, extent=(0.0, 2000.0, 0.0, 2000.0)))
    print(f"to_volume {qv.shape} ({qv.outage.size:,} cells) from {args.samples:,} samples: {t_vol:.1f} s "
          f"(CPU {LAST_CPU_S[0]:.1f} s, {load()}); peak memory {rss_mb():.0f} MB")  # fmt: skip

    # Peers, on the same inputs in this process.
    from sklearn.neighbors import KNeighborsRegressor

    xyz = np.column_stack([meas.values("x_m"), meas.values("y_m"), meas.values("alt_m")])
    q = np.column_stack([px, py, pz])
    peer = KNeighborsRegressor(n_neighbors=knn.neighbours, weights=lambda d: 1.0 / np.maximum(d, 1e-9) ** 2)
    _, t_fit = timed(lambda: peer.fit(xyz, meas.values("sinr_db")))
    peer_mean, t_peer = timed(lambda: peer.predict(q))
    print(
        f"scikit-learn kNN: fit {t_fit:.1f} s, predict {t_peer:.1f} s; skyroute's predict is "
        f"{t_peer / t_pn:.1f} x as fast; largest difference of the means {np.abs(peer_mean - mean_n).max():.2e} dB"
    )
    kriging_peer(meas, args.peer_samples, (krig.covariance.length_h_m, krig.covariance.length_v_m))


def kriging_peer(meas, samples: int, length_scales_m) -> None:
    """gstools' global simple kriging against skyroute's local kriging, the same covariance, on `samples` samples."""
    import gstools as gs

    from skyroute.learn import learn

    few = meas.subset(np.arange(samples))
    ours = learn(few, trend="none", length_scales_m=length_scales_m, neighbours=min(samples, 128))
    c = ours.covariance
    model = gs.Exponential(dim=3, var=c.var, nugget=c.nugget, len_scale=[c.length_h_m, c.length_h_m, c.length_v_m])
    fx = few.values("x_m"), few.values("y_m"), few.values("alt_m")
    krige = gs.krige.Simple(model, fx, few.values("sinr_db"), mean=ours.trend.mean, exact=False)
    m = 5_000
    rng = np.random.default_rng(3)
    px, py, pz = rng.uniform(0, 2000, m), rng.uniform(0, 2000, m), rng.uniform(20, 180, m)
    (gmean, _), t_g = timed(lambda: krige((px, py, pz), return_var=True))
    (omean, _), t_o = timed(lambda: ours.predict(px, py, pz))
    print(f"gstools global simple kriging, {samples} samples, {m:,} points: {t_g:.1f} s; skyroute's "
          f"local kriging (128 neighbours) {t_g / t_o:.1f} x as fast; largest difference of the means "
          f"{np.abs(gmean - omean).max():.3f} dB")  # fmt: skip


if __name__ == "__main__":
    main()
