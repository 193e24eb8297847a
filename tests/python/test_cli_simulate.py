"""``spinflight simulate``: --json against the DOP853 reference, the JSON keys, --csv and --plot,
through the installed entry point (subprocess) and in-process (spinflight.cli.main)."""

from __future__ import annotations

import csv
import json
import math
import struct
from pathlib import Path

import pytest

import spinflight

GH_RPM = 20.0 / (0.063 / 2) * 60.0 / (2.0 * math.pi)  # 20 m/s surface speed, about 6063 rpm
GH_ARGS = ["simulate", "--preset", "gander-hrebicek", "--speed", "25", "--angle", "15",
           "--spin", repr(GH_RPM)]

LANDING_KEYS = {"t", "x", "y", "z", "vx", "vy", "vz", "speed"}
APEX_KEYS = {"t", "x", "z"}
NET_KEYS = {"t", "z", "clearance"}
TOP_KEYS = {"landing", "apex", "net", "steps", "method", "step", "validity"}
VALIDITY_KEYS = {"in_range", "time_outside"}


def check_json_shape(d: dict) -> None:
    """The keys scripts depend on (issue 2), with the types they promise."""
    assert TOP_KEYS <= set(d), TOP_KEYS - set(d)
    assert LANDING_KEYS <= set(d["landing"]), LANDING_KEYS - set(d["landing"])
    assert all(isinstance(d["landing"][k], float) for k in LANDING_KEYS)
    assert d["apex"] is None or (APEX_KEYS <= set(d["apex"]))
    assert d["net"] is None or (NET_KEYS <= set(d["net"]))
    assert isinstance(d["steps"], int) and not isinstance(d["steps"], bool) and d["steps"] > 0
    assert d["method"] in ("rk4", "adaptive")
    assert isinstance(d["step"], float)
    assert VALIDITY_KEYS <= set(d["validity"])
    assert isinstance(d["validity"]["in_range"], bool)
    assert isinstance(d["validity"]["time_outside"], float)


@pytest.fixture(scope="module")
def gh_reference(reference_flight):
    """Reference flight of the Gander & Hrebicek example, from parameters stated here."""
    p = dict(mass=0.05, diameter=0.063, density=1.29, gravity=9.81, stepanek_k=22.503, height=1.0,
             contact="center", aero="stepanek", cd=0.508, cl=0.0, cd_scale=1.0, cl_scale=1.0,
             speed=25.0, angle=15.0, azimuth=0.0, spin=GH_RPM, spin_axis_x=0.0, spin_axis_y=0.0,
             spin_axis_z=0.0, wind_x=0.0, wind_y=0.0, wind_z=0.0, net_x=11.885, net_height=0.914,
             max_time=30.0)
    return reference_flight(p)


@pytest.mark.parametrize("method", [[], ["--method", "rk4", "--step", "0.001"]], ids=["adaptive", "rk4"])
def test_gander_hrebicek_json_lands_on_the_reference(method: list[str], spinflight_cli, gh_reference) -> None:
    p = spinflight_cli(*GH_ARGS, *method, "--json")
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""
    d = json.loads(p.stdout)  # exactly one JSON object: json.loads rejects anything after it
    assert isinstance(d, dict)
    check_json_shape(d)
    t_land, y_land = gh_reference.landing
    assert abs(d["landing"]["x"] - y_land[0]) <= 1e-9, d["landing"]["x"] - y_land[0]
    assert abs(d["landing"]["t"] - t_land) <= 1e-9
    assert d["landing"]["z"] == 0.0  # centre contact
    t_apex, y_apex = gh_reference.apex
    assert abs(d["apex"]["t"] - t_apex) <= 1e-9 and abs(d["apex"]["x"] - y_apex[0]) <= 1e-9
    assert abs(d["apex"]["z"] - y_apex[2]) <= 1e-9
    t_net, y_net = gh_reference.net
    assert abs(d["net"]["t"] - t_net) <= 1e-9 and abs(d["net"]["z"] - y_net[2]) <= 1e-9
    assert abs(d["net"]["clearance"] - (y_net[2] - 0.914)) <= 1e-9
    assert d["method"] == ("rk4" if method else "adaptive") and d["step"] == 0.001
    # 6063 rpm is outside Stepanek's fit for the whole flight.
    assert d["validity"]["in_range"] is False
    assert d["validity"]["time_outside"] == pytest.approx(t_land, abs=1e-9)


def test_json_in_process_equals_the_api(cli_main) -> None:
    rc, out, err = cli_main(*GH_ARGS, "--method", "rk4", "--json")
    assert rc == 0 and err == ""
    d = json.loads(out)
    check_json_shape(d)
    r = spinflight.simulate(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM, method="rk4")
    assert d["landing"] == pytest.approx(r.landing.to_dict(), rel=0, abs=0)
    assert d["steps"] == r.steps and d["method"] == "rk4" and d["step"] == 0.001


def test_json_net_is_null_when_the_ball_lands_short(cli_main) -> None:
    rc, out, _ = cli_main("simulate", "--speed", "12", "--angle", "-5", "--height", "2", "--json")
    assert rc == 0
    d = json.loads(out)
    check_json_shape(d)
    assert d["net"] is None and d["apex"] is None
    assert d["landing"]["x"] < 11.885


def test_json_constant_model_has_no_range(cli_main) -> None:
    rc, out, _ = cli_main("simulate", "--aero", "constant", "--cd", "0.508", "--cl", "0", "--json")
    assert rc == 0
    d = json.loads(out)
    assert d["validity"]["in_range"] is True and d["validity"]["time_outside"] == 0.0
    assert d["validity"]["speed_range"] is None


def test_explicit_options_override_the_preset(cli_main) -> None:
    rc, out, _ = cli_main(*GH_ARGS, "--mass", "0.06", "--contact", "surface", "--density", "1.2", "--json")
    assert rc == 0
    d = json.loads(out)
    r = spinflight.simulate(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM, mass=0.06,
                            contact="surface", density=1.2)
    assert d["landing"]["x"] == r.landing.x and d["landing"]["t"] == r.landing.t
    assert d["landing"]["z"] == pytest.approx(0.0315, abs=1e-15)
    assert d["parameters"]["mass"] == 0.06 and d["parameters"]["diameter"] == 0.063


def test_cli_options_reach_the_model(cli_main) -> None:
    """Every launch/ball/aero/court option: the CLI result equals the same keywords in Python."""
    args = ["--speed", "24", "--angle", "11", "--height", "1.1", "--spin", "1500", "--azimuth", "8",
            "--wind=-3,2,0.5", "--spin-axis", "0.2,1,0.3", "--mass", "0.058", "--diameter", "0.066",
            "--density", "1.2", "--gravity", "9.8", "--stepanek-k", "22.053", "--cd-scale", "1.05",
            "--cl-scale", "0.95", "--net-x", "11", "--net-height", "1.0", "--baseline-x", "24",
            "--method", "rk4", "--step", "0.002"]
    rc, out, err = cli_main("simulate", *args, "--json")
    assert rc == 0, err
    d = json.loads(out)
    r = spinflight.simulate(speed=24, angle=11, height=1.1, spin=1500, azimuth=8, wind=(-3, 2, 0.5),
                            spin_axis=(0.2, 1, 0.3), mass=0.058, diameter=0.066, density=1.2,
                            gravity=9.8, stepanek_k=22.053, cd_scale=1.05, cl_scale=0.95, net_x=11,
                            net_height=1.0, baseline_x=24, method="rk4", step=0.002)
    assert d["landing"] == r.landing.to_dict()
    assert d["net"]["clearance"] == r.net.clearance and d["step"] == 0.002


def test_summary_without_json(cli_main) -> None:
    rc, out, err = cli_main(*GH_ARGS)
    assert rc == 0 and err == ""
    r = spinflight.simulate(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM)
    assert f"x = {r.landing.x:.6f} m" in out
    assert "outside the Stepanek fit range" in out


def test_csv_samples_end_at_the_landing(tmp_path: Path, spinflight_cli) -> None:
    path = tmp_path / "flight.csv"
    p = spinflight_cli(*GH_ARGS, "--method", "rk4", "--csv", str(path), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, data = rows[0], [[float(v) for v in row] for row in rows[1:]]
    assert len(header) == 9 and header[0].startswith("t") and header[3].startswith("z")
    assert all(len(row) == 9 for row in data)
    assert len(data) == d["steps"] + 1  # launch plus one row per step
    t, x, y, z, vx, vy, vz, cd, cl = data[-1]
    land = d["landing"]
    assert t == pytest.approx(land["t"], rel=1e-8)
    for got, key in ((x, "x"), (y, "y"), (z, "z"), (vx, "vx"), (vy, "vy"), (vz, "vz")):
        assert got == pytest.approx(land[key], rel=1e-11, abs=1e-12), key
    assert data[0][:4] == [0.0, 0.0, 0.0, 1.0]
    assert all(b[0] > a[0] for a, b in zip(data, data[1:]))
    # The coefficients written are Stepanek's at the sample's air speed.
    w = 20.0
    v = math.sqrt(vx * vx + vy * vy + vz * vz)
    assert cd == pytest.approx(0.508 + (22.503 + 4.196 * (v / w) ** 2.5) ** -0.4, rel=1e-8)
    assert cl == pytest.approx(1.0 / (2.022 + 0.981 * v / w), rel=1e-8)


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    assert data[12:16] == b"IHDR"
    assert data[-8:-4] == b"IEND"
    return struct.unpack(">II", data[16:24])


def test_plot_writes_a_png(tmp_path: Path, spinflight_cli) -> None:
    path = tmp_path / "flight.png"
    p = spinflight_cli("simulate", "--speed", "26", "--angle", "10", "--spin", "3200", "--plot", str(path))
    assert p.returncode == 0, p.stderr
    assert path.stat().st_size > 1000
    w, h = _png_size(path)
    assert w > 200 and h > 100
    assert f"wrote figure to {path}" in p.stdout


def test_plot_in_process_with_json(tmp_path: Path, cli_main) -> None:
    path = tmp_path / "gh.png"
    rc, out, err = cli_main(*GH_ARGS, "--plot", str(path), "--json")
    assert rc == 0 and err == ""
    json.loads(out)  # the figure does not add anything to stdout
    assert path.stat().st_size > 1000
    _png_size(path)
    import matplotlib.image

    img = matplotlib.image.imread(str(path))
    assert img.ndim == 3 and img.shape[0] > 100 and img.std() > 0.01  # not a blank canvas


def test_version(spinflight_cli) -> None:
    p = spinflight_cli("--version")
    assert p.returncode == 0 and spinflight.__version__ in p.stdout


def test_cli_runs_as_a_module() -> None:
    """``python -m spinflight.cli`` is the same command as the entry point."""
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "spinflight.cli", *GH_ARGS, "--json"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    r = spinflight.simulate(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM)
    assert json.loads(p.stdout)["landing"]["x"] == r.landing.x
