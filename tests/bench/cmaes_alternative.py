#!/usr/bin/python3
"""CMA-ES (Debian's python3-cmaes, default population) on the problems of
bench_sample_efficiency.c, evaluated by libnpgpe's own models through ctypes:
the same dynamics, the same starting mean, sigma0, noise, budget, target and
seeds. Prints the same tab-separated rows with method "CMA-ES".

    cmaes_alternative.py LIBNPGPE.so [--seeds N] [--problems lqr1,lqr2,quad]
                         [--quad-target R] [--quad-budget E]
"""
import argparse
import ctypes as C
import math
import sys

import numpy as np
from cmaes import CMA


def load(path):
    lib = C.CDLL(path)
    dp = C.POINTER(C.c_double)
    lib.npgpe_lqr_create.argtypes = [C.POINTER(C.c_void_p), C.c_size_t, C.c_size_t, dp, dp, dp, dp, dp,
                                     C.c_double, C.c_size_t]
    lib.npgpe_lqr_return.argtypes = [C.c_void_p, dp, dp]
    lib.npgpe_lqr_optimal_gain.argtypes = [C.c_void_p, dp]
    lib.npgpe_quadrotor_create.argtypes = [C.POINTER(C.c_void_p), C.c_int]
    lib.npgpe_quadrotor_return.argtypes = [C.c_void_p, dp, dp]
    return lib


def arr(x):
    a = np.ascontiguousarray(x, dtype=np.float64)
    return a, a.ctypes.data_as(C.POINTER(C.c_double))


class Model:
    """A model handle self.h whose return function is self.ret(h, theta, out)."""

    def value(self, theta):
        _, p = arr(theta)
        self.ret(self.h, p, C.byref(self.out))
        return self.out.value


class Lqr(Model):
    def __init__(self, lib, name, n, m, A, B, Q, R, x0, mu0, budget):
        self.lib, self.name, self.dim, self.budget = lib, name, n * m, budget
        self.mu0 = np.array(mu0, dtype=float)
        self.h = C.c_void_p()
        keep = [arr(v) for v in (A, B, Q, R, x0)]
        assert lib.npgpe_lqr_create(C.byref(self.h), n, m, *[k[1] for k in keep], 0.95, 30) == 0
        self.star, p = arr(np.zeros(n * m))
        assert lib.npgpe_lqr_optimal_gain(self.h, p) == 0
        self.out, self.ret = C.c_double(), lib.npgpe_lqr_return

    def reached(self, mu):
        return bool(np.all(np.abs(mu - self.star) < 0.01))


class Quad(Model):
    def __init__(self, lib, target, budget):
        self.lib, self.name, self.dim, self.budget, self.target = lib, "quadrotor d1", 6, budget, target
        self.mu0 = np.array([1, -1, 80, 0.8, 0.8, 1.6], dtype=float)
        self.h = C.c_void_p()
        assert lib.npgpe_quadrotor_create(C.byref(self.h), 1) == 0
        self.out, self.ret = C.c_double(), lib.npgpe_quadrotor_return

    def reached(self, mu):
        return self.value(mu) >= self.target


def run(problem, sigma0, noise, seed):
    """Episodes until the CMA mean reaches the target, or 0 if the budget runs out."""
    rng = np.random.default_rng(seed * 7919 + 17)
    opt = CMA(mean=problem.mu0.copy(), sigma=sigma0, seed=seed)
    episodes = 0
    while episodes < problem.budget:
        told = []
        for _ in range(opt.population_size):
            x = opt.ask()
            r = problem.value(x) + (rng.normal(0.0, noise) if noise > 0 else 0.0)
            told.append((x, -r))  # CMA minimizes
            episodes += 1
        opt.tell(told)
        if problem.reached(opt._mean):
            return episodes
    return 0


def report(problem, name, sigma0, noise, seeds):
    e = [run(problem, sigma0, noise, 1000 + s) for s in range(seeds)]
    ok = sum(1 for v in e if v)
    vals = np.array([v if v else math.inf for v in e], dtype=float)
    q1, med, q3 = (np.quantile(vals, q) if np.isfinite(np.sort(vals)[int(math.ceil(q * (seeds - 1)))]) else math.inf
                   for q in (0.25, 0.5, 0.75))
    print("%s\tCMA-ES\t%.0f\t%.0f\t%.0f\t%d/%d" % (name, med, q1, q3, ok, seeds), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lib")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--problems", default="lqr1,lqr2,quad")
    ap.add_argument("--quad-target", type=float, default=math.nan)
    ap.add_argument("--quad-budget", type=int, default=40000)
    ap.add_argument("--noisy", choices=("both", "no", "only"), default="both",
                    help="deterministic problems, noisy ones, or both")
    a = ap.parse_args()
    lib = load(a.lib)
    problems = []
    if "lqr2" in a.problems:  # CMA-ES in python3-cmaes needs d >= 2: the scalar LQR is compared with Table I
        problems.append(Lqr(lib, "LQR 2x2", 2, 2, [1.0, 0.2, -0.1, 0.9], [1.0, 0.0, 0.3, 1.0], [1, 0, 0, 1],
                            [1, 0, 0, 1], [10.0, -5.0], [-0.1, 0, 0, -0.1], 400000))
    if "quad" in a.problems and not math.isnan(a.quad_target):
        q = Quad(lib, a.quad_target, a.quad_budget)
        q.noise = 0.01 * abs(q.value(q.mu0))
        problems.append(q)
    for p in problems:
        for noisy in {"both": (False, True), "no": (False,), "only": (True,)}[a.noisy]:
            noise = (getattr(p, "noise", 1.0)) if noisy else 0.0
            report(p, p.name + (" noisy" if noisy else ""), 0.05 if noisy else 0.01, noise, a.seeds)


if __name__ == "__main__":
    sys.exit(main())
