"""Lifetime scans and the optimum cuts: the library's approach against the per-point baseline.

1. Fig. 8's data — h_as, h_ps and the King-Hele lifetime at 2,000 ν_c for 7 end masses — from one
   libration per mass and a vectorised second cut, against integrating Eq. 2 again for every ν_c.
2. Figs. 4/5 — the full optimisation over (θ_M, δ, ν_c) for m = 0…40 kg, parallel over masses,
   against the same search whose every objective value integrates its own libration, serially.

The baselines are timed on a subset and extrapolated (said in the output).

    python benchmarks/bench_lifetime.py [--workers W] [--baseline-masses K]
"""

import argparse
import math
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from _timing import timed

from tether_num import SEDSAT, ValidityWarning
from tether_num import optimize as optimize_module
from tether_num.injection import first_cut, libration, second_cut
from tether_num.lifetime import king_hele
from tether_num.optimize import DIFFERENCE_STEP, optimize, optimize_masses, scan_masses

FIG8_MASSES = (0.0, 1.0, 3.0, 5.0, 10.0, 15.0, 32.0)
FIG45_MASSES = [float(m) for m in range(41)]


class PerPointProblem(optimize_module._Problem):
    """The search's objective evaluated the straightforward way: one libration per value."""

    def _value(self, y):
        theta_m, delta, nu_c = self.point(y)
        lib = libration(first_cut(self.system, theta_m, delta), nu_c)
        return float(self._objective(lib, [nu_c], tension=True)[0][0])

    def __call__(self, y):
        h = DIFFERENCE_STEP
        steps = np.eye(y.size) * h
        grad = np.array([(self._value(y + d) - self._value(y - d)) / (2.0 * h) for d in steps])
        return self._value(y), grad


def per_point_optimum(m):
    """:func:`optimize` with :class:`PerPointProblem` in place of the batched objective."""
    batched = optimize_module._Problem
    optimize_module._Problem = PerPointProblem
    try:
        return optimize(SEDSAT.replace(end_mass_kg=m))
    finally:
        optimize_module._Problem = batched


def bench_fig8(points, baseline_points):
    nu_c = np.linspace(0.0, 720.0, points + 1)[1:]
    t_fast, scans = timed(lambda: scan_masses(FIG8_MASSES, nu_c))
    t_fast = min(t_fast, timed(lambda: scan_masses(FIG8_MASSES, nu_c))[0])
    subset = nu_c[:: points // baseline_points]

    def per_point():
        lives = []
        for m in FIG8_MASSES:
            system = SEDSAT.replace(end_mass_kg=m)
            first = first_cut(system, 60.0, 2.0)
            lives.append(
                [king_hele(second_cut(first, x).orbit, system).lifetime_days for x in subset]
            )
        return np.array(lives)

    t_base, lives = timed(per_point)
    t_base *= points / subset.size
    fast = np.array([s.lifetime.lifetime_days[:: points // baseline_points] for s in scans])
    gap = np.max(np.abs(fast / lives - 1.0))
    print(f"Fig. 8 data: {points} nu_c x {len(FIG8_MASSES)} masses (theta_M = 60, delta = 2 deg)")
    print(f"  one libration per mass, vectorised : {t_fast:8.3f} s   (target <= 2 s)")
    print(
        f"  per-point re-integration, serial   : {t_base:8.3f} s   (timed on {subset.size} "
        f"nu_c per mass, extrapolated)"
    )
    print(f"  speed-up {t_base / t_fast:.0f}x; largest relative lifetime difference {gap:.1e}")


def bench_fig45(workers, baseline_masses):
    with ProcessPoolExecutor(workers) as pool:
        optimize_masses([0.0], executor=pool, progress=False)  # start the workers
        t_fast, optima = timed(lambda: optimize_masses(FIG45_MASSES, executor=pool, progress=False))
    subset = FIG45_MASSES[:: math.ceil(len(FIG45_MASSES) / baseline_masses)][:baseline_masses]
    t_base, slow = timed(lambda: [per_point_optimum(m) for m in subset])
    t_base *= len(FIG45_MASSES) / len(subset)
    by_mass = {o.system.end_mass_kg: o for o in optima}
    gap = max(abs(s.lifetime_days / by_mass[m].lifetime_days - 1.0) for m, s in zip(subset, slow))
    print(
        f"Figs. 4/5: optimum (theta_M, delta, nu_c) for m = 0..40 kg ({len(FIG45_MASSES)} masses)"
    )
    print(f"  batched librations, {workers} processes : {t_fast:8.2f} s   (target <= 60 s)")
    print(
        f"  per-point librations, serial    : {t_base:8.2f} s   (timed on m = "
        f"{', '.join(f'{m:g}' for m in subset)} kg, extrapolated)"
    )
    print(
        f"  speed-up {t_base / t_fast:.1f}x; largest relative difference of the optima "
        f"{gap:.1e}; all valid: {all(o.valid for o in optima)}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=2000, help="nu_c values of Fig. 8's data")
    parser.add_argument(
        "--baseline-points",
        type=int,
        default=40,
        help="nu_c values per mass timed for the Fig. 8 baseline",
    )
    parser.add_argument("--workers", type=int, default=2, help="processes for the mass sweep")
    parser.add_argument(
        "--baseline-masses", type=int, default=2, help="masses timed for the optimisation baseline"
    )
    args = parser.parse_args()
    warnings.simplefilter("ignore", ValidityWarning)
    bench_fig8(args.points, args.baseline_points)
    bench_fig45(args.workers, args.baseline_masses)


if __name__ == "__main__":
    main()
