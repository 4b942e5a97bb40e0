#!/usr/bin/python3
"""What a Python user would write instead of libnpgpe, timed against it in one run.

1. The quadrotor flight: the same model (Eq. (3), OS4 parameters, the cascaded
   PD controller, the library's reference points joined by the same natural
   cubic spline, zero-order hold at the same control period, L1 tracking
   reward) integrated by SciPy's solve_ivp with DOP853 at the library's
   tolerances (rtol = atol = 1e-9), one solve_ivp call per hold interval, with
   a pure-Python right-hand side. Timed next to npgpe_quadrotor_return called
   through ctypes (whose call overhead, about a microsecond, is nothing next
   to a flight), flights interleaved; the two returns must agree.

2. The Table I experiment (scalar LQR, x0 = 10, T = 30, gamma = 0.95,
   sigma = 0.01, mu0 = -0.1, stop at |mu - theta*| < 0.01, cap 1000): the five
   columns of npgpe-table1 written as vectorized numpy (one array operation
   over the whole batch per time step of the rollout and per estimate), the
   same estimators as the library (optimal baselines b* and b_H*, double
   sampling, antithetic pairs, the modified Newton step). The C side is
   `bench_optimizer table1`, the loop of npgpe-table1 on one thread, run as a
   subprocess of this script; both are timed in CPU seconds of one thread and
   compared per iteration (the run lengths differ: different random streams).

Prints rows of the Markdown table of tests/bench/run.sh:
| measure | libnpgpe | floor or Python alternative | ratio | target |
"""
import argparse
import ctypes
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

cpu = time.thread_time  # CPU seconds of this thread: other processes do not count


def row(measure, lib, alt, ratio, target=""):
    print(f"| {measure} | {lib} | {alt} | {ratio} | {target} |", flush=True)


# ---- the quadrotor -------------------------------------------------------------

PAR_NAMES = ["mass", "ix", "iy", "iz", "arm", "b", "d", "jm", "g", "omega_max", "dt",
             "gamma", "atol", "rtol", "max_err"]


class Library:
    """The few calls of libnpgpe this script needs, through ctypes."""

    def __init__(self, path):
        self.lib = ctypes.CDLL(path)
        L = self.lib
        L.npgpe_quadrotor_create.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int]
        L.npgpe_quadrotor_return.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double),
                                             ctypes.POINTER(ctypes.c_double)]
        L.npgpe_quadrotor_get_parameter.argtypes = [ctypes.c_void_p, ctypes.c_int,
                                                    ctypes.POINTER(ctypes.c_double)]
        L.npgpe_quadrotor_get_reference.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                                    ctypes.c_size_t, ctypes.POINTER(ctypes.c_size_t)]
        L.npgpe_quadrotor_destroy.argtypes = [ctypes.c_void_p]
        L.npgpe_version_string.restype = ctypes.c_char_p
        self.q = ctypes.c_void_p()
        if L.npgpe_quadrotor_create(ctypes.byref(self.q), 1) != 0:  # NPGPE_DISTANCE_L1
            sys.exit("npgpe_quadrotor_create failed")

    def version(self):
        return self.lib.npgpe_version_string().decode()

    def parameters(self):
        out = {}
        v = ctypes.c_double()
        for i, name in enumerate(PAR_NAMES):
            if self.lib.npgpe_quadrotor_get_parameter(self.q, i, ctypes.byref(v)) != 0:
                sys.exit("npgpe_quadrotor_get_parameter failed")
            out[name] = v.value
        return out

    def reference(self):
        n = ctypes.c_size_t()
        self.lib.npgpe_quadrotor_get_reference(self.q, None, None, 0, ctypes.byref(n))
        t = np.zeros(n.value)
        xyz = np.zeros(3 * n.value)
        if self.lib.npgpe_quadrotor_get_reference(self.q, t.ctypes.data, xyz.ctypes.data, n.value,
                                                  ctypes.byref(n)) != 0:
            sys.exit("npgpe_quadrotor_get_reference failed")
        return t, xyz.reshape(-1, 3)

    def flight(self, gains):
        g = (ctypes.c_double * 6)(*gains)
        r = ctypes.c_double()
        if self.lib.npgpe_quadrotor_return(self.q, g, ctypes.byref(r)) != 0:
            sys.exit("npgpe_quadrotor_return failed")
        return r.value


def make_rhs(p):
    """Eq. (3), as src/models/quadrotor_dynamics.cpp, in plain Python."""
    m, ix, iy, iz = p["mass"], p["ix"], p["iy"], p["iz"]
    b, dr, jm, g = p["b"], p["d"], p["jm"], p["g"]
    bl = b * p["arm"]
    sin, cos = math.sin, math.cos

    def rhs(t, s, w1, w2, w3, w4):
        w1s, w2s, w3s, w4s = w1 * w1, w2 * w2, w3 * w3, w4 * w4
        omega_r = -w1 + w2 - w3 + w4
        a = b * (w1s + w2s + w3s + w4s) / m
        phi, th, psi, pp, q, r = s[6], s[7], s[8], s[9], s[10], s[11]
        sphi, cphi, sth, cth, spsi, cpsi = sin(phi), cos(phi), sin(th), cos(th), sin(psi), cos(psi)
        tth = sth / cth
        return [s[3], s[4], s[5],
                a * (cpsi * cphi * sth + sphi * spsi),
                a * (spsi * cphi * sth - sphi * cpsi),
                a * (cth * cphi) - g,
                pp + q * sphi * tth + r * cphi * tth,
                q * cphi - r * sphi,
                (q * sphi + r * cphi) / cth,
                (iy - iz) / ix * q * r + bl / ix * (w4s - w2s) - jm / ix * q * omega_r,
                (iz - ix) / iy * pp * r + bl / iy * (w3s - w1s) - jm / iy * pp * omega_r,
                (ix - iy) / iz * pp * q + dr / iz * (-w1s + w2s - w3s + w4s)]

    return rhs


def control(p, k, s, pos, vel):
    """The cascaded PD controller of src/models/cascaded_pd_controller.cpp."""
    td_xy, td_z, td_tilt, td_yaw, tilt_limit, min_cos_tilt = 0.5, 0.2, 0.2, 0.2, 0.5, 0.5
    sphi, cphi = math.sin(s[6]), math.cos(s[6])
    sth, cth = math.sin(s[7]), math.cos(s[7])
    spsi, cpsi = math.sin(s[8]), math.cos(s[8])
    ex, ey, ez = pos[0] - s[0], pos[1] - s[1], pos[2] - s[2]
    dex, dey, dez = vel[0] - s[3], vel[1] - s[4], vel[2] - s[5]
    ehx, ehy = cpsi * ex + spsi * ey, -spsi * ex + cpsi * ey
    dehx, dehy = cpsi * dex + spsi * dey, -spsi * dex + cpsi * dey
    theta_set = tilt_limit * math.tanh(k[0] * (ehx + td_xy * dehx) / tilt_limit)
    phi_set = tilt_limit * math.tanh(k[1] * (ehy + td_xy * dehy) / tilt_limit)
    tilt = max(cphi * cth, min_cos_tilt)
    thrust = max(0.0, (p["mass"] * p["g"] + k[2] * (ez + td_z * dez)) / tilt)
    pp, q, r = s[9], s[10], s[11]
    phidot = pp + (q * sphi + r * cphi) * sth / cth
    thetadot = q * cphi - r * sphi
    psidot = (q * sphi + r * cphi) / cth
    tau_phi = k[3] * (phi_set - s[6] - td_tilt * phidot)
    tau_theta = k[4] * (theta_set - s[7] - td_tilt * thetadot)
    tau_psi = k[5] * (math.remainder(-s[8], 2.0 * math.pi) - td_yaw * psidot)
    base = thrust / (4.0 * p["b"])
    roll = tau_phi / (2.0 * p["b"] * p["arm"])
    pitch = tau_theta / (2.0 * p["b"] * p["arm"])
    yaw = tau_psi / (4.0 * p["d"])
    wmax = p["omega_max"] ** 2
    w = (base - pitch - yaw, base - roll + yaw, base + pitch - yaw, base + roll + yaw)
    return [math.sqrt(min(max(x, 0.0), wmax)) for x in w]


def scipy_flight(p, ref_t, ref_xyz, gains):
    """One closed-loop flight, L1 reward, as src/models/flight.cpp."""
    dt = p["dt"]
    steps = int(math.floor(ref_t[-1] / dt * (1.0 + 1e-12)))
    spline = CubicSpline(ref_t, ref_xyz, bc_type="natural")
    times = np.minimum(np.arange(steps + 1) * dt, ref_t[-1])
    pos, vel = spline(times).tolist(), spline(times, 1).tolist()
    rhs = make_rhs(p)
    s = [ref_xyz[0][0], ref_xyz[0][1], ref_xyz[0][2]] + [0.0] * 9
    ret, worst = 0.0, 3.0 * p["max_err"]
    for k in range(steps):
        omega = control(p, gains, s, pos[k], vel[k])
        sol = solve_ivp(rhs, (0.0, dt), s, method="DOP853", rtol=p["rtol"], atol=p["atol"],
                        args=tuple(omega))
        if not sol.success:
            return ret - worst * (steps - k), k
        s = sol.y[:, -1].tolist()
        ref = pos[k + 1]
        if (not all(map(math.isfinite, s)) or abs(s[6]) > 1.4 or abs(s[7]) > 1.4
                or any(abs(s[c] - ref[c]) > p["max_err"] for c in range(3))):
            return ret - worst * (steps - k), k
        ret -= abs(s[0] - ref[0]) + abs(s[1] - ref[1]) + abs(s[2] - ref[2])
    return ret, steps


def section_quadrotor(lib, flights):
    rho0 = [1.0, -1.0, 80.0, 0.8, 0.8, 1.6]
    p = lib.parameters()
    if p["gamma"] != 1.0:
        sys.exit("this script flies the default discount 1")
    ref_t, ref_xyz = lib.reference()
    c_ret = lib.flight(rho0)  # warm-up
    ratios, c_times, py_times = [], [], []
    for _ in range(flights):
        reps = 20  # C flights per SciPy flight, so that the C time is not a single short sample
        t0 = cpu()
        for _ in range(reps):
            c_ret = lib.flight(rho0)
        tc = (cpu() - t0) / reps
        t0 = cpu()
        py_ret, _ = scipy_flight(p, ref_t, ref_xyz, rho0)
        tp = cpu() - t0
        c_times.append(tc)
        py_times.append(tp)
        ratios.append(tp / tc)
    rel = abs(py_ret - c_ret) / abs(c_ret)
    if rel > 1e-5:
        sys.exit(f"the SciPy flight does not fly the library's model: return {py_ret} vs {c_ret}")
    row("one 40 s quadrotor flight, rho0: libnpgpe rk8pd vs SciPy solve_ivp DOP853 + Python RHS, "
        f"rtol = atol = {p['rtol']:g}, ZOH {p['dt']:g} s (ms)",
        f"{1e3 * np.median(c_times):.2f}", f"{1e3 * np.median(py_times):.0f}",
        f"{np.median(ratios):.0f}x faster", ">= 100x")
    row("quadrotor rho0 L1 return, libnpgpe vs SciPy (agreement of the two integrations)",
        f"{c_ret:.6f}", f"{py_ret:.6f}", f"rel. diff {rel:.1e}", "same model")


# ---- Table I in numpy ----------------------------------------------------------

X0, T, GAMMA, SIGMA, MU0, TOL, CAP = 10.0, 30, 0.95, 0.01, -0.1, 0.01, 1000

METHODS = {  # key: (label, kind, returns per step = factor * N)
    "npgpe_bh": ("N-PGPE(b_H*)", "newton", 2),
    "npgpe_0": ("N-PGPE(0)", "newton0", 2),
    "natural_3": ("natural PGPE a=3", "natural", 1),
    "npgpe_bh_antithetic": ("N-PGPE(b_H*) antithetic", "antithetic", 2),
    "pgpe_2e-4": ("PGPE a=2e-4", "pgpe", 1),
}


def lqr_returns(theta):
    """One 30-step episode per policy, the whole batch at once."""
    x = np.full_like(theta, X0)
    J = np.zeros_like(theta)
    u = np.empty_like(theta)
    w = 1.0
    for _ in range(T):
        np.multiply(theta, x, out=u)
        J -= w * (x * x + u * u)
        x += u
        w *= GAMMA
    return J


def theta_star():
    def J(th):  # closed form of the scalar problem
        a = GAMMA * (1.0 + th) ** 2
        s = T if abs(a - 1.0) < 1e-15 else (1.0 - a ** T) / (1.0 - a)
        return X0 * X0 * (1.0 + th * th) * s
    return minimize_scalar(J, bounds=(-1.0, 0.0), method="bounded", options={"xatol": 1e-12}).x


def baseline(R, w2):
    """Optimal baseline sum R w^2 / sum w^2 (Eq. (1), Theorem IV.1)."""
    return np.dot(R, w2) / np.sum(w2)


def gradient(z, R, with_baseline=True):
    g = z / SIGMA
    b = baseline(R, g * g) if with_baseline else 0.0
    return np.mean(g * (R - b))


def hessian(z, R, with_baseline=True):
    G = (z * z - 1.0) / (SIGMA * SIGMA)
    b = baseline(R, G * G) if with_baseline else 0.0
    return np.mean(G * (R - b))


def newton_move(grad, hess):
    """Modified Newton step for d = 1: the curvature forced negative."""
    return grad / abs(hess) if hess != 0.0 else 0.0


def numpy_run(kind, n, rng, target):
    mu = MU0
    for it in range(1, CAP + 1):
        if kind in ("newton", "newton0"):
            z = rng.standard_normal(2 * n)
            R = lqr_returns(mu + SIGMA * z)
            mu += newton_move(gradient(z[:n], R[:n]), hessian(z[n:], R[n:], kind == "newton"))
        elif kind == "antithetic":
            z = rng.standard_normal(n)  # n pairs: n/2 for the gradient, n/2 for the Hessian
            Rp, Rm = lqr_returns(mu + SIGMA * z), lqr_returns(mu - SIGMA * z)
            h = n // 2
            grad = gradient(z[:h], 0.5 * Rp[:h] - 0.5 * Rm[:h], with_baseline=False)
            mu += newton_move(grad, hessian(z[h:], 0.5 * Rp[h:] + 0.5 * Rm[h:]))
        else:
            z = rng.standard_normal(n)
            grad = gradient(z, lqr_returns(mu + SIGMA * z))
            mu += 3.0 * SIGMA * SIGMA * grad if kind == "natural" else 2e-4 * grad
        if not math.isfinite(mu) or abs(mu) > 1e3 or abs(mu - target) < TOL:
            return it
    return CAP


VARIANTS = {  # how the C loop gets its returns (bench_optimizer table1)
    "lib": ([], "npgpe_lqr_return per sample, as npgpe-table1"),
    "host": (["--host-lqr"], "the host's own scalar loop per sample"),
    "batch": (["--host-batch"], "batch calls, the host's loop vectorized over the batch"),
}


def section_table1(bench, runs, sizes, methods, variants):
    target = theta_star()
    keys = [k for k in METHODS if k in methods]
    cmd = [bench, "table1", str(runs), ",".join(map(str, sizes)), ",".join(keys)]
    c_cells = {}
    for v in variants:
        out = subprocess.run(cmd + VARIANTS[v][0], check=True, capture_output=True, text=True).stdout
        for line in out.splitlines():
            f = line.split("\t")
            if f[0] == "table1":
                c_cells[(v, f[1], int(f[2]))] = (int(f[4]), float(f[6]))
    tot = {v: [0.0, 0] for v in variants + ["np"]}
    for key in keys:
        label, kind, factor = METHODS[key]
        for n in sizes:
            rng = np.random.default_rng(1234 + n)
            steps = 0
            t0 = cpu()
            for _ in range(runs):
                steps += numpy_run(kind, n, rng, target)
            t_np = cpu() - t0
            per_np = t_np / steps
            tot["np"][0] += t_np
            tot["np"][1] += steps
            per = {}
            for v in variants:
                c_steps, t_c = c_cells[(v, key, n)]
                per[v] = t_c / c_steps
                tot[v][0] += t_c
                tot[v][1] += c_steps
            others = "; ".join(f"{v} {1e6 * per[v]:.0f} us ({per_np / per[v]:.1f}x)" for v in variants[1:])
            row(f"Table I, {label}, N={n} ({factor * n} returns/step), {runs} runs: us per iteration, "
                f"mean iterations C {c_cells[(variants[0], key, n)][0] / runs:.1f} / numpy {steps / runs:.1f}",
                f"{1e6 * per[variants[0]]:.0f}" + (f" ({others})" if others else ""),
                f"{1e6 * per_np:.0f}", f"{per_np / per[variants[0]]:.2f}x faster", ">= 3x")
    per = {k: v[0] / v[1] for k, v in tot.items() if v[1]}
    for v in variants:
        row(f"Table I subset ({runs} runs x N in {{{', '.join(map(str, sizes))}}} x {len(keys)} columns), "
            f"C returns from {VARIANTS[v][1]}: CPU s (iterations C {tot[v][1]} / numpy {tot['np'][1]})",
            f"{tot[v][0]:.3g}", f"{tot['np'][0]:.3g}", f"{per['np'] / per[v]:.2f}x faster per iteration",
            ">= 3x" if v == "lib" else "")


def section_profile(bench, n):
    """Per sample, where one N-PGPE iteration at N per estimate spends its time."""
    f = subprocess.run([bench, "table1-profile", str(n)], check=True, capture_output=True,
                       text=True).stdout.split()
    c_ask, c_roll, c_tell, c_step = map(float, f[2:6])
    rng = np.random.default_rng(5)
    iters, m = 40, 2 * n
    t = np.zeros(3)
    mu = MU0
    for _ in range(iters):
        t0 = cpu()
        z = rng.standard_normal(m)
        theta = mu + SIGMA * z
        t1 = cpu()
        R = lqr_returns(theta)
        t2 = cpu()
        mu += newton_move(gradient(z[:n], R[:n]), hessian(z[n:], R[n:]))
        t3 = cpu()
        t += (t1 - t0, t2 - t1, t3 - t2)
    p_draw, p_roll, p_est = 1e9 * t / (iters * m)
    row(f"where an N-PGPE(b_H*) iteration at N={n} goes, ns per sample: C batch calls "
        "(ask / host rollout / tell / step) vs numpy (draw / rollout / estimates and step)",
        f"{c_ask + c_roll + c_tell + c_step:.1f} = {c_ask:.1f} / {c_roll:.1f} / {c_tell:.1f} / {c_step:.1f}",
        f"{p_draw + p_roll + p_est:.1f} = {p_draw:.1f} / {p_roll:.1f} / {p_est:.1f}",
        f"{(p_draw + p_roll + p_est) / (c_ask + c_roll + c_tell + c_step):.2f}x faster", "")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lib", required=True, help="path of libnpgpe.so")
    ap.add_argument("--bench", required=True, help="path of bench_optimizer")
    ap.add_argument("--flights", type=int, default=3, help="SciPy flights (each about 2 s)")
    ap.add_argument("--runs", type=int, default=10, help="Table I runs per cell")
    ap.add_argument("--sizes", default="100,1000,10000", help="Table I N values")
    ap.add_argument("--methods", default=",".join(METHODS), help="Table I columns")
    ap.add_argument("--variants", default="lib,host,batch",
                    help="C loops: lib (npgpe_lqr_return), host (own scalar loop), batch (batch calls)")
    ap.add_argument("--skip", default="", help="comma-separated sections to skip: quadrotor,table1")
    a = ap.parse_args()
    for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        if os.environ.get(v) != "1":
            sys.exit(f"run with {v}=1 (tests/bench/run.sh does): one core, and thread CPU time is then all the time")
    lib = Library(a.lib)
    skip = a.skip.split(",")
    if "quadrotor" not in skip:
        section_quadrotor(lib, a.flights)
    if "table1" not in skip:
        section_table1(a.bench, a.runs, [int(s) for s in a.sizes.split(",")], a.methods.split(","),
                       a.variants.split(","))
        section_profile(a.bench, 10000)


if __name__ == "__main__":
    main()
