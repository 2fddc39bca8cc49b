import csv
import math

import numpy as np

from tether_num import SEDSAT
from tether_num.injection import first_cut, second_cut
from tether_num.paper import REGISTRY, reproduce


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_fig3_files_and_data(tmp_path):
    written = reproduce(tmp_path, ["fig3"], progress=False)["fig3"]
    assert {p.name for p in written} == {"fig3.png", "fig3.csv"}
    assert (tmp_path / "fig3.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    header, rows = read_csv(tmp_path / "fig3.csv")
    assert header == ["nu_deg", "theta_deg", "dtheta"]
    data = np.array(rows, dtype=float)
    assert data[-1, 0] == 720.0
    # the paper's observation: at the first apogee (ν = π) the TS swings backward, θ' < 0,
    # and near the second (ν = 3π) θ' is positive
    near = lambda deg: data[np.argmin(np.abs(data[:, 0] - deg))]
    assert near(180.0)[2] < 0 < near(540.0)[2]


def test_injection_table_matches_the_library(tmp_path):
    reproduce(tmp_path, ["injection"], progress=False)
    header, rows = read_csv(tmp_path / "injection.csv")
    table = {(stage, q): float(v) for stage, q, v, _ in rows}
    first = first_cut(SEDSAT, 60.0, 2.0)
    second = second_cut(first, 540.0)
    assert math.isclose(table[("second cut", "h_ps")], second.h_ps_km, rel_tol=1e-12)
    assert math.isclose(table[("first cut", "e")], first.e, rel_tol=1e-12)
    md = (tmp_path / "injection.md").read_text()
    assert md.startswith("| stage | quantity | value | unit |")


def test_every_item_has_a_title():
    assert all(item.title for item in REGISTRY.values())
