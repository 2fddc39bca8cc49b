"""One rigid-body case (first cut to second cut) against the reduced model's second cut.

    python benchmarks/bench_fullbody.py [--repeats N] [--nu-c DEG]

Both are timed in the same run (best of N, after one warm-up call that loads numba's cache); the
target is ≤ 20 ms for the rigid case with the compiled right-hand side.
"""

import argparse

from _timing import best_of

from tether_num import SEDSAT
from tether_num.fullbody import rigid_second_cut
from tether_num.injection import first_cut, second_cut


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10, help="timed repetitions (best kept)")
    parser.add_argument("--nu-c", type=float, default=540.0, help="second cut, deg")
    args = parser.parse_args()

    def reduced():
        return second_cut(first_cut(SEDSAT, 60.0, 2.0), args.nu_c)

    def rigid(engine="numba"):
        return rigid_second_cut(first_cut(SEDSAT, 60.0, 2.0), args.nu_c, engine=engine)

    rigid()  # warm-up: numba's on-disk cache
    t_red, red = best_of(args.repeats, reduced)
    t_rig, rig = best_of(args.repeats, rigid)
    t_np, _ = best_of(max(args.repeats // 2, 1), lambda: rigid("numpy"))
    print(f"SEDSAT, theta_M = 60 deg, delta = 2 deg, nu_c = {args.nu_c:g} deg")
    print(f"  reduced second_cut            : {t_red * 1e3:8.2f} ms")
    print(
        f"  rigid, numba RHS (target <=20): {t_rig * 1e3:8.2f} ms  ({t_rig / t_red:.2f}x reduced)"
    )
    print(f"  rigid, numpy RHS              : {t_np * 1e3:8.2f} ms  ({t_np / t_red:.2f}x reduced)")
    print(
        f"  h_ps rigid - reduced = {(rig.h_ps_km - red.h_ps_km) * 1e3:.1f} m, "
        f"h_as rigid - reduced = {(rig.h_as_km - red.h_as_km) * 1e3:.1f} m"
    )


if __name__ == "__main__":
    main()
