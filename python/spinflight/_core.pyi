"""Type stubs for spinflight._core, the pybind11 module over the C++ core (bindings/*.cpp).

Units are SI except where a parameter's row in ``parameter_table()`` says otherwise (launch and
azimuth angles in degrees, spin in rpm). States are ``(x, y, z, vx, vy, vz)``.
"""

from collections.abc import Callable, Sequence
from typing import Any, Literal, SupportsFloat, SupportsIndex, SupportsInt, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

_Float = SupportsFloat | SupportsIndex
_Int = SupportsInt | SupportsIndex
_Array = npt.NDArray[np.float64]

#: A located event: (t, x, y, z, vx, vy, vz), or None when it did not happen.
_EventTuple = tuple[float, float, float, float, float, float, float]

_Status = Literal["in_flight", "landed", "max_time_reached", "step_size_too_small", "invalid_input"]

class _ParameterRow(TypedDict):
    name: str
    unit: str
    description: str
    min: float
    max: float
    min_inclusive: bool
    max_inclusive: bool

class _ValidityDict(TypedDict):
    bounded: bool
    in_range: bool
    time_outside: float
    first_exit: float  # NaN when the flight never left the range
    speed_min: float
    speed_max: float
    spin_rpm: float
    spin_in_range: bool
    speed_range: tuple[float, float] | None  # None for a model without a fitted range
    spin_range: tuple[float, float] | None

class _FlightDict(TypedDict):
    status: _Status
    message: str
    steps: int
    rhs_evaluations: int
    t: _Array  # (n,)
    y: _Array  # (n, 6)
    cd: _Array  # (n,)
    cl: _Array  # (n,)
    landing: _EventTuple | None
    apex: _EventTuple | None
    net: _EventTuple | None
    net_clearance: float  # NaN when the net plane was not reached
    validity: _ValidityDict
    # (plane index, t, x, y, z, vx, vy, vz, direction +1/-1) for each crossing, in time order
    crossings: list[tuple[int, float, float, float, float, float, float, float, int]]

class _BatchDict(TypedDict, total=False):
    landing_t: _Array
    landing_x: _Array
    landing_y: _Array
    landing_z: _Array
    landing_vx: _Array
    landing_vy: _Array
    landing_vz: _Array
    apex_t: _Array
    apex_x: _Array
    apex_y: _Array
    apex_z: _Array
    net_t: _Array
    net_y: _Array
    net_z: _Array
    net_clearance: _Array
    time_outside: _Array
    status: npt.NDArray[np.int8]
    steps: npt.NDArray[np.int32]
    in_range: npt.NDArray[np.uint8]
    errors: list[tuple[int, str]]  # (row, reason) for rows whose parameters were rejected
    threads: int
    samples: _Array  # (rows, len(sample_times), 6), only when sample_times is given

class Scenario:
    """One flight's parameters: ball, air, coefficient model, launch, court and solver."""

    def __init__(self) -> None: ...
    @staticmethod
    def preset(name: str) -> Scenario: ...
    def set(self, name: str, value: _Float) -> None: ...
    def get(self, name: str) -> float: ...
    def set_choice(self, name: str, value: str) -> None: ...
    def get_choice(self, arg0: str, /) -> str: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, float | str]: ...
    def copy(self) -> Scenario: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, arg0: dict, /) -> Scenario: ...

class FlightStepper:
    """Step-by-step integration of one flight with events located inside each step."""

    def __init__(self, scenario: Scenario, t_start: _Float = 0.0) -> None: ...
    def step(self) -> None: ...
    def advance_to(self, t: _Float) -> None: ...
    def run(self) -> None: ...
    def state_at(self, arg0: _Float, /) -> _Array: ...
    def set_wind(self, arg0: npt.ArrayLike, /) -> None: ...
    @property
    def finished(self) -> bool: ...
    @property
    def t(self) -> float: ...
    @property
    def t_prev(self) -> float: ...
    @property
    def y(self) -> _Array: ...
    @property
    def steps(self) -> int: ...
    @property
    def status(self) -> _Status: ...
    @property
    def landing(self) -> _EventTuple | None: ...

def parameter_table() -> list[_ParameterRow]: ...
def choices(name: str) -> list[str]: ...
def presets() -> list[tuple[str, str]]: ...
def check_parameter(name: str, value: _Float) -> None: ...
def simulate(
    scenario: Scenario,
    output_step: _Float = 0.0,
    planes: Sequence[tuple[npt.ArrayLike, npt.ArrayLike]] = ...,
) -> _FlightDict: ...
def stepanek(speed: _Float, surface_speed: _Float, k: _Float = 22.503) -> tuple[float, float]: ...
def derivative(scenario: Scenario, state: npt.ArrayLike, t: _Float = 0.0) -> _Array: ...
def spin_vector(arg0: Scenario, /) -> _Array: ...
def initial_state(arg0: Scenario, /) -> _Array: ...
def simulate_batch(
    scenario: Scenario,
    columns: dict[str, Any],  # name -> 1-D array (length 1 or rows)
    threads: _Int = 0,
    sample_times: npt.ArrayLike | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> _BatchDict: ...
def time_rhs(scenario: Scenario, evaluations: _Int = 1000000) -> float: ...
def time_rhs_lanes(scenario: Scenario, evaluations: _Int = 1000000) -> float: ...
def time_simulate(scenario: Scenario, calls: _Int = 1000) -> float: ...
def lanes_instruction_set() -> str: ...
def set_lanes_instruction_set(name: str) -> None: ...

class Flight:
    """One flight's core result; the values of _FlightDict are made on access."""

    def __getitem__(self, key: str) -> Any: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def landed(self) -> bool: ...

def scenario_from(preset: str | None, params: dict[str, Any]) -> Scenario | None: ...
# A Flight when the ball landed, else the words for how the flight ended.
def fly(scenario: Scenario) -> Flight | str: ...
def fly_from(
    preset: str | None, params: dict[str, Any], watched: frozenset[str] | None = None
) -> Flight | str | None: ...  # NotImplemented when a name in watched was given
def fly_launch(
    scenario: Scenario,
    speed: _Float | None = None,
    angle: _Float | None = None,
    spin: _Float | None = None,
    azimuth: _Float | None = None,
    height: _Float | None = None,
    validated: bool = False,
) -> Flight | str: ...
