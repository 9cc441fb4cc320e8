"""quadlab: design, simulate and compare quadrotor controllers from Python.

The solvers and the flight engine are quadlab's Rust crates (the same code
as the ``quadlab`` command line); this package gives them numpy arrays in
and out and python-control's names and argument order:

====================  ===============================  =====================
quadlab               python-control                   MATLAB
====================  ===============================  =====================
``lqr``               ``control.lqr``                  ``lqr``
``dlqr``              ``control.dlqr``                 ``dlqr``
``care``              ``control.care`` (X only)        ``icare`` / ``care``
``dare``              ``control.dare`` (X only)        ``idare`` / ``dare``
``step_info``         ``control.step_info``            ``stepinfo``
``margins``           ``control.stability_margins``,   ``allmargin``,
                      ``control.disk_margins``         ``diskmargin``
``simulate``          --                               --
``sweep``, ``paper``  --                               --
====================  ===============================  =====================

Errors: bad input raises ``ValueError`` with the one-line message the
command line prints for the same mistake; anything unexpected (including a
Rust panic) raises ``RuntimeError``. ``simulate``, ``sweep`` and ``paper``
release the GIL and can be interrupted with Ctrl-C (``KeyboardInterrupt``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _quadlab

__version__: str = _quadlab.__version__

__all__ = [
    "lqr",
    "dlqr",
    "care",
    "dare",
    "paper_system",
    "STATES",
    "INPUTS",
    "step_info",
    "margins",
    "simulate",
    "sweep",
    "tune",
    "paper",
]

PathLike = Union[str, "os.PathLike[str]"]

#: State names in the model's (eq. 13) order: the columns of a paper ``K``.
STATES: Tuple[str, ...] = _quadlab.STATES
#: Input names: the rows of a paper ``K`` (thrust and the three torques).
INPUTS: Tuple[str, ...] = _quadlab.INPUTS


def _matrix(x: ArrayLike) -> NDArray[np.float64]:
    """A float64, C-ordered 2-D array; scalars become 1x1 and 1-D arrays a
    row, as python-control's ``_ssmatrix`` does."""
    a = np.atleast_2d(np.asarray(x, dtype=np.float64))
    if a.ndim != 2:
        raise ValueError(f"a matrix must be 2-D, got an array of shape {a.shape}")
    return np.ascontiguousarray(a)


def _riccati(A, B, Q, R, N, discrete):
    n = None if N is None else _matrix(N)
    return _quadlab.riccati(_matrix(A), _matrix(B), _matrix(Q), _matrix(R), n, discrete)


def lqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Continuous-time linear quadratic regulator.

    Minimizes ``∫ x'Qx + u'Ru + 2x'Nu dt`` for ``dx/dt = Ax + Bu`` with
    ``u = -K x``. Same arguments and results as python-control's
    ``control.lqr(A, B, Q, R, N)`` and MATLAB's ``[K, S, P] = lqr(A, B, Q,
    R, N)``.

    Returns ``(K, P, E)``: the gain (m×n), the stabilizing solution of the
    CARE (n×n) and the closed-loop eigenvalues of ``A - B K`` (complex,
    sorted by real part, then imaginary part, as ``quadlab lqr`` lists them;
    python-control leaves them unsorted).

    Raises ``ValueError`` for mis-shaped or non-finite matrices, ``R`` not
    positive definite, or a problem with no stabilizing solution (the
    message names the matrix, as ``quadlab lqr --system`` does).
    """
    return _riccati(A, B, Q, R, N, False)


def dlqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Discrete-time linear quadratic regulator for ``x[k+1] = A x[k] + B u[k]``.

    Same arguments and results as python-control's ``control.dlqr(A, B, Q,
    R, N)`` and MATLAB's ``dlqr``: ``(K, P, E)`` with ``E`` the eigenvalues of
    ``A - B K`` (sorted by real part, then imaginary part). ``A`` and ``B`` are already
    discrete; for a sampled continuous plant discretize first (``quadlab lqr
    --discrete T`` does that with a zero-order hold).
    """
    return _riccati(A, B, Q, R, N, True)


def care(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None
) -> NDArray[np.float64]:
    """Stabilizing solution ``P`` of ``A'P + PA - (PB + N) R⁻¹ (B'P + N') + Q = 0``.

    python-control: ``control.care(A, B, Q, R, N)[0]``; SciPy:
    ``scipy.linalg.solve_continuous_are(A, B, Q, R, s=N)``; MATLAB: ``icare``.
    """
    return _riccati(A, B, Q, R, N, False)[1]


def dare(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = None
) -> NDArray[np.float64]:
    """Stabilizing solution ``P`` of
    ``A'PA - P - (A'PB + N)(R + B'PB)⁻¹(B'PA + N') + Q = 0``.

    python-control: ``control.dare(A, B, Q, R, N)[0]``; SciPy:
    ``scipy.linalg.solve_discrete_are(A, B, Q, R, s=N)``; MATLAB: ``idare``.
    """
    return _riccati(A, B, Q, R, N, True)[1]


def paper_system(q_order: str = "paper_a") -> dict:
    """The paper's LQR problem, as ``quadlab lqr --preset paper [--q-order
    ORDER]`` designs it: ``{"A", "B", "Q", "R"}`` of the hover linearization
    of the Table I parameters (states :data:`STATES`, inputs
    :data:`INPUTS`) with the weights of eqs. (25)–(26).

    ``q_order`` says how the printed Q diagonal maps to the states:
    ``"paper_a"`` (the order of the paper's A matrix, the default) or
    ``"eq13"``. ``quadlab.lqr(**quadlab.paper_system())`` is the paper's gain;
    python-control: ``control.lqr(A, B, Q, R)`` on the same matrices.
    """
    A, B, Q, R = _quadlab.paper_system(q_order)
    return {"A": A, "B": B, "Q": Q, "R": R}


def _vector(x: ArrayLike, name: str) -> NDArray[np.float64]:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        a = np.squeeze(a)
    if a.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of samples, got shape {a.shape}")
    return np.ascontiguousarray(a)


def step_info(
    y: ArrayLike,
    t: ArrayLike,
    final_value: Optional[float] = None,
    settling_threshold: float = 0.02,
    rise_time_limits: Tuple[float, float] = (0.1, 0.9),
    *,
    interpolate: bool = True,
) -> dict:
    """Step-response characteristics of a sampled response ``y(t)``.

    python-control: ``control.step_info(y, T=t, yfinal=final_value,
    SettlingTimeThreshold=settling_threshold, RiseTimeLimits=...)``; MATLAB:
    ``stepinfo(y, t, yfinal)``. Returns python-control's keys: ``RiseTime``,
    ``SettlingTime``, ``SettlingMin``, ``SettlingMax``, ``Overshoot``,
    ``Undershoot`` (percent), ``Peak``, ``PeakTime``, ``SteadyStateValue``.

    Definitions (quadlab-signal's, identical to python-control's for a
    response that starts at 0 when ``interpolate=False``):

    * everything is measured from the first sample ``y[0]``, so a step from
      hover at a non-zero altitude, and a negative step, work unchanged;
      python-control measures from 0;
    * ``final_value`` defaults to the last sample; pass the reference to
      detect a response that never settles (``SettlingTime`` is then nan);
    * rise and settling times are interpolated between samples (MATLAB) by
      default; ``interpolate=False`` takes the sample times, as
      python-control does;
    * ``Peak`` is ``|y|`` where ``|y - y[0]|`` is largest (python-control:
      ``max |y|``, the same when ``y[0] = 0``);
    * a figure that does not exist (the response never reaches a rise
      limit, or never settles) is ``nan`` where python-control raises.

    Raises ``ValueError`` for mismatched lengths, fewer than two samples,
    non-increasing time, non-finite samples, options out of range, or a
    zero step (``final_value == y[0]``), with ``quadlab stepinfo``'s message.
    """
    lo, hi = rise_time_limits
    return _quadlab.step_info(
        _vector(t, "t"),
        _vector(y, "y"),
        None if final_value is None else float(final_value),
        float(settling_threshold),
        float(lo),
        float(hi),
        bool(interpolate),
    )


def margins(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    D: ArrayLike,
    dt: Optional[float] = None,
    *,
    skew: float = 0.0,
) -> dict:
    """Gain, phase, delay and disk margins of the loop ``L = C (sI - A)⁻¹ B + D``.

    The loop is square (as many outputs as inputs) and closed with negative
    unit feedback; ``dt`` (seconds) makes it a discrete loop. Returns the
    object ``quadlab margins --system FILE --json`` prints (with ``system``
    = ``"arrays"``): per channel (loop at a time, the others closed) the
    classical margins and every crossing, the disk margin of skew ``skew``,
    and the multiloop disk margin. A margin that does not exist, or is
    infinite, is ``None``.

    python-control: ``control.stability_margins(L)`` (SISO: ``gm``, ``pm``,
    ``wcg``, ``wcp``) and ``control.disk_margins(L, omega, skew)``; MATLAB:
    ``allmargin(L)``, ``diskmargin(L)`` and ``diskmargin(L, skew)``-style
    options.
    """
    return json.loads(
        _quadlab.margins(
            _matrix(A),
            _matrix(B),
            _matrix(C),
            _matrix(D),
            None if dt is None else float(dt),
            float(skew),
        )
    )


def _source(x: Union[PathLike, Mapping[str, Any]], what: str) -> Tuple[str, bool]:
    """``(text, is_dict)``: a path or name as a string, or a dict as JSON."""
    if isinstance(x, Mapping):
        try:
            return json.dumps(x, allow_nan=False), True
        except (TypeError, ValueError) as e:
            raise ValueError(f"{what} dict: {e}") from None
    if isinstance(x, (str, os.PathLike)):
        return os.fspath(x), False
    raise ValueError(f"{what} must be a preset name, a path or a dict, not {type(x).__name__}")


def simulate(
    scenario: Union[PathLike, Mapping[str, Any]],
    controller: Optional[str] = None,
    plant: Optional[str] = None,
    **overrides: Any,
) -> dict:
    """Fly one scenario, as ``quadlab run SCENARIO [--controller C] [--plant P]``.

    ``scenario`` is a preset name (``paper-case1``, ``paper-case2``,
    ``paper-case3``), a path to a scenario TOML file, or a dict with the
    file's keys (it is written out as TOML and read by the same parser, so
    validation and messages are the file's, with origin ``scenario dict``).
    ``controller`` flies that registry controller with its default options,
    ``plant`` is ``"linear"`` or ``"nonlinear"``. ``overrides`` are applied
    like a sweep's ``[base]`` table: ``dt``, ``control_period``,
    ``duration``, ``log_every``, ``motor_time_constant``,
    ``actuator_limits``, ``seed`` (a new ``dt`` is also the control period
    unless one is given).

    Returns a dict of numpy arrays keyed by the trajectory CSV's column names
    without units (``t``, ``x`` ... ``r``, ``x_ref`` ... ``psi_ref``, ``u1``
    ... ``u4``, ``omega1`` ... ``omega4``; the same numbers, bit for bit, as
    ``trajectory.csv``), plus ``status`` (the status line, ``"completed"`` or
    ``"diverged at t = ... s: ..."``) and ``metrics`` (the ``metrics.json``
    content as a dict). No file is written.

    A flight cannot be stopped half-way: Ctrl-C raises ``KeyboardInterrupt``
    at once and the flight finishes on its worker thread in the background,
    its result dropped.
    """
    text, is_dict = _source(scenario, "scenario")
    data, status, metrics = _quadlab.simulate(text, is_dict, controller, plant, overrides)
    out: dict = dict(data)
    out["status"] = status
    out["metrics"] = json.loads(metrics)
    return out


def sweep(
    config: Union[PathLike, Mapping[str, Any]],
    out: PathLike,
    threads: Optional[int] = None,
) -> dict:
    """Run (or resume) a Monte Carlo sweep, as ``quadlab sweep CONFIG --out OUT
    [--threads T]``: the same ``flights.csv``, ``summary.json``,
    ``sweep.json`` and figures in ``out``. Returns ``summary.json`` as a dict.

    ``config`` is a sweep TOML path, or a dict with its keys (a relative
    ``base.scenario`` path is then taken from the current directory).
    ``threads`` defaults to the available cores. Ctrl-C stops the sweep
    within one flight per thread and raises ``KeyboardInterrupt``; the
    flights done are kept, and calling ``sweep`` again with the same ``out``
    resumes.
    """
    text, is_dict = _source(config, "sweep config")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)):
        raise ValueError(f"--threads {threads!r}: allowed: an integer >= 1")
    if threads is not None and threads < 0:
        raise ValueError(f"--threads {threads}: allowed: an integer >= 1")
    return json.loads(_quadlab.sweep(text, is_dict, os.fspath(out), threads))


def tune(
    spec: Union[PathLike, Mapping[str, Any]],
    out: PathLike,
    threads: Optional[int] = None,
) -> dict:
    """Tune a controller, as ``quadlab tune SPEC --out OUT [--threads T]``:
    the same ``controller.toml``, ``tuning.json`` and reports in ``out``;
    calling it again with the same ``out`` resumes from its checkpoint.

    ``spec`` is a tuning spec TOML path (``tuning/*.toml``), or a dict with
    its keys (relative scenario paths are then taken from the current
    directory). The result does not depend on ``threads`` (default: the
    available cores).

    Returns ``tuning.json`` as a dict — ``final_parameters``,
    ``generations`` (each generation's ``best`` and ``median`` cost),
    ``start`` and ``tuned`` evaluations, ``evaluations`` (the same on every
    run: no wall time is recorded) — plus ``controller``, the
    tuned ``[controller]`` table as a dict, which flies as the
    ``controller`` key of a scenario dict given to :func:`simulate`.
    Ctrl-C raises ``KeyboardInterrupt`` at once; the tuning finishes on its
    worker thread in the background.
    """
    text, is_dict = _source(spec, "tuning spec")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int)):
        raise ValueError(f"--threads {threads!r}: allowed: an integer >= 1")
    if threads is not None and threads < 0:
        raise ValueError(f"--threads {threads}: allowed: an integer >= 1")
    record, controller = _quadlab.tune(text, is_dict, os.fspath(out), threads)
    result: dict = json.loads(record)
    result["controller"] = json.loads(controller)
    return result


def paper(out: PathLike) -> dict:
    """The whole paper reproduction, as ``quadlab paper --out OUT``: every
    case, controller and plant flown, figures, ``report.md``,
    ``report.html`` and ``metrics.json`` written to ``out``.

    Returns ``metrics.json`` as a dict (``settings``, ``runs``, ``claims``
    with their verdicts, ``gains``, ``update_cost_ns``, ``sampled_data``)
    plus ``files``, the paths written. Ctrl-C during the flights raises
    ``KeyboardInterrupt`` and writes nothing.
    """
    metrics, files = _quadlab.paper(os.fspath(out))
    result: dict = json.loads(metrics)
    result["files"] = files
    return result
