"""Per-point weights in fits, from a quality column (an error as 1/error^2, a camera count as the
count) or given, checked against an independent weighted least squares: scipy's curve_fit with
``sigma`` on the same equations (the model's positions minus the data), its covariance scaled by
the weighted residuals (``absolute_sigma=False``), and against the spread of repeated noisy
draws. The flight is a planar scipy DOP853 solution (tests/python/reference_3d.py) of the
`paper` ball with topspin; every seventh point is eight times noisier and says so in its
``sigma`` column, as a stereo tool's residual does."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import curve_fit

from reference_3d import launch_state, rhs, topspin_vector
from spinflight.cli import main
from spinflight.tracking import fit, parse_flight
from spinflight.tracking.model import model_states

RATE = 120.0
SPEED, ANGLE, HEIGHT, SPIN = 15.0, 10.0, 1.0, 2000.0
T_START = 0.02  # s after launch: the first point (the fit's t0 is free)
N = 60
_t = T_START + np.arange(N) / RATE
_sol = solve_ivp(rhs(topspin_vector(SPIN, 0.0)), (0.0, _t[-1]), launch_state(SPEED, ANGLE, 0.0, HEIGHT),
                 method="DOP853", rtol=1e-12, atol=1e-12, t_eval=_t)
T, X, Z = _t, _sol.y[0], _sol.y[2]
SPEED_FIRST = float(np.hypot(_sol.y[3, 0], _sol.y[5, 0]))  # at the first point, where x0 is estimated
SIGMA = np.where(np.arange(N) % 7 == 3, 4e-3, 0.5e-3)  # m
FREE = ["speed", "angle", "height", "t0", "spin"]


def _table(seed: int, quality: str = "sigma (mm)", values=None) -> str:
    rng = np.random.default_rng(seed)
    x = X + rng.normal(size=N) * SIGMA
    z = Z + rng.normal(size=N) * SIGMA
    q = SIGMA * 1000.0 if values is None else values
    rows = "".join(f"{t:.6f},{a:.7f},{b:.7f},{c:g}\n" for t, a, b, c in zip(T, x, z, q))
    return f"t (s),x (m),z (m),{quality}\n" + rows


def test_weighted_fit_matches_curve_fit_with_sigma():
    f = parse_flight(_table(1))
    r = fit(f, FREE, "paper", weights="sigma", start={"x0": 0.0}, propagate=False)

    def model(_, speed, angle, height, t0, spin):  # x then z at the data's times
        full = model_states(f.t - t0, "paper", ground=None, speed=speed, angle=angle, height=height, spin=spin,
                            azimuth=0.0).full[0]
        return np.concatenate([full[:, 0], full[:, 2]])

    p0 = [r.value(k) * (1.001 if k != "t0" else 1.0) for k in FREE]
    popt, pcov = curve_fit(model, None, np.concatenate([f.x, f.z]), p0=p0,
                           sigma=np.tile(SIGMA, 2), absolute_sigma=False, xtol=1e-12, ftol=1e-12)
    sd = np.sqrt(np.diag(pcov))
    # the same minimum, to 1/200 of a standard error (the optimizers' tolerance on a flat minimum)
    assert np.all(np.abs(np.array([r.value(k) for k in FREE]) - popt) < 5e-3 * sd)
    np.testing.assert_allclose([r.stderr(k) for k in FREE], sd, rtol=1e-2)
    assert r.weights == "1/sigma^2 (column 'sigma (mm)')"
    # the unweighted fit of the same points reports (and has) larger errors
    u = fit(f, FREE, "paper", start={"x0": 0.0}, propagate=False)
    assert u.stderr("speed") > 1.5 * r.stderr("speed") and u.weights is None


def test_weighted_standard_errors_match_the_spread_of_repeated_draws():
    # default fit: x0 held at the data's estimate, its uncertainty propagated (weighted noise)
    z_w, e_w, e_u = [], [], []
    for seed in range(20):
        f = parse_flight(_table(100 + seed))
        w = fit(f, FREE, "paper", weights="sigma")
        u = fit(f, FREE, "paper")
        z_w.append((w.value("speed") - SPEED_FIRST) / w.stderr("speed"))
        e_w.append(w.value("speed") - SPEED_FIRST)
        e_u.append(u.value("speed") - SPEED_FIRST)
    assert 0.55 < float(np.std(z_w)) < 1.6 and abs(float(np.mean(z_w))) < 0.8
    assert float(np.std(e_w)) < 0.75 * float(np.std(e_u))


def test_camera_counts_weigh_as_the_count():
    counts = np.where(np.arange(N) % 7 == 3, 2, 6)
    f = parse_flight(_table(7, quality="ncams", values=counts))
    a = fit(f, FREE, "paper", weights="ncams", start={"x0": 0.0}, propagate=False)
    b = fit(f, FREE, "paper", weights=counts.astype(float), start={"x0": 0.0}, propagate=False)
    np.testing.assert_allclose([a.value(k) for k in FREE], [b.value(k) for k in FREE], rtol=1e-9)
    np.testing.assert_allclose(a.covariance, b.covariance, rtol=1e-6)
    assert "sigma ~ 1/sqrt(count)" in a.weights


@pytest.mark.parametrize("quality, values, message", [
    ("score", np.full(N, 0.9), r"a confidence or score says nothing about the size of a point's error"),
    ("residual", np.where(np.arange(N) == 9, 0.0, 1.0), r"t = 0.095 s, line 11 has residual = 0 \(1 such points\)"),
    ("ncams", np.where(np.arange(N) == 2, 0, 3), r"has ncams = 0 .*value >= 1"),
])
def test_weights_that_cannot_weigh_are_refused(quality, values, message):
    f = parse_flight(_table(3, quality=quality, values=values))
    with pytest.raises(ValueError, match=message):
        fit(f, FREE, "paper", weights=quality)


def test_missing_quality_and_bad_arrays_are_refused():
    f = parse_flight(_table(3))
    with pytest.raises(ValueError, match=r"no quality column 'residual'; quality columns: 'sigma \(mm\)'"):
        fit(f, FREE, "paper", weights="residual")
    with pytest.raises(ValueError, match=r"weights must be one number per point \(60\), got shape \(59,\)"):
        fit(f, FREE, "paper", weights=np.ones(N - 1))
    with pytest.raises(ValueError, match=r"weights\[4\] = nan .* finite and > 0"):
        fit(f, FREE, "paper", weights=np.where(np.arange(N) == 4, np.nan, 1.0))


def test_weight_in_the_cli(tmp_path, capsys):
    path = tmp_path / "stereo.csv"
    path.write_text(_table(5))
    assert main(["fit", str(path), "--free", "speed,angle,height,t0,spin", "--weight", "sigma", "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["weights"] == "1/sigma^2 (column 'sigma (mm)')" and out["weighted_rms"] > 0
    assert main(["fit", str(path), "--free", "speed,angle,height,t0,spin", "--weight", "sigma"]) == 0
    assert "weights   1/sigma^2 (column 'sigma (mm)'); weighted rms" in capsys.readouterr().out
    assert main(["fit", str(path), "--weight", "cameras"]) == 2
    err = capsys.readouterr().err
    assert "no quality column 'cameras'" in err and "Traceback" not in err
