#!/usr/bin/python3
"""libnpgpe beside its peers: CMA-ES (Debian's python3-cmaes, default
population) and NLopt BOBYQA (python3-nlopt), on test functions defined as in
NLopt's test/testfuncs.c and pycma's fitness_functions.py, d = 2 to 10, on the
bundled LQR and on the quadrotor, each deterministic and noisy. Every method
gets the same x0, the same initial step (libnpgpe's and CMA-ES's sigma0,
BOBYQA's initial trust radius), the same evaluation budget and the same seeds.

    bench_peers.py LIBNPGPE.so [--seeds N] [--npgpe baseline|recommended|shaped|both]
                   [--only TEXT,...] [--noisy both|no|only] [--methods LIST]
                   [--budget E]

Deterministic instances: median evaluations until the method's incumbent (the
best point it evaluated, or its current mean for the two distribution-based
methods, whichever is better) has f - f* < 1e-6; a run that does not get
there within the budget counts as infinite ("-" when the median is). Noisy
instances (additive Gaussian noise of sd 1 % of f(x0) - f*): median true error
f(x) - f* of the point the method returns after 1e4 evaluations (the mean for
libnpgpe and CMA-ES, the best point seen for BOBYQA; for libnpgpe, with the
budget set, npgpe_get_average_mean: the average of its means over the last
fifth of the budget where it lies within one sigma of the mean; with
--average grid, no budget set, the average from the largest point of its
grid at or below 4/5 of the returns told), with the count of seeds
whose error is below 0.01 (f(x0) - f*). The quadrotor has no known f*: its
rows give the median true cost -R of that point instead, both ways.

libnpgpe "baseline" is the configuration the library offered before sample
reuse: Newton, regression estimator, antithetic pairs, line search, sigma
adaptation, batch 2 (1 + d(d+1)/2); "recommended" is npgpe_create_recommended;
"shaped" is npgpe_create_recommended with sigma shaped by the Hessian
(npgpe_set_sigma_shape).
Functions are minimized; libnpgpe maximizes -f.
"""
import argparse
import ctypes as C
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cmaes_alternative import Lqr, Quad, arr, load  # noqa: E402  the bundled models through ctypes

TARGET = 1e-6
NOISY_BUDGET = 10000


# ---- test functions (minimized; f* and x0 with each) ------------------------

def sphere(x):  # pycma fitness_functions.sphere
    return float(x @ x)


def elli(x, cond=1e6):  # pycma elli: axis ratio 1e3
    d = len(x)
    w = cond ** (np.arange(d) / (d - 1))
    return float(w @ (x * x))


def rosen(x):  # pycma rosen / NLopt generalized Rosenbrock
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1.0 - x[:-1]) ** 2))


def convex_cosh(x):  # NLopt convexcosh_f: prod cosh((x_i - i)(i + 1)), f* = 1 at x_i = i
    i = np.arange(len(x))
    return float(np.prod(np.cosh((x - i) * (i + 1))))


def branin(x):  # NLopt branin_f (its variant), f* = 0 at (1, 0)
    a = 1 - 2 * x[1] + 0.05 * math.sin(4 * math.pi * x[1]) - x[0]
    b = x[1] - 0.5 * math.sin(2 * math.pi * x[0])
    return a * a + b * b


def box_betts(x):  # NLopt boxbetts_f, f* = 0 at (1, 10, 1)
    i = np.arange(1, 11)
    g = np.exp(-0.1 * i * x[0]) - np.exp(-0.1 * i * x[1]) - (np.exp(-0.1 * i) - np.exp(-1.0 * i)) * x[2]
    return float(g @ g)


class Function:
    def __init__(self, name, f, x0, step, fstar=0.0):
        self.name, self.f, self.x0, self.step, self.fstar = name, f, np.array(x0, float), step, fstar
        self.dim = len(self.x0)

    def value(self, x):
        return self.f(np.asarray(x, float))


def rotated(f, d, seed=12):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(d, d)))
    return lambda x: f(q @ x)


class Model:
    """A bundled model as a minimization: f = -R, f* = -R(K*) for the LQR."""

    def __init__(self, model, step, fstar=None):
        self.m, self.name, self.step, self.dim = model, model.name, step, model.dim
        self.x0 = np.array(model.mu0, float)
        self.fstar = fstar

    def value(self, x):
        return -self.m.value(np.asarray(x, float))


def instances(lib):
    out = []
    for d in (2, 5, 10):
        out.append(Function("sphere d=%d" % d, sphere, np.ones(d), 0.5))
    for d in (5, 10):
        out.append(Function("elli d=%d" % d, elli, np.ones(d), 0.5))
        out.append(Function("rotated elli d=%d" % d, rotated(elli, d), np.ones(d), 0.5))
    for d in (2, 5, 10):
        out.append(Function("rosen d=%d" % d, rosen, np.zeros(d), 0.5))
    for d in (5, 10):
        out.append(Function("convex cosh d=%d" % d, convex_cosh, np.arange(d) + 0.1, 0.1, 1.0))
    out.append(Function("branin d=2", branin, [0.5, 0.5], 0.1))
    out.append(Function("box-betts d=3", box_betts, [1.1, 9.5, 1.1], 0.1))
    lqr = Lqr(lib, "LQR 2x2", 2, 2, [1.0, 0.2, -0.1, 0.9], [1.0, 0.0, 0.3, 1.0], [1, 0, 0, 1],
              [1, 0, 0, 1], [10.0, -5.0], [-0.1, 0, 0, -0.1], 0)
    out.append(Model(lqr, 0.01, -lqr.value(lqr.star)))
    out.append(Model(Quad(lib, math.nan, 0), 0.01))
    return out


# ---- the three methods: each returns an Oracle's record ----------------------

class Oracle:
    """Counts evaluations, adds the noise, tracks the deterministic incumbent."""

    def __init__(self, inst, noise_sd, seed, budget):
        self.inst, self.sd, self.budget = inst, noise_sd, budget
        self.rng = np.random.default_rng(seed * 7919 + 17)
        self.n = 0
        self.hit = None  # evaluations when the incumbent first reached the target
        self.known = inst.fstar is not None
        self.best_x, self.best_seen = np.array(inst.x0), math.inf  # by the returns the method saw

    def __call__(self, x):
        self.n += 1
        f = self.inst.value(x)
        if not math.isfinite(f):  # an overflowing f (convex cosh far out): a huge finite loss for everyone
            f = 1e300
        self.check(f)
        seen = f + (self.rng.normal(0.0, self.sd) if self.sd > 0 else 0.0)
        if seen < self.best_seen:
            self.best_x, self.best_seen = np.array(x), seen
        return seen

    def check(self, f):
        if self.hit is None and self.sd == 0 and self.known and f - self.inst.fstar < TARGET:
            self.hit = self.n

    def check_mean(self, mean):
        if self.sd == 0 and self.known and self.hit is None:
            self.check(self.inst.value(mean))

    def done(self):
        return self.n >= self.budget or self.hit is not None


def run_bobyqa(inst, o, seed):
    import nlopt  # the peers only when asked for (--methods)

    opt = nlopt.opt(nlopt.LN_BOBYQA, inst.dim)
    opt.set_min_objective(lambda x, g: o(x))
    opt.set_initial_step(inst.step)
    opt.set_maxeval(o.budget)
    if o.sd == 0 and o.known:
        opt.set_stopval(inst.fstar + 0.5 * TARGET)
    opt.set_xtol_rel(0.0)
    opt.set_ftol_abs(0.0)
    try:
        opt.optimize(inst.x0.copy())
    except (nlopt.RoundoffLimited, RuntimeError, ValueError):
        pass  # BOBYQA's answer is its best point either way
    return o.best_x


def run_cmaes(inst, o, seed):
    from cmaes import CMA

    opt = CMA(mean=inst.x0.copy(), sigma=inst.step, seed=seed)
    while not o.done():
        told = []
        for _ in range(opt.population_size):
            x = opt.ask()
            told.append((x, o(x)))
        opt.tell(told)
        o.check_mean(opt._mean)  # python3-cmaes keeps its mean private
        if opt.should_stop():
            break
    return np.array(opt._mean)


class Npgpe:
    def __init__(self, path):
        lib = C.CDLL(path)
        dp, vp, u64p = C.POINTER(C.c_double), C.c_void_p, C.POINTER(C.c_uint64)
        lib.npgpe_create.argtypes = [C.POINTER(vp), C.c_int, C.c_size_t, dp, dp, C.c_size_t, C.c_uint64]
        self.recommended = hasattr(lib, "npgpe_create_recommended")
        self.shaped = hasattr(lib, "npgpe_set_sigma_shape")
        if self.recommended:
            lib.npgpe_create_recommended.argtypes = [C.POINTER(vp), C.c_size_t, dp, dp, C.c_uint64]
        for f in ("npgpe_set_antithetic", "npgpe_set_estimator", "npgpe_set_step_control",
                  "npgpe_set_sigma_adaptation") + (("npgpe_set_sigma_shape",) if self.shaped else ()):
            getattr(lib, f).argtypes = [vp, C.c_int]
        lib.npgpe_destroy.argtypes = [vp]
        lib.npgpe_asks_left.argtypes = [vp]
        lib.npgpe_asks_left.restype = C.c_size_t
        lib.npgpe_iteration.argtypes = [vp]
        lib.npgpe_iteration.restype = C.c_size_t
        lib.npgpe_sample_batch.argtypes = [vp, C.c_size_t, dp, u64p]
        lib.npgpe_report_batch.argtypes = [vp, C.c_size_t, u64p, dp]
        lib.npgpe_step.argtypes = [vp]
        lib.npgpe_discard_batch.argtypes = [vp]
        lib.npgpe_get_mean.argtypes = [vp, dp]
        self.average = hasattr(lib, "npgpe_get_average_mean")
        self.budgeted = True  # --average budget: the noisy runs set the budget
        if self.average:
            lib.npgpe_get_average_mean.argtypes = [vp, dp]
            lib.npgpe_set_max_evaluations.argtypes = [vp, C.c_uint64]
        self.lib = lib

    def create(self, config, inst, seed):
        lib, d, h = self.lib, inst.dim, C.c_void_p()
        _, mu0 = arr(inst.x0)
        _, sig = arr(np.full(d, inst.step))
        if config in ("recommended", "shaped"):
            assert lib.npgpe_create_recommended(C.byref(h), d, mu0, sig, seed) == 0
            if config == "shaped":
                assert lib.npgpe_set_sigma_shape(h, 1) == 0
        else:
            batch = 2 * (1 + d * (d + 1) // 2)
            assert lib.npgpe_create(C.byref(h), 2, d, mu0, sig, batch, seed) == 0
            lib.npgpe_set_antithetic(h, 1)
            lib.npgpe_set_estimator(h, 1)
            lib.npgpe_set_step_control(h, 1)
            lib.npgpe_set_sigma_adaptation(h, 1)
        return h

    def run(self, config, inst, o, seed):
        lib, d = self.lib, inst.dim
        h = self.create(config, inst, seed)
        # Under noise the answer is the average of the last fifth's means,
        # of the budget (or, --average grid, without one).
        average = self.average and o.sd > 0
        if average and self.budgeted:
            assert lib.npgpe_set_max_evaluations(h, o.budget) == 0
        mean, mp = arr(np.zeros(d))
        iteration = 0
        while not o.done():
            k = min(lib.npgpe_asks_left(h), o.budget - o.n)
            if k == 0 and lib.npgpe_asks_left(h) > 0:
                break
            thetas, tp = arr(np.zeros((k, d)))
            ids = (C.c_uint64 * k)()
            assert lib.npgpe_sample_batch(h, k, tp, ids) == 0
            rets, rp = arr(np.array([-o(t) for t in thetas]))
            assert lib.npgpe_report_batch(h, k, ids, rp) == 0
            if lib.npgpe_asks_left(h) > 0:
                continue
            if lib.npgpe_step(h) != 0:
                lib.npgpe_discard_batch(h)
            if lib.npgpe_iteration(h) != iteration:
                iteration = lib.npgpe_iteration(h)
                lib.npgpe_get_mean(h, mp)
                o.check_mean(mean)
        (lib.npgpe_get_average_mean if average else lib.npgpe_get_mean)(h, mp)
        lib.npgpe_destroy(h)
        return mean.copy()


# ---- the table -------------------------------------------------------------

def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def row(inst, method, run, noisy, seeds, budget_det):
    f0 = inst.value(inst.x0)
    scale = abs(f0 - inst.fstar) if inst.fstar is not None else abs(f0)
    sd = 0.01 * scale if noisy else 0.0
    budget = NOISY_BUDGET if noisy or inst.fstar is None else budget_det
    vals = []
    for s in range(seeds):
        o = Oracle(inst, sd, 1000 + s, budget)
        x = run(inst, o, 1000 + s)
        if inst.fstar is None:
            vals.append(inst.value(x))
        elif noisy:
            vals.append(inst.value(x) - inst.fstar)
        else:
            vals.append(o.hit if o.hit is not None else math.inf)
    m = median(vals)
    if inst.fstar is None:
        cell, ok = "%.4g" % m, ""
    elif noisy:
        cell, ok = "%.3g" % m, "%d/%d" % (sum(v < 0.01 * scale for v in vals), seeds)
    else:
        cell, ok = ("-" if math.isinf(m) else "%.0f" % m), "%d/%d" % (sum(math.isfinite(v) for v in vals), seeds)
    return cell, ok, m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("lib")
    ap.add_argument("--seeds", type=int, default=15)
    ap.add_argument("--npgpe", choices=("baseline", "recommended", "shaped", "both"), default="both")
    ap.add_argument("--methods", default="npgpe,cmaes,bobyqa")
    ap.add_argument("--only", default="", help="comma-separated parts of instance names")
    ap.add_argument("--noisy", choices=("both", "no", "only"), default="both")
    ap.add_argument("--budget", type=int, default=30000, help="deterministic budget per run")
    ap.add_argument("--average", choices=("budget", "grid"), default="budget",
                    help="libnpgpe's noisy answer: the average of the budget's last fifth (the budget "
                    "set), or that of the grid's window without a budget")
    a = ap.parse_args()
    np_ = Npgpe(a.lib)
    np_.budgeted = a.average == "budget"
    methods = []
    if "npgpe" in a.methods:
        configs = {"both": ("baseline", "recommended"), "baseline": ("baseline",),
                   "recommended": ("recommended",), "shaped": ("shaped",)}[a.npgpe]
        for c in configs:
            if (c == "recommended" and not np_.recommended) or (c == "shaped" and not np_.shaped):
                continue
            methods.append(("libnpgpe " + c, lambda i, o, s, c=c: np_.run(c, i, o, s)))
    if "cmaes" in a.methods:
        methods.append(("CMA-ES", run_cmaes))
    if "bobyqa" in a.methods:
        methods.append(("BOBYQA", run_bobyqa))
    print("| instance | noise | " + " | ".join(m for m, _ in methods) + " | best |")
    print("|---|---|" + "---|" * (len(methods) + 1))
    for inst in instances(load(a.lib)):
        if a.only and not any(w in inst.name for w in a.only.split(",")):
            continue
        for noisy in {"both": (False, True), "no": (False,), "only": (True,)}[a.noisy]:
            cells = [row(inst, m, r, noisy, a.seeds, a.budget) for m, r in methods]
            ms = [c[2] for c in cells]
            best = methods[int(np.argmin(ms))][0] if min(ms) < math.inf else "none"
            kind = "1 %" if noisy else "0"
            print("| %s | %s | %s | %s |" % (inst.name, kind,
                                         " | ".join(c[0] + (" (%s)" % c[1] if c[1] else "") for c in cells),
                                         best), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
