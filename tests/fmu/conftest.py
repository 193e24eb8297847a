"""Fixtures for the FMU tests: the installed FMU (what users get) and its description."""

from __future__ import annotations

from pathlib import Path

import pytest

import spinflight.fmu


@pytest.fixture(scope="session")
def fmu_file() -> Path:
    """The FMU users get: the one inside the installed package."""
    return spinflight.fmu.path()


@pytest.fixture(scope="session")
def unzipped(fmu_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    import fmpy

    return Path(fmpy.extract(str(fmu_file), unzipdir=str(tmp_path_factory.mktemp("spinflight_fmu"))))


@pytest.fixture(scope="session")
def model_description(fmu_file: Path):
    import fmpy

    return fmpy.read_model_description(str(fmu_file))


@pytest.fixture(scope="session")
def vr(model_description) -> dict[str, int]:
    return {v.name: v.valueReference for v in model_description.modelVariables}
