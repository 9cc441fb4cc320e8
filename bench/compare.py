#!/usr/bin/env python3
"""quadlab against SciPy / python-control and against plain C, side by side.

Run by hand, not by CI. It installs nothing.

`bench/compare.py --vs-c` (issue 15, target 1) needs only python3, cc and
cargo (no NumPy, no SciPy): it builds bench/c/flight.c with
`cc -O3 -march=native` (and a second time with -ffp-contract=off), writes
the gain of `quadlab lqr --preset paper --json` and the flight to its input,
and flies the same flight -- 0.1 x paper case 2, nonlinear (quaternion)
plant, LQR at every step, dt = 10 us, 10 s (10^6 RK4 steps), logged at
1 kHz -- with `quadlab run` and with the C program, interleaved
(`--repeats` rounds of quadlab, C, C without contraction), each a whole
process writing its log; in the same rounds both programs fly it once more
with the log off (only the first and the last state), which leaves the
flight loop and each program's fixed costs. It prints the CPU, the load,
best-of and median wall times, the ratio quadlab / C (logged against
logged, log off against log off), and the largest absolute difference of
the 12 states at the logged samples (quadlab vs each C build). Exit status
0 when the trajectories agree to 1e-9, 3 otherwise.

`bench/compare.py --vs-c-sweep` (issue 15, target 2; python3, cc, cargo)
times a whole sweep against the same C program flying its flights one
after the other on one core: `--samples` flights (default 2,000) of paper
case 1 on the nonlinear plant, DLQR (the gain of `quadlab lqr --preset
paper --discrete 0.001 --json`) at every step, dt = control period = 1 ms,
10 s, logged at 1 kHz, +-10 % mass; `quadlab sweep --threads T` (default
2, keeping no trajectory) against `flight` given the sweep's drawn masses,
interleaved for --repeats rounds. It prints the CPU, the load, wall and CPU
times, the ratio quadlab wall / C wall (target <= 0.4), and the largest
difference of the final z (C) from quadlab's (0.45 m minus its z steady-state
error); exit status 0 when they agree to 1e-9, 3 otherwise.

`bench/compare.py --paper` (issue 15, target 3) and `--sweep10k` (target 2's
second row; python3 and cargo only) time a whole command against its target
in seconds: `quadlab paper --out DIR` (<= 1.2 s), or `quadlab sweep` of the
10,000-flight PID config of docs/PERFORMANCE.md ("sweep10k.toml: the
issue-5 speed case") on --threads (default 2) (<= 5 s), --repeats
interleaved rounds, each run into a fresh folder; --baseline BIN runs a
second quadlab binary in the same rounds. It prints wall and CPU times best
and median, the ratio to the target and to the baseline, and whether every
run wrote the same bytes (each folder compared file by file with the first
run's, the baseline's runs too); exit status 0 when they all did, 3
otherwise.

Without --vs-c it compares with SciPy; set up its environment once:

    python3 -m venv ~/venvs/quadlab
    ~/venvs/quadlab/bin/pip install numpy scipy control
    ~/venvs/quadlab/bin/python bench/compare.py          # from the repository

What it does:

1. Solves the paper's 12-state CARE -- the hover linearization of
   src/model/linearization.rs at psi0 = 0 with the Table I parameters, Q of
   eq. (25) in the paper's A-matrix order [x y z vx vy vz phi theta psi p q r],
   R = diag(1, 1e-3, 1e-3, 1e-3) -- with scipy.linalg.solve_continuous_are and
   with control.lqr, timing each with timeit (best of several repeats), and
   compares P and K with `quadlab lqr --preset paper --json`. quadlab's own
   CARE time is the criterion figure of `cargo bench -p quadlab --bench sim -- "lqr
   design"` (the same call the CLI makes: CARE, K and the residual).

2. Flies one closed loop three ways: LQR with the tracking law
   U = U_hover - K (x - x_ref) on the nonlinear plant (the equations of
   src/model/dynamics.rs written out plainly, with divisions and math.sin /
   math.cos, so an independent reference rather than the same operations:
   gyroscopic term with Jr = 3.357e-5 and Omega_r from the mixer inverse,
   exact Euler kinematics, zero drag), ideal rotors, no rotor limits:
   - a straightforward NumPy RK4 loop at quadlab's step, control at every
     step and held over the RK4 stages (zero-order hold), as quadlab's engine;
   - scipy.integrate.solve_ivp (RK45, rtol 1e-10, atol 1e-12) with the control
     evaluated continuously inside the right-hand side;
   - `quadlab run FLIGHT.toml` on a temporary scenario file of the same flight.
   The flight is paper case 2's initial state [1 1 0.2 1 1 0 1 1 1 1 1 1]
   scaled by 0.1 (the full case 2 reaches the pitch singularity within
   0.3 s on the nonlinear plant with the paper's LQR), z reference 0.45 m
   (x, y and psi hold where they start, as quadlab's unset channels do),
   dt = 1e-5 s (the paper's LQR needs a control period below about 7e-5 s),
   2 s by default, logged every 100 steps (1 kHz).

It prints the times, the ratios and the largest absolute differences between
the gains and between the trajectories (all 12 states at the logged times).

With --dense it does instead the dense linear-algebra comparison of issue 15
(target 4): seeded dense random systems (A = randn(n, n)/sqrt(n) - I/2,
B = randn(n, m), Q = I, R = I; numpy's
default_rng(seed), sizes from --dense-sizes, default 96x4 and 300x30) are
written to JSON files; scipy.linalg.solve_continuous_are (timeit) and
`quadlab lqr --system FILE --json` (the whole command: CARE, residual,
eigenvalues, sampled-data check and scan, margins) and `... --no-margins` are
timed on the same files in --repeats interleaved rounds (each round runs each
once; the best of the rounds is kept, so a machine whose speed drifts during
the run slows all of them alike), with the ratio to SciPy; --baseline BIN
times a second quadlab binary (e.g. an older build) in the same rounds. Times are CPU time (SciPy:
the process's; quadlab: user + system of the child), which a machine shared
with other builds inflates far less than wall-clock time. SciPy's BLAS threads
are whatever OPENBLAS_NUM_THREADS says (printed); set it to 1 for a
one-core comparison.
"""

import argparse
import csv
import datetime
import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import timeit

# The repository: this script lives in its bench/ folder.
REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

VENV_HINT = (
    "set up the environment once with\n"
    "    python3 -m venv ~/venvs/quadlab\n"
    "    ~/venvs/quadlab/bin/pip install numpy scipy control\n"
    "and run this script with ~/venvs/quadlab/bin/python"
)


def die(msg, code=2):
    print(f"compare.py: error: {msg}", file=sys.stderr)
    sys.exit(code)


missing = []
try:
    import numpy as np
except ImportError:
    np = None
    missing.append("numpy")
try:
    import scipy
    import scipy.integrate
    import scipy.linalg
except ImportError:
    missing.append("scipy")
try:
    import control
except ImportError:
    missing.append("control")


# ---------------------------------------------------------------- the model
# Paper Table I (src/model/params.rs defaults).
MASS, ARM, KF, KM = 1.0, 0.225, 9.8e-6, 1.6e-7
IXX, IYY, IZZ, G, JR = 0.0035, 0.0035, 0.005, 9.81, 3.357e-5
# State indices, eq. (13) order.
X, Y, Z, PHI, THETA, PSI, VX, VY, VZ, P, Q, R = range(12)
PAPER_Q_DIAG = [500.0, 200.0, 1.71, 500.0, 200.0, 3.0, 10.0, 10.0, 10.0, 0.25, 10.0, 1.0]
PAPER_R_DIAG = [1.0, 1e-3, 1e-3, 1e-3]
# The paper's A-matrix order [x y z vx vy vz phi theta psi p q r] (ambiguity 2).
PAPER_A_ORDER = [X, Y, Z, VX, VY, VZ, PHI, THETA, PSI, P, Q, R]
CASE2_X0 = [1.0, 1.0, 0.2, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
Z_REF = 0.45
MAX_PITCH = math.radians(89.0)  # quadlab's default bound


def flight_reference(x0):
    """The reference of the compared flights: z steps to Z_REF, and x, y and
    psi hold where the flight starts, as a scenario's unset channels do
    (crates/quadlab/src/scenario/file.rs: a channel without a
    [reference.*] table holds its initial value); the other states'
    references are 0."""
    ref = [0.0] * 12
    ref[X], ref[Y], ref[Z], ref[PSI] = x0[X], x0[Y], Z_REF, x0[PSI]
    return ref


def hover_linearization():
    """src/model/linearization.rs at psi0 = 0, zero drag."""
    a = np.zeros((12, 12))
    for i in range(6):
        a[i, i + 6] = 1.0
    s, c = math.sin(0.0), math.cos(0.0)
    a[VX, PHI] = G * s
    a[VX, THETA] = G * c
    a[VY, PHI] = -G * c
    a[VY, THETA] = G * s
    b = np.zeros((12, 4))
    b[VZ, 0] = 1.0 / MASS
    b[P, 1] = 1.0 / IXX
    b[Q, 2] = 1.0 / IYY
    b[R, 3] = 1.0 / IZZ
    return a, b


def weights():
    q = np.zeros((12, 12))
    for k, w in enumerate(PAPER_Q_DIAG):
        q[PAPER_A_ORDER[k], PAPER_A_ORDER[k]] = w
    return q, np.diag(PAPER_R_DIAG)


def care_residual(a, b, q, r, p):
    """quadlab's relative residual (src/linalg/care.rs)."""
    pa = p @ a
    quad = p @ b @ np.linalg.solve(r, b.T @ p)
    res = pa + pa.T - quad + q
    res = 0.5 * (res + res.T)
    den = np.linalg.norm(q) + 2.0 * np.linalg.norm(pa) + np.linalg.norm(quad)
    return np.linalg.norm(res) / den


# Mixer inverse coefficients (src/model/mixer.rs): s_i = S/4 + ca a + cb b + cc c.
COEF = ((0.0, 0.5, 0.25), (-0.5, 0.0, -0.25), (0.0, -0.5, 0.25), (0.5, 0.0, -0.25))


def omega_r_of(u):
    """Omega_r = w1 - w2 + w3 - w4 from the mixer inverse (no rotor limits)."""
    s = u[0] / KF
    a = u[1] / (ARM * KF)
    b = u[2] / (ARM * KF)
    c = u[3] / KM
    w = []
    for k0, k1, k2 in COEF:
        v = s / 4.0 + k0 * a + k1 * b + k2 * c
        w.append(math.copysign(math.sqrt(abs(v)), v))
    return w[0] - w[1] + w[2] - w[3]


def derivative(x, u, omega_r):
    """src/model/dynamics.rs with zero drag and no external force/torque."""
    _, _, _, phi, th, psi, vx, vy, vz, pr, qr, rr = x.tolist()
    u1, u2, u3, u4 = u
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(th), math.cos(th)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    tth = sth / cth
    f_m = u1 / MASS
    return np.array(
        [
            vx,
            vy,
            vz,
            pr + sphi * tth * qr + cphi * tth * rr,
            cphi * qr - sphi * rr,
            (sphi * qr + cphi * rr) / cth,
            (cphi * sth * cpsi + sphi * spsi) * f_m,
            (cphi * sth * spsi - sphi * cpsi) * f_m,
            -G + cphi * cth * f_m,
            ((IYY - IZZ) * qr * rr - JR * qr * omega_r + u2) / IXX,
            ((IZZ - IXX) * pr * rr + JR * pr * omega_r + u3) / IYY,
            ((IXX - IYY) * pr * qr + u4) / IZZ,
        ]
    )


def wrap_angle(a):
    """src/control/cascade.rs: into [-pi, pi), with pi kept as pi."""
    s = a + math.pi
    m = s if 0.0 <= s < 2.0 * math.pi else math.fmod(s, 2.0 * math.pi)
    if m < 0.0:
        m += 2.0 * math.pi
    w = m - math.pi
    return math.pi if w == -math.pi else w


class Lqr:
    """U = U_hover - K (x - x_ref), the yaw error wrapped."""

    def __init__(self, k):
        self.k = k
        self.u_hover = np.array([MASS * G, 0.0, 0.0, 0.0])

    def __call__(self, x, r):
        e = x - r
        e[PSI] = wrap_angle(e[PSI])
        return (self.u_hover - self.k @ e).tolist()


def fly_rk4(ctrl, x0, r, dt, steps, log_every):
    """quadlab's engine with control at every step: the wrench is computed at
    the start of each step and held over the four RK4 stages."""
    x = x0.copy()
    ts, xs = [], []
    h2 = 0.5 * dt
    last_t = 0.0
    for k in range(steps):
        t = k * dt
        u = ctrl(x, r)
        om = omega_r_of(u)
        if k % log_every == 0:
            ts.append(t)
            xs.append(x)
        k1 = derivative(x, u, om)
        k2 = derivative(x + k1 * h2, u, om)
        k3 = derivative(x + k2 * h2, u, om)
        k4 = derivative(x + k3 * dt, u, om)
        nxt = x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
        if not np.all(np.isfinite(nxt)) or abs(nxt[THETA]) >= MAX_PITCH:
            raise RuntimeError(f"NumPy RK4 flight diverged at t = {(k + 1) * dt:.5f} s")
        x = nxt
        last_t = (k + 1) * dt
    if ts[-1] < last_t:
        ts.append(last_t)
        xs.append(x)
    return np.array(ts), np.array(xs)


def fly_ivp(ctrl, x0, r, t_eval):
    def rhs(_t, x):
        u = ctrl(x, r)
        return derivative(x, u, omega_r_of(u))

    sol = scipy.integrate.solve_ivp(
        rhs,
        (0.0, t_eval[-1]),
        x0,
        method="RK45",
        t_eval=t_eval,
        rtol=1e-10,
        atol=1e-12,
    )
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol.t, sol.y.T, sol.nfev


# ---------------------------------------------------------------- quadlab
def run(cmd, cwd, what):
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    except FileNotFoundError as e:
        die(f"{what}: cannot run {cmd[0]}: {e}")
    if p.returncode != 0:
        die(
            f"{what} failed (exit {p.returncode}): {' '.join(cmd)}\n{p.stderr.strip()}",
            code=1,
        )
    return p.stdout


def quadlab_binary(root, given):
    if given:
        if not os.access(given, os.X_OK):
            die(f"--quadlab {given}: not an executable file")
        # Checked from here, run from the repository: absolute either way.
        return os.path.abspath(given)
    if shutil.which("cargo") is None:
        die(
            "cargo is not on PATH; install Rust (https://rustup.rs) or pass "
            "--quadlab PATH to a built quadlab binary (and --no-bench)"
        )
    print("building quadlab (cargo build --release) ...", file=sys.stderr)
    run(["cargo", "build", "--release", "--quiet"], root, "cargo build --release")
    meta = json.loads(
        run(["cargo", "metadata", "--format-version", "1", "--no-deps"], root, "cargo metadata")
    )
    exe = os.path.join(meta["target_directory"], "release", "quadlab")
    if not os.access(exe, os.X_OK):
        die(f"cargo build succeeded but {exe} is missing")
    return exe


UNITS = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def quadlab_care_time(root):
    """Criterion's point estimate (the middle of its interval) of `lqr design, paper CARE ...` in benches/sim.rs (s)."""
    if shutil.which("cargo") is None:
        return None, "cargo not on PATH"
    print("timing quadlab's CARE (cargo bench -p quadlab --bench sim -- 'lqr design') ...", file=sys.stderr)
    out = run(
        [
            "cargo", "bench", "--quiet", "-p", "quadlab", "--bench", "sim", "--", "lqr design",
            "--warm-up-time", "1", "--measurement-time", "3",
        ],
        root,
        "cargo bench -p quadlab --bench sim",
    )
    m = re.search(r"time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]", out)
    if not m or m.group(2) not in UNITS:
        return None, "could not read criterion's output"
    return float(m.group(1)) * UNITS[m.group(2)], "criterion estimate"


def read_trajectory(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    cols = [names.index(n) for n in ["x", "y", "z", "phi", "theta", "psi",
                                     "vx", "vy", "vz", "p", "q", "r"]]
    data = np.array([[float(v) for v in row] for row in rows[1:]])
    return data[:, names.index("t")], data[:, cols]


SCENARIO = """\
# Written by bench/compare.py: 0.1 x paper case 2 on the nonlinear plant, LQR.
name = "compare"
plant = "nonlinear"
dt = {dt!r}
control_period = {dt!r}
duration = {duration!r}
log_every = {log_every}

[initial]
state = [{x0}]

[reference.z]
kind = "step"
value = {zref!r}
time = 0.0

[controller]
kind = "lqr"
"""


def best_wall(cmd, cwd, repeats, what):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(cmd, cwd, what)
        best = min(best, time.perf_counter() - t0)
    return best


def best_timeit(fn, repeats, timer=time.perf_counter):
    timer = timeit.Timer(fn, timer=timer)
    number, _ = timer.autorange()
    return min(timer.repeat(repeat=repeats, number=number)) / number


def fmt_t(s):
    if s is None:
        return "n/a"
    for unit, f in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if s >= f:
            return f"{s / f:.3g} {unit}"
    return f"{s:.3g} s"


def machine_line(mode, load0, load1):
    """The first line of every report: the mode, the date, the CPU, and the
    load average before and after the measurements."""
    name = f"bench/compare.py {mode}".rstrip()
    return (f"{name}, {datetime.date.today().isoformat()}, {cpu_name()}, "
            f"{os.cpu_count()} CPUs, load average {load0[0]:.2f} -> {load1[0]:.2f}")


def compiler_version(cc, root):
    """The first line of `cc --version`."""
    return run([cc, "--version"], root, "cc --version").splitlines()[0]


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


# ---------------------------------------------------------------- dense (issue 15, target 4)
def dense_system(n, m, seed):
    """The seeded dense random system of the --dense comparison.

    randn(n, n)/sqrt(n) has its eigenvalues spread over the unit disk; the
    shift by -1/2 leaves a third or so of them unstable. Unshifted, with
    Q = C C^T, the 96x4 case is so ill-conditioned (max |P| ~ 1e10) that
    SciPy's own relative residual is 3e-6 and quadlab reports no
    convergence (4e-8 > its 1e-8 acceptance), which measures nothing."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n)) / math.sqrt(n) - 0.5 * np.eye(n)
    b = rng.standard_normal((n, m))
    return a, b, np.eye(n), np.eye(m)


def parse_sizes(text):
    sizes = []
    for item in text.split(","):
        try:
            n, m = (int(v) for v in item.lower().split("x"))
        except ValueError:
            die(f"--dense-sizes {text!r}: each size must be NxM with whole numbers, e.g. 96x4")
        if n < 1 or m < 1 or m > n:
            die(f"--dense-sizes {item!r}: need 1 <= M <= N")
        sizes.append((n, m))
    return sizes


def dense_main(args, exe, root):
    """SciPy's solve_continuous_are against `quadlab lqr --system`, same files, same run."""
    load0 = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory(prefix="quadlab-dense-") as tmp:
        for n, m in parse_sizes(args.dense_sizes):
            a, b, q, r = dense_system(n, m, seed=n * 1000 + m)
            path = os.path.join(tmp, f"dense_{n}x{m}.json")
            with open(path, "w") as f:
                json.dump({"A": a.tolist(), "B": b.tolist(), "Q": q.tolist(), "R": r.tolist()}, f)
            p_sp = scipy.linalg.solve_continuous_are(a, b, q, r)
            sp_timer = timeit.Timer(lambda: scipy.linalg.solve_continuous_are(a, b, q, r),
                                    timer=time.process_time)
            number, _ = sp_timer.autorange()
            cmd = [exe, "lqr", "--system", path, "--json"]
            ql = json.loads(run(cmd, root, "quadlab lqr --system"))
            # One round times each program once, and the best of the
            # interleaved rounds is kept: a VM whose speed drifts over the
            # minutes of a run then slows all of them alike.
            t_sp = t_all = t_nom = t_wall = math.inf
            t_base = math.inf if args.baseline else None
            print(f"dense {n}x{m}: {args.repeats} interleaved rounds ...", file=sys.stderr)
            for _ in range(args.repeats):
                t_sp = min(t_sp, sp_timer.timeit(number) / number)
                wall, cpu = wall_and_cpu(cmd, root, "quadlab lqr --system")
                t_all, t_wall = min(t_all, cpu), min(t_wall, wall)
                t_nom = min(t_nom, wall_and_cpu(cmd + ["--no-margins"], root,
                                                "quadlab lqr --system")[1])
                if args.baseline:
                    t_base = min(t_base, wall_and_cpu([args.baseline] + cmd[1:], root,
                                                      "baseline lqr")[1])
            p_ql = np.array(ql["P"])
            rows.append((n, m, t_sp, t_all, t_wall, t_nom, t_base,
                         care_residual(a, b, q, r, p_sp), care_residual(a, b, q, r, p_ql),
                         ql["residual"],
                         np.max(np.abs(p_ql - p_sp)) / np.max(np.abs(p_sp))))
    load1 = os.getloadavg()
    w = print
    w(machine_line("--dense", load0, load1))
    w(f"Python {platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}, "
      f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}; best of "
      f"{args.repeats} interleaved rounds, CPU time")
    w(f"  {'system':<9} {'SciPy CARE':>11} {'quadlab lqr':>12} {'ratio':>7} {'its wall':>9} "
      f"{'--no-margins':>13} {'ratio':>7} {'baseline':>10} {'res SciPy':>10} {'res quadlab':>12} "
      f"{'dP/|P|':>8}")
    for n, m, t_sp, t_all, t_wall, t_nom, t_base, r_sp, r_ql, r_own, dp in rows:
        base = fmt_t(t_base) if t_base is not None else "-"
        w(f"  {f'{n}x{m}':<9} {fmt_t(t_sp):>11} {fmt_t(t_all):>12} {t_all / t_sp:>6.2f}x "
          f"{fmt_t(t_wall):>9} {fmt_t(t_nom):>13} {t_nom / t_sp:>6.2f}x {base:>10} "
          f"{r_sp:>10.1e} {r_ql:>12.1e} {dp:>8.1e}")
    w("  ratio = quadlab whole process / SciPy solve_continuous_are alone, CPU time (< 1: quadlab faster);")
    w("  its wall = quadlab lqr's wall time, best of the rounds (its margins run beside the "
      "sampled-data check, on every core)")
    w("  residuals recomputed in NumPy (quadlab's relative residual); dP = max|P_quadlab - P_scipy|")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=2.0, help="flight length (s) [2]")
    ap.add_argument("--dt", type=float, default=1e-5, help="plant step = control period (s) [1e-5]")
    ap.add_argument("--scale", type=float, default=0.1,
                    help="scale of case 2's initial state [0.1]")
    ap.add_argument("--repeats", type=int, default=7, help="timeit / binary repeats [7]")
    ap.add_argument("--quadlab", help="a built quadlab binary (default: cargo build --release)")
    ap.add_argument("--no-bench", action="store_true",
                    help="skip `cargo bench` (quadlab's CARE time is then not measured)")
    # One comparison a run; without any of these, the paper CARE and flight against SciPy.
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--vs-c", action="store_true",
                    help="time `quadlab run` against bench/c/flight.c (needs only python3, cc, "
                         "cargo; --duration defaults to 10 s)")
    mode.add_argument("--vs-c-sweep", action="store_true",
                    help="time `quadlab sweep` (DLQR, +-10 %% mass) against bench/c/flight.c "
                         "flying the same flights on one core")
    mode.add_argument("--paper", action="store_true",
                    help="time `quadlab paper` against its 1.2 s target (issue 15, target 3)")
    mode.add_argument("--sweep10k", action="store_true",
                    help="time the 10,000-flight PID sweep against its 5 s target "
                         "(issue 15, target 2)")
    ap.add_argument("--samples", type=int, default=2000, help="--vs-c-sweep: flights [2000]")
    ap.add_argument("--threads", type=int, default=2,
                    help="--vs-c-sweep, --sweep10k: sweep threads [2]")
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"),
                    help="C compiler for --vs-c [$CC or cc]")
    mode.add_argument("--dense", action="store_true",
                    help="only the dense random-system comparison (issue 15, target 4)")
    ap.add_argument("--dense-sizes", default="96x4,300x30",
                    help="states x inputs of the --dense systems [96x4,300x30]")
    ap.add_argument("--baseline", help="--dense, --paper, --sweep10k: also time this quadlab "
                                       "binary in the same rounds")
    args = ap.parse_args()
    if args.vs_c and "--duration" not in sys.argv[1:]:
        args.duration = 10.0
    if args.dt <= 0 or args.duration <= 0 or args.repeats < 1:
        die("--dt and --duration must be > 0 and --repeats >= 1")
    if args.samples < 1 or args.threads < 1:
        die("--samples and --threads must be >= 1")
    if args.baseline:
        if not os.access(args.baseline, os.X_OK):
            die(f"--baseline {args.baseline}: not an executable file")
        # Checked from here, run from the repository: absolute either way.
        args.baseline = os.path.abspath(args.baseline)
    if (args.paper or args.sweep10k) and args.repeats < 2 and not args.baseline:
        die("--paper and --sweep10k compare every run's bytes with the first run's: "
            "give --repeats >= 2 or a --baseline")
    if args.paper or args.sweep10k:
        return whole_runs(args)
    if args.vs_c_sweep:
        return vs_c_sweep(args)
    if args.vs_c:
        return vs_c(args)
    if missing:
        die(
            f"this Python ({sys.executable}) lacks {', '.join(missing)};\n" + VENV_HINT
        )
    steps = round(args.duration / args.dt)
    log_every = max(1, round(1e-3 / args.dt))
    root = REPO_ROOT
    if not os.path.exists(os.path.join(root, "Cargo.toml")):
        die(f"{root} is not the quadlab repository (no Cargo.toml); keep this script in bench/")
    load0 = os.getloadavg()
    exe = quadlab_binary(root, args.quadlab)
    if args.dense:
        return dense_main(args, exe, root)

    # ---------------- CARE
    a, b = hover_linearization()
    q, r = weights()
    p_sp = scipy.linalg.solve_continuous_are(a, b, q, r)
    k_sp = np.linalg.solve(r, b.T @ p_sp)
    k_ct, p_ct, _ = control.lqr(a, b, q, r)
    k_ct, p_ct = np.asarray(k_ct), np.asarray(p_ct)
    t_sp = best_timeit(lambda: scipy.linalg.solve_continuous_are(a, b, q, r), args.repeats)
    t_spk = best_timeit(
        lambda: np.linalg.solve(r, b.T @ scipy.linalg.solve_continuous_are(a, b, q, r)),
        args.repeats,
    )
    t_ct = best_timeit(lambda: control.lqr(a, b, q, r), args.repeats)
    ql = json.loads(run([exe, "lqr", "--preset", "paper", "--json"], root, "quadlab lqr"))
    k_ql, p_ql = np.array(ql["K"]), np.array(ql["P"])
    t_qlbin = best_wall([exe, "lqr", "--preset", "paper", "--json"], root, args.repeats,
                        "quadlab lqr")
    if args.no_bench:
        t_ql, how = None, "not measured (--no-bench)"
    else:
        t_ql, how = quadlab_care_time(root)

    # ---------------- flights
    x0 = np.array(CASE2_X0) * args.scale
    ref = np.array(flight_reference(x0))
    sys.stdout.flush()
    print(f"flying NumPy RK4 ({steps} steps) ...", file=sys.stderr)
    t0 = time.perf_counter()
    t_np, x_np = fly_rk4(Lqr(k_sp), x0, ref, args.dt, steps, log_every)
    wall_np = time.perf_counter() - t0
    print("flying solve_ivp ...", file=sys.stderr)
    t0 = time.perf_counter()
    t_iv, x_iv, nfev = fly_ivp(Lqr(k_sp), x0, ref, t_np)
    wall_iv = time.perf_counter() - t0

    with tempfile.TemporaryDirectory(prefix="quadlab-compare-") as tmp:
        toml = os.path.join(tmp, "flight.toml")
        with open(toml, "w") as f:
            f.write(SCENARIO.format(dt=args.dt, duration=args.duration, log_every=log_every,
                                    x0=", ".join(repr(float(v)) for v in x0), zref=Z_REF))
        cmd = [exe, "run", toml, "--out", os.path.join(tmp, "out")]
        wall_ql = best_wall(cmd, root, args.repeats, "quadlab run")
        t_ql_traj, x_ql = read_trajectory(os.path.join(tmp, "out", "trajectory.csv"))
        with open(toml, "w") as f:
            f.write(SCENARIO.format(dt=args.dt, duration=args.dt, log_every=1,
                                    x0=", ".join(repr(float(v)) for v in x0), zref=Z_REF))
        wall_ql1 = best_wall(cmd, root, args.repeats, "quadlab run (1 step)")
    if len(t_ql_traj) != len(t_np) or np.max(np.abs(t_ql_traj - t_np)) > 1e-12:
        die(f"quadlab logged {len(t_ql_traj)} samples, NumPy {len(t_np)}: different times", 1)
    load1 = os.getloadavg()

    # ---------------- report
    d_np = np.max(np.abs(x_ql - x_np))
    d_iv = np.max(np.abs(x_ql - x_iv))
    d_npiv = np.max(np.abs(x_np - x_iv))
    worst = int(np.argmax(np.max(np.abs(x_ql - x_iv), axis=0)))
    names = ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "p", "q", "r"]
    ratio = (lambda s: f"{s / t_ql:.0f}x") if t_ql else (lambda s: "n/a")
    w = print
    w(machine_line("", load0, load1))
    w(f"Python {platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}, "
      f"python-control {control.__version__}")
    w("")
    w("CARE, paper model (12 states, Q in the paper's A-matrix order, R = diag(1, 1e-3, 1e-3, 1e-3))")
    w(f"  {'solver':<44} {'time':>10} {'vs quadlab':>11} {'residual':>10}")
    w(f"  {'quadlab design: solve_care + K (*)':<44} {fmt_t(t_ql):>10} {'1x':>11} "
      f"{ql['residual']:>10.1e}")
    w(f"  {'scipy.linalg.solve_continuous_are':<44} {fmt_t(t_sp):>10} {ratio(t_sp):>11} "
      f"{care_residual(a, b, q, r, p_sp):>10.1e}")
    w(f"  {'  + K = R^-1 B^T P':<44} {fmt_t(t_spk):>10} {ratio(t_spk):>11}")
    w(f"  {'control.lqr (scipy backend, + eigenvalues)':<44} {fmt_t(t_ct):>10} {ratio(t_ct):>11} "
      f"{care_residual(a, b, q, r, p_ct):>10.1e}")
    w(f"  {'quadlab lqr --json, whole process':<44} {fmt_t(t_qlbin):>10}")
    w(f"  (*) {how} of `cargo bench -p quadlab --bench sim -- 'lqr design'`; the others best of "
      f"{args.repeats} timeit repeats")
    w(f"  residual of quadlab's P recomputed in NumPy: {care_residual(a, b, q, r, p_ql):.1e}")
    w(f"  max |K_quadlab - K_scipy| = {np.max(np.abs(k_ql - k_sp)):.1e}   "
      f"max |K_quadlab - K_control| = {np.max(np.abs(k_ql - k_ct)):.1e}   "
      f"(max |K| = {np.max(np.abs(k_sp)):.0f})")
    w(f"  max |P_quadlab - P_scipy| / max |P| = {np.max(np.abs(p_ql - p_sp)) / np.max(np.abs(p_sp)):.1e}")
    w("")
    w(f"Flight: {args.scale:g} x paper case 2 initial state, z_ref {Z_REF} m (x, y, psi held), LQR (tracking law), "
      f"nonlinear plant,")
    w(f"        {args.duration:g} s at dt = {args.dt:g} s (control every step), "
      f"{len(t_np)} samples compared (every {log_every} steps)")
    w(f"  {'integrator':<44} {'wall':>10} {'vs quadlab':>11} {'per step':>10}")
    w(f"  {'quadlab run (whole process, incl. CSV)':<44} {fmt_t(wall_ql):>10} {'1x':>11} "
      f"{fmt_t(wall_ql / steps):>10}")
    w(f"  {'  of which startup, design, I/O (1-step run)':<44} {fmt_t(wall_ql1):>10}")
    w(f"  {'  so the flight itself':<44} {fmt_t(wall_ql - wall_ql1):>10} {'':>11} "
      f"{fmt_t((wall_ql - wall_ql1) / steps):>10}")
    w(f"  {'NumPy RK4 loop, ZOH, same dt':<44} {fmt_t(wall_np):>10} "
      f"{wall_np / wall_ql:>10.0f}x {fmt_t(wall_np / steps):>10}")
    w(f"  {'solve_ivp RK45 rtol 1e-10 atol 1e-12':<44} {fmt_t(wall_iv):>10} "
      f"{wall_iv / wall_ql:>10.0f}x {f'{nfev} f-evals':>10}")
    w(f"  max |x_quadlab - x_numpy_rk4| = {d_np:.1e}   (same step, same ZOH: target <= 1e-6)")
    w(f"  max |x_quadlab - x_solve_ivp| = {d_iv:.1e}   (largest in {names[worst]}; ZOH at dt vs "
      f"continuous control)")
    w(f"  max |x_numpy_rk4 - x_solve_ivp| = {d_npiv:.1e}")
    groups = (("position", slice(0, 3)), ("angles", slice(3, 6)),
              ("velocity", slice(6, 9)), ("body rates", slice(9, 12)))
    w("  quadlab vs solve_ivp by group: " + ", ".join(
        f"{g} {np.max(np.abs(x_ql[:, sl] - x_iv[:, sl])):.1e}" for g, sl in groups))
    late = t_np >= 0.01
    if np.any(late):
        w(f"  quadlab vs solve_ivp after t = 0.01 s: {np.max(np.abs(x_ql[late] - x_iv[late])):.1e}")
    w(f"  final state (quadlab): z = {x_ql[-1, Z]:.6f} m, phi = {x_ql[-1, PHI]:.2e} rad, "
      f"theta = {x_ql[-1, THETA]:.2e} rad")
    return 0 if d_np <= 1e-6 else 3


# ---------------------------------------------------------------- against C
def wall_and_cpu(cmd, cwd, what):
    """Wall time and CPU time (user + system, from the children's rusage) of
    one run of `cmd`."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    run(cmd, cwd, what)
    t1 = time.perf_counter()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return t1 - t0, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def timed(times, name, cmd, cwd, what=None):
    """Runs `cmd` once and appends its wall and CPU times to the two lists
    of `times[name]`."""
    wall, cpu = wall_and_cpu(cmd, cwd, what or name)
    times[name][0].append(wall)
    times[name][1].append(cpu)


def median(xs):
    ys = sorted(xs)
    n = len(ys)
    return ys[n // 2] if n % 2 else 0.5 * (ys[n // 2 - 1] + ys[n // 2])


def read_csv_states(path):
    """t and the 12 states of a quadlab trajectory.csv, as lists of floats."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = [h.split(" [")[0] for h in rows[0]]
    cols = [names.index(n) for n in ["t", "x", "y", "z", "phi", "theta", "psi",
                                     "vx", "vy", "vz", "p", "q", "r"]]
    return [[float(row[c]) for c in cols] for row in rows[1:]]


def read_c_states(path):
    with open(path) as f:
        return [[float(v) for v in line.split()] for line in f]


def max_abs_diff(a, b):
    """Largest |a - b| over the 12 states of two logs (same times required)."""
    if len(a) != len(b):
        die(f"the logs hold {len(a)} and {len(b)} samples", 1)
    worst = (0.0, 0.0, "x")
    names = ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "p", "q", "r"]
    for ra, rb in zip(a, b):
        if abs(ra[0] - rb[0]) > 1e-12:
            die(f"sample times differ: {ra[0]} vs {rb[0]}", 1)
        for j in range(1, 13):
            d = abs(ra[j] - rb[j])
            if d > worst[0]:
                worst = (d, ra[0], names[j - 1])
    return worst


def vs_c(args):
    steps = round(args.duration / args.dt)
    log_every = max(1, round(1e-3 / args.dt))
    root = REPO_ROOT
    src = os.path.join(root, "bench", "c", "flight.c")
    if not os.path.exists(src):
        die(f"{src} is missing; keep this script in bench/")
    if shutil.which(args.cc) is None:
        die(f"--cc {args.cc}: not on PATH (install gcc, or pass --cc)")
    load0 = os.getloadavg()
    exe = quadlab_binary(root, args.quadlab)
    x0 = [v * args.scale for v in CASE2_X0]
    xref = flight_reference(x0)
    gain = json.loads(run([exe, "lqr", "--preset", "paper", "--json"], root, "quadlab lqr"))["K"]
    with tempfile.TemporaryDirectory(prefix="quadlab-vs-c-") as tmp:
        builds = {}
        for name, extra in (("C", []), ("C no-contract", ["-ffp-contract=off"])):
            out = os.path.join(tmp, f"flight{len(builds)}")
            cmd = [args.cc, "-O3", "-march=native", *extra, "-o", out, src, "-lm"]
            run(cmd, root, " ".join(cmd))
            builds[name] = (out, " ".join(["cc", *cmd[1:-4], "flight.c -lm"]), out + ".log")
        # The flight as logged, and again with the log off (one sample
        # every `steps`: the first and the last state), which leaves the
        # flight loop itself and each program's fixed costs.
        inputs, tomls = {}, {}
        for kind, every in (("logged", log_every), ("loop", steps)):
            inputs[kind] = os.path.join(tmp, f"flight-{kind}.in")
            with open(inputs[kind], "w") as f:
                f.write(f"{args.dt!r} {steps} {every}\n")
                f.write(" ".join(repr(v) for v in x0) + "\n")
                f.write(" ".join(repr(v) for v in xref) + "\n")
                for row in gain:
                    f.write(" ".join(repr(float(v)) for v in row) + "\n")
            tomls[kind] = os.path.join(tmp, f"flight-{kind}.toml")
            with open(tomls[kind], "w") as f:
                f.write(SCENARIO.format(dt=args.dt, duration=args.duration, log_every=every,
                                        x0=", ".join(repr(float(v)) for v in x0), zref=Z_REF))
        inp = inputs["logged"]
        ql_cmd = [exe, "run", tomls["logged"], "--out", os.path.join(tmp, "out")]
        loop_cmds = {
            "quadlab run, log off": [exe, "run", tomls["loop"], "--out", os.path.join(tmp, "loop")],
            "C, log off": [builds["C"][0], inputs["loop"], os.path.join(tmp, "loop.log")],
        }
        times = {name: ([], []) for name in ["quadlab run", *builds, *loop_cmds]}

        print(f"flying {args.repeats} interleaved rounds ...", file=sys.stderr)
        for _ in range(args.repeats):
            timed(times, "quadlab run", ql_cmd, root)
            for name, (path, _, log) in builds.items():
                timed(times, name, [path, inp, log], root)
            for name, cmd in loop_cmds.items():
                timed(times, name, cmd, root)
        load1 = os.getloadavg()
        ql = read_csv_states(os.path.join(tmp, "out", "trajectory.csv"))
        diffs = {name: max_abs_diff(ql, read_c_states(log))
                 for name, (_, _, log) in builds.items()}

    w = print
    cc_version = compiler_version(args.cc, root)
    w(machine_line("--vs-c", load0, load1))
    w(f"quadlab {exe}; {cc_version}")
    w(f"Flight: {args.scale:g} x paper case 2, z_ref {Z_REF} m, LQR at every step, nonlinear "
      f"(quaternion) plant, {args.duration:g} s at dt = {args.dt:g} s ({steps} RK4 steps), "
      f"{len(ql)} samples logged")
    for name, (_, cmd, _) in builds.items():
        w(f"{name}: {cmd}")
    w(f"  {'whole process':<27} {'wall best':>9} {'median':>9} {'cpu best':>9} "
      f"{'median':>9}   quadlab / it: wall best, median; cpu best, median")
    for name, (walls, cpus) in times.items():
        # Each C row against the quadlab row of the same kind of run.
        ql_t = times["quadlab run, log off" if name.endswith("log off") else "quadlab run"]
        ratios = "" if name.startswith("quadlab run") else (
            f"   {min(ql_t[0]) / min(walls):.2f}, {median(ql_t[0]) / median(walls):.2f}; "
            f"{min(ql_t[1]) / min(cpus):.2f}, {median(ql_t[1]) / median(cpus):.2f}")
        w(f"  {name:<27} {fmt_t(min(walls)):>9} {fmt_t(median(walls)):>9} "
          f"{fmt_t(min(cpus)):>9} {fmt_t(median(cpus)):>9}{ratios}")
    w(f"  ({args.repeats} interleaved rounds; quadlab run also writes trajectory.csv with 25 "
      f"columns and metrics.json; \"log off\": both programs log only the first and the "
      f"last state, which leaves the flight loop and each program's fixed costs)")
    ok = True
    for name, (d, t, state) in diffs.items():
        w(f"  max |x_quadlab - x_{name}| = {d:.1e} (at t = {t:g} s, {state})")
        ok &= d <= 1e-9
    return 0 if ok else 3


# The sweeps of --vs-c-sweep and --sweep10k: paper case 1 on the nonlinear
# plant, 10 s at 1 ms, +-10 % mass.
SWEEP = """\
# Written by bench/compare.py {mode}: {what}.
samples = {samples}
seed = {seed}
controllers = ["{controller}"]
keep_trajectories = {keep}
[base]
scenario = "paper-case1"
plant = "nonlinear"
dt = 0.001
control_period = 0.001
duration = 10.0
log_every = 1
[uncertainty]
mass = {{ dist = "uniform", percent = 10 }}
"""


def vs_c_sweep(args):
    """A sweep against the C program flying its flights on one core."""
    dt, steps = 1e-3, 10000
    # paper-case1 starts at rest at the origin.
    x0 = [0.0] * 12
    root = REPO_ROOT
    src = os.path.join(root, "bench", "c", "flight.c")
    if shutil.which(args.cc) is None:
        die(f"--cc {args.cc}: not on PATH (install gcc, or pass --cc)")
    load0 = os.getloadavg()
    exe = quadlab_binary(root, args.quadlab)
    gain = json.loads(run([exe, "lqr", "--preset", "paper", "--discrete", repr(dt), "--json"],
                          root, "quadlab lqr --discrete"))["K"]
    with tempfile.TemporaryDirectory(prefix="quadlab-vs-c-sweep-") as tmp:
        flight = os.path.join(tmp, "flight")
        cc_cmd = [args.cc, "-O3", "-march=native", "-o", flight, src, "-lm"]
        run(cc_cmd, root, " ".join(cc_cmd))
        cfg = os.path.join(tmp, "sweep.toml")
        with open(cfg, "w") as f:
            f.write(SWEEP.format(mode="--vs-c-sweep", what="issue 15's target 2, first row",
                                 samples=args.samples, seed=15, controller="dlqr", keep=0))
        out = os.path.join(tmp, "out")

        def sweep_cmd():
            shutil.rmtree(out, ignore_errors=True)
            return [exe, "sweep", cfg, "--threads", str(args.threads), "--out", out]

        # One sweep first for the drawn masses (and the figures compared).
        run(sweep_cmd(), root, "quadlab sweep")
        with open(os.path.join(out, "flights.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        masses = [float(r["mass"]) for r in rows]
        z_ql = [Z_REF - float(r["z_steady_state_error"]) for r in rows]
        inp, log = os.path.join(tmp, "sweep.in"), os.path.join(tmp, "sweep.out")
        with open(inp, "w") as f:
            f.write(f"{dt!r} {steps} 1\n")
            f.write(" ".join(repr(v) for v in x0) + "\n")
            f.write(" ".join(repr(v) for v in flight_reference(x0)) + "\n")
            for row in gain:
                f.write(" ".join(repr(float(v)) for v in row) + "\n")
            f.write(f"{len(masses)}\n" + "\n".join(repr(m) for m in masses) + "\n")
        times = {"quadlab sweep": ([], []), "C, one core": ([], [])}
        print(f"flying {args.repeats} interleaved rounds ...", file=sys.stderr)
        for _ in range(args.repeats):
            for name, cmd in (("quadlab sweep", sweep_cmd()), ("C, one core", [flight, inp, log])):
                timed(times, name, cmd, root)
        load1 = os.getloadavg()
        with open(log) as f:
            z_c = [float(line.split()[1 + Z]) for line in f]
    d = max(abs(a - b) for a, b in zip(z_ql, z_c))
    n_steps = len(masses) * steps
    w = print
    cc_version = compiler_version(args.cc, root)
    w(machine_line("--vs-c-sweep", load0, load1))
    w(f"quadlab {exe}; {cc_version}; C: cc -O3 -march=native flight.c -lm")
    w(f"Sweep: {len(masses)} flights of paper case 1, DLQR at every step, nonlinear plant, "
      f"10 s at dt = 1 ms, logged at 1 kHz, +-10 % mass ({n_steps:.3g} RK4 steps); "
      f"quadlab sweep --threads {args.threads}, C one flight after the other on one core")
    w(f"  {'':<15} {'wall best':>9} {'median':>9} {'cpu best':>9} {'median':>9} "
      f"{'ns/step (wall)':>15}")
    for name, (walls, cpus) in times.items():
        w(f"  {name:<15} {fmt_t(min(walls)):>9} {fmt_t(median(walls)):>9} "
          f"{fmt_t(min(cpus)):>9} {fmt_t(median(cpus)):>9} {1e9 * min(walls) / n_steps:>15.1f}")
    ql, c = times["quadlab sweep"], times["C, one core"]
    w(f"  quadlab wall / C one-core wall: best {min(ql[0]) / min(c[0]):.2f}, median "
      f"{median(ql[0]) / median(c[0]):.2f} (target <= 0.4); quadlab CPU / C CPU: best "
      f"{min(ql[1]) / min(c[1]):.2f}, median {median(ql[1]) / median(c[1]):.2f}")
    w(f"  ({args.repeats} interleaved rounds; the sweep also computes every flight's metrics "
      f"and writes flights.csv, summary and figures)")
    w(f"  max |z_final C - z_final quadlab| over the flights = {d:.1e}")
    return 0 if d <= 1e-9 else 3


# ---------------------------------------------------------------- whole commands against their targets
def first_difference(a, b):
    """The first path (relative, in sorted order) whose bytes differ between
    the folders `a` and `b`, or is in one only; None when they are equal."""
    def files(top):
        out = {}
        for d, _, names in os.walk(top):
            for n in names:
                full = os.path.join(d, n)
                out[os.path.relpath(full, top)] = full
        return out
    fa, fb = files(a), files(b)
    for rel in sorted(set(fa) | set(fb)):
        if rel not in fa or rel not in fb:
            return rel
        with open(fa[rel], "rb") as x, open(fb[rel], "rb") as y:
            if x.read() != y.read():
                return rel
    return None


def whole_runs(args):
    """`quadlab paper` or the sweep10k sweep, timed against its target."""
    root = REPO_ROOT
    load0 = os.getloadavg()
    exe = quadlab_binary(root, args.quadlab)
    bins = [("quadlab", exe)] + ([("baseline", args.baseline)] if args.baseline else [])
    if args.paper:
        mode, target, what = "--paper", 1.2, "quadlab paper"
    else:
        mode, target, what = "--sweep10k", 5.0, f"quadlab sweep (sweep10k, --threads {args.threads})"
    with tempfile.TemporaryDirectory(prefix="quadlab-whole-") as tmp:
        cfg = os.path.join(tmp, "sweep10k.toml")
        if args.sweep10k:
            with open(cfg, "w") as f:
                f.write(SWEEP.format(
                    mode=mode, what="issue 15's target 2, second row, the issue-5 speed case "
                    "(docs/PERFORMANCE.md, sweep10k.toml)",
                    samples=10000, seed=5, controller="pid", keep=3))

        def cmd(binary, out):
            if args.paper:
                return [binary, "paper", "--out", out]
            return [binary, "sweep", cfg, "--threads", str(args.threads), "--out", out]

        times = {name: ([], []) for name, _ in bins}
        # Every run's folder is compared with the first run's, then removed.
        ref = os.path.join(tmp, "first")
        differs = []
        print(f"running {args.repeats} interleaved rounds ...", file=sys.stderr)
        for k in range(args.repeats):
            for name, binary in bins:
                out = ref if k == 0 and name == "quadlab" else os.path.join(tmp, "run")
                timed(times, name, cmd(binary, out), root, f"{what} ({name})")
                if out != ref:
                    rel = first_difference(ref, out)
                    if rel is not None:
                        differs.append(f"{name} round {k + 1}: {rel}")
                    shutil.rmtree(out)
        load1 = os.getloadavg()
    w = print
    w(machine_line(mode, load0, load1))
    w(f"quadlab {exe}" + (f"; baseline {args.baseline}" if args.baseline else ""))
    w(f"{what}: {args.repeats} interleaved rounds, each run into a fresh folder")
    w(f"  {'':<10} {'wall best':>9} {'median':>9} {'cpu best':>9} {'median':>9}   "
      f"wall best / target {target:g} s")
    for name, (walls, cpus) in times.items():
        w(f"  {name:<10} {fmt_t(min(walls)):>9} {fmt_t(median(walls)):>9} "
          f"{fmt_t(min(cpus)):>9} {fmt_t(median(cpus)):>9}   {min(walls) / target:.2f}")
    if args.baseline:
        ql, bl = times["quadlab"], times["baseline"]
        w(f"  quadlab / baseline: wall best {min(ql[0]) / min(bl[0]):.2f}, median "
          f"{median(ql[0]) / median(bl[0]):.2f}; CPU best {min(ql[1]) / min(bl[1]):.2f}")
    if differs:
        w("  outputs differ from the first run's: " + "; ".join(differs))
        return 3
    w(f"  every run wrote the same bytes ({len(bins) * args.repeats} runs"
      + (", the baseline's included)" if args.baseline else ")"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
