import json
import subprocess
import sys

import pytest

from tether_num.cli import main
from tether_num.injection import pendulum_rate

ORBIT_KEYS = {
    "system": {
        "M_kg",
        "m_kg",
        "tether_mass_kg",
        "L_km",
        "R_O_km",
        "OG_km",
        "GS_km",
        "epsilon",
        "beta",
    },
    "first_cut": {"u", "a_km", "e", "nu_i_rad", "theta0_rad", "dtheta0", "h_pg_km", "h_ag_km"},
    "second_cut": {"theta_c_rad", "dtheta_c", "a_s_km", "e_s", "h_ps_km", "h_as_km"},
    "one_cut": {"a_km", "e", "h_p_km", "h_a_km"},
}


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_orbit_json_has_the_documented_keys(capsys):
    out = run_json(capsys, "orbit", "--json")
    for block, keys in ORBIT_KEYS.items():
        assert keys <= set(out[block]), block
    assert out["system"]["m_kg"] == 0.0 and out["system"]["L_km"] == 20.0


def test_orbit_system_options_override_the_preset(capsys):
    out = run_json(
        capsys,
        "orbit",
        "--m",
        "5",
        "--length",
        "10",
        "--theta-m",
        "50",
        "--delta",
        "1",
        "--nu-c",
        "500",
        "--json",
    )
    assert out["system"]["m_kg"] == 5.0 and out["system"]["L_km"] == 10.0
    assert out["first_cut"]["u"] == pytest.approx(pendulum_rate(50.0, 1.0))


def test_orbit_summary_is_readable(capsys):
    assert main(["orbit"]) == 0
    text = capsys.readouterr().out
    assert "perigee height" in text and "second cut" in text


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["orbit", "--theta-m", "90"], "--theta-m = 90"),
        (["orbit", "--delta", "70"], "--delta = 70"),
        (["orbit", "--m", "-1"], "--m = -1"),
        (["orbit", "--length", "0"], "--length = 0"),
        (["orbit", "--length", "5000"], "--length = 5000"),
        (["orbit", "--nu-c", "-10"], "after the first"),
        (["orbit", "--length", "abc"], "invalid float"),
        (["orbit", "--bogus"], "unrecognized"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, fragment):
    assert exit_status(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


def exit_status(argv):
    """main's return value, or the status of the SystemExit that argparse raises."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_python_dash_m_entry_point():
    proc = subprocess.run(
        [sys.executable, "-m", "tether_num", "orbit", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "second_cut" in json.loads(proc.stdout)


def test_python_dash_m_exit_status_on_bad_input():
    proc = subprocess.run(
        [sys.executable, "-m", "tether_num", "orbit", "--theta-m", "-3"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "--theta-m = -3" in proc.stderr


def test_reproduce_list(capsys):
    out = run_json(capsys, "reproduce", "--list", "--json")
    assert {"fig3", "injection"} <= set(out["items"])


def test_reproduce_list_is_in_figure_number_order(capsys):
    from tether_num.paper import ORDER

    assert list(run_json(capsys, "reproduce", "--list", "--json")["items"]) == list(ORDER)
    assert main(["reproduce", "--list"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed[:3] == ["fig3", "fig4", "fig5"] and listed[-1] == "claims"


def test_reproduce_takes_the_system_options(tmp_path):
    from tether_num import SEDSAT
    from tether_num.injection import first_cut

    assert main(["reproduce", "--only", "fig3", "--out", str(tmp_path / "paper")]) == 0
    assert main(["reproduce", "--only", "fig3", "--m", "3", "--out", str(tmp_path / "m3")]) == 0
    paper, m3 = ((tmp_path / d / "fig3.csv").read_text().splitlines() for d in ("paper", "m3"))
    assert paper[0] == m3[0] == "nu_deg,theta_deg,dtheta" and paper[1:] != m3[1:]
    start = first_cut(SEDSAT.replace(end_mass_kg=3.0), 60.0, 2.0)
    assert float(m3[1].split(",")[2]) == pytest.approx(start.dtheta0, rel=1e-9)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--m", "-1"], "--m = -1"),
        (["--length", "abc"], "invalid float"),
        (["--sat-mass", "0"], "--sat-mass = 0"),
    ],
)
def test_reproduce_bad_system_option_exits_2(tmp_path, capsys, argv, fragment):
    out = tmp_path / "unused"
    assert exit_status(["reproduce", "--only", "fig3", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err
    assert not out.exists()


def test_reproduce_unknown_item(capsys):
    assert main(["reproduce", "--only", "fig99", "--out", "unused"]) == 2
    assert "fig99" in capsys.readouterr().err


def test_stability_json(capsys):
    out = run_json(
        capsys,
        "stability",
        "--m",
        "3",
        "--theta-m",
        "55",
        "--orbits",
        "3",
        "--modes",
        "2",
        "--json",
    )
    assert out["orbits"] == 3 and len(out["lambda"]) == 2 and out["m_kg"] == 3.0
    assert set(out["verdict"]) == {"in_plane", "out_of_plane"}
    assert set(out["envelope"]["in_plane"]) == {"initial_deviation", "initial_speed"}
    assert out["slack"] is False


def test_stability_grid_writes_a_table(capsys, tmp_path):
    table = tmp_path / "grid.csv"
    out = run_json(
        capsys,
        "stability",
        "--m",
        "0,5",
        "--theta-m",
        "52:53:1",
        "--orbits",
        "2",
        "--modes",
        "2",
        "--workers",
        "1",
        "--table",
        str(table),
        "--json",
    )
    assert [(c["m_kg"], c["theta_m_deg"]) for c in out["cases"]] == [
        (0.0, 52.0),
        (0.0, 53.0),
        (5.0, 52.0),
        (5.0, 53.0),
    ]
    lines = table.read_text().splitlines()
    assert lines[0].startswith("m_kg,theta_m_deg") and len(lines) == 5


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["stability", "--orbits", "0"], "--orbits = 0"),
        (["stability", "--modes", "0"], "--modes = 0"),
        (["stability", "--theta-m", "61:51:1"], "range"),
        (["stability", "--theta-m", "90"], "--theta-m = 90"),
        (["stability", "--m", "x"], "not a number"),
    ],
)
def test_stability_bad_input(capsys, argv, fragment):
    assert exit_status(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err


def test_stability_with_given_eigenvalues(capsys):
    out = run_json(
        capsys, "stability", "--lambdas", "5.43,13.45", "--orbits", "2", "--modes", "3", "--json"
    )
    assert out["lambda"] == [1.0, 5.43, 13.45] and out["lambdas_source"] == "user"
    assert len(out["envelope"]["in_plane"]["initial_speed"]) == 3
    computed = run_json(capsys, "stability", "--orbits", "2", "--modes", "3", "--json")
    assert computed["lambdas_source"] == "spectral"


@pytest.mark.parametrize(
    "lambdas, fragment",
    [("13.45,5.43", "strictly increasing"), ("0.5", "> 1"), ("5,x", "not a list of numbers")],
)
def test_stability_bad_eigenvalues(capsys, lambdas, fragment):
    assert exit_status(["stability", "--lambdas", lambdas, "--orbits", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--lambdas" in err and fragment in err and "\n" not in err


def test_stability_eigenvalues_and_modes_must_agree(capsys):
    assert exit_status(["stability", "--lambdas", "5.43,13.45", "--modes", "6"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--modes = 6 disagrees with lambdas" in err and "\n" not in err


def test_eigen_json(capsys):
    out = run_json(capsys, "eigen", "--m", "3", "--modes", "4", "--method", "shooting", "--json")
    assert out["method"] == "shooting" and out["m_kg"] == 3.0 and len(out["lambda"]) == 4
    assert out["lambda"][0] == pytest.approx(1.0, abs=1e-12)
    assert out["lambda"] == sorted(out["lambda"])


def test_eigen_eigenfunctions_and_system_options(capsys):
    out = run_json(
        capsys, "eigen", "--modes", "2", "--eigenfunctions", "5", "--tether-mass", "3", "--json"
    )
    assert out["tether_mass_kg"] == 3.0 and len(out["sigma"]) == 5
    assert len(out["psi"]) == 2 and all(row[-1] == pytest.approx(1.0) for row in out["psi"])


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["eigen", "--modes", "0"], "--modes = 0"),
        (["eigen", "--modes", "2.5"], "invalid int"),
        (["eigen", "--method", "rayleigh"], "rayleigh"),
        (["eigen", "--tether-mass", "0"], "--tether-mass = 0"),
        (["eigen", "--m", "-1"], "--m = -1"),
        (["eigen", "--eigenfunctions", "1"], "--eigenfunctions = 1"),
    ],
)
def test_eigen_bad_input(capsys, argv, fragment):
    assert exit_status(argv) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and "\n" not in err
