"""A tour of the Python API: one shot, the paper's A/B comparison, Table 2, a batch and the FMU.

    python examples/quickstart.py            (writes quickstart_shot.png next to where it runs)
"""

from __future__ import annotations

import numpy as np

import spinflight
from spinflight.plotting import plot_trajectories

# One shot with the paper's setup (RK4, h = 1 ms, as in the paper) and its no-spin twin.
shot = spinflight.simulate(preset="paper", speed=26, angle=10, spin=3200, method="rk4", step=0.001)
flat = spinflight.simulate_no_spin(preset="paper", speed=26, angle=10, method="rk4", step=0.001)
print(f"3200 rpm topspin lands at {shot.landing.x:.3f} m after {shot.landing.t:.3f} s, "
      f"clearing the net by {shot.net.clearance:.3f} m")
baseline = shot.parameters["baseline_x"]
print(f"without spin it lands at {flat.landing.x:.3f} m ({'long' if flat.landing.x > baseline else 'in'})")
print(f"validity: {shot.validity.describe()}")
plot_trajectories([("3200 rpm", shot), ("no spin", flat)], "quickstart_shot.png", title="26 m/s at 10 deg")

# The paper's Table 2: how spin widens the windows of speed and angle that land in the court.
table = spinflight.window_table("paper", spins=[0, 1400, 3200])
for row in table.rows:
    print(f"{row.spin:6.0f} rpm: speed window {row.speed_window:.3f} m/s "
          f"({row.speed_window_gain_pct:+.1f} %), angle window {row.angle_window:.3f} deg "
          f"({row.angle_window_gain_pct:+.1f} %)")

# A batch: 100 000 launches with random errors around a nominal shot, on all cores.
rng = np.random.default_rng(0)
n = 100_000
batch = spinflight.simulate_batch(
    preset="paper",
    speed=rng.normal(24.0, 0.5, n),
    angle=rng.normal(12.0, 1.0, n),
    spin=rng.normal(2600.0, 200.0, n),
)
outcome = spinflight.admissible.classify(batch)  # in / net / long for every launch
good = outcome == spinflight.admissible.IN
print(f"{good.mean():.1%} of {n} noisy shots are good ({batch.threads} threads)")

# The FMU of the same core, ready for a system simulator.
print(f"FMU: {spinflight.fmu.path()} (GUID {spinflight.fmu.guid()})")
