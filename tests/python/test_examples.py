"""The example scripts run as a user would run them, and say what they claim."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(script: str, cwd: Path, *args: str) -> str:
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_quickstart(tmp_path: Path) -> None:
    out = run("quickstart.py", tmp_path)
    assert "3200 rpm topspin lands at 16.654 m" in out
    assert "(+50.8 %)" in out and "(+95.0 %)" in out
    assert (tmp_path / "quickstart_shot.png").stat().st_size > 10_000


def test_validate_flights(tmp_path: Path) -> None:
    out = run("validate_flights.py", tmp_path, "--plot", str(tmp_path))
    assert "synthetic" in out.lower()
    assert any(p.suffix == ".png" for p in tmp_path.iterdir())
