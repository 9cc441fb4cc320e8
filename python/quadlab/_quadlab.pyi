# Type stubs of the compiled module quadlab._quadlab (crates/python). The
# documented API is quadlab/__init__.py, which validates and converts the
# arguments before calling these.
from typing import Any, Mapping, Optional, Tuple

import numpy as np
from numpy.typing import NDArray

__version__: str
STATES: Tuple[str, ...]
INPUTS: Tuple[str, ...]

def riccati(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    q: NDArray[np.float64],
    r: NDArray[np.float64],
    n: Optional[NDArray[np.float64]],
    discrete: bool,
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]: ...
def paper_system(
    q_order: str,
) -> Tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]
]: ...
def step_info(
    t: NDArray[np.float64],
    y: NDArray[np.float64],
    final_value: Optional[float],
    settling_threshold: float,
    rise_lo: float,
    rise_hi: float,
    interpolate: bool,
) -> dict[str, float]: ...
def margins(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    c: NDArray[np.float64],
    d: NDArray[np.float64],
    dt: Optional[float],
    skew: float,
) -> str: ...
def simulate(
    scenario: str,
    is_dict: bool,
    controller: Optional[str],
    plant: Optional[str],
    overrides: Optional[Mapping[str, Any]],
) -> Tuple[dict[str, NDArray[np.float64]], str, str]: ...
def sweep(config: str, is_dict: bool, out: str, threads: Optional[int]) -> str: ...
def tune(spec: str, is_dict: bool, out: str, threads: Optional[int]) -> Tuple[str, str]: ...
def paper(out: str) -> Tuple[str, list[str]]: ...
