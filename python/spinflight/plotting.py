"""Figures: trajectories over the court, drawn with matplotlib (no display needed)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def draw_court(ax: Any, params: Mapping[str, Any]) -> None:
    """Side view of the court: ground, net and both baselines (the paper's Figs. 2–3 frame)."""
    net_x, net_h, base_x = params["net_x"], params["net_height"], params["baseline_x"]
    ax.axhline(0.0, color="0.35", lw=1.0)
    ax.plot([net_x, net_x], [0.0, net_h], color="0.2", lw=2.5, solid_capstyle="butt")
    for x in (0.0, base_x):
        ax.plot([x, x], [0.0, 0.08], color="0.2", lw=2.0)
    ax.annotate("net", (net_x, net_h), textcoords="offset points", xytext=(3, 3), fontsize=8)
    ax.annotate("baseline", (base_x, 0.08), textcoords="offset points", xytext=(-20, 4), fontsize=8)
    ax.set_xlabel("x downrange (m)")
    ax.set_ylabel("z height (m)")


def plot_trajectories(
    flights: Sequence[tuple[str, Any]],
    path: str,
    title: str | None = None,
) -> None:
    """Save a side view of (label, FlightResult) pairs over the court to ``path``."""
    fig, ax = plt.subplots(figsize=(9, 4), layout="constrained")
    params = flights[0][1].parameters
    draw_court(ax, params)
    styles = ["-", "--", ":", "-."]
    for i, (label, r) in enumerate(flights):
        ax.plot(r.x, r.z, styles[i % len(styles)], lw=1.8, label=label)
        ax.plot([r.landing.x], [r.landing.z], "o", ms=4, color=ax.lines[-1].get_color())
    xmax = max(params["baseline_x"], *(r.landing.x for _, r in flights)) * 1.05
    ax.set_xlim(-0.5, xmax)
    ax.set_ylim(bottom=-0.1)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    fig.savefig(path, dpi=120)
    plt.close(fig)
