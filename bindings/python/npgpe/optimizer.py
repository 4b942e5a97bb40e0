"""The optimizer handle (npgpe *) as a Python object."""

import ctypes

import numpy as np

from . import _lib
from ._lib import (Handle, NPGPEError, P, Status, c_double, c_enum, c_int, c_size_t, c_uint,
                   c_uint64, call, lib, query)


# The enums of npgpe.h (values are the ABI's).
Method = c_enum('Method', 'npgpe_method.', __name__, PGPE=0, NATURAL=1, NEWTON=2)
Baseline = c_enum('Baseline', 'npgpe_baseline.', __name__, NONE=0, OPTIMAL=1)
Estimator = c_enum('Estimator', 'npgpe_estimator (Newton only).', __name__,
                   SCORE=0, REGRESSION=1)
StepControl = c_enum('StepControl', 'npgpe_step_control (Newton only).', __name__,
                     UNIT=0, LINE_SEARCH=1, TRUST_REGION=2)
Safeguard = c_enum('Safeguard', 'npgpe_safeguard (Newton only).', __name__, NOISE=0, PAPER=1)
Option = c_enum('Option', 'npgpe_option: the options of Optimizer.set_option / get_option.',
                __name__, STEP_SIZE=0, GRADIENT_BASELINE=1, HESSIAN_BASELINE=2, DOUBLE_SAMPLING=3,
                ANTITHETIC=4, MAX_PENDING=5, EIGEN_FLOOR=6, ESTIMATOR=7, STEP_CONTROL=8,
                SIGMA_ADAPTATION=9, CANDIDATE_EVALUATIONS=10, SAFEGUARD=11, BASELINE_SPLIT=12,
                SAMPLE_REUSE=13, ADAPTIVE_SAMPLING=14, STEP_WORK=15, SIGMA_SHAPE=16)
StopReason = c_enum('StopReason',
                    'npgpe_stop_reason: why Optimizer.should_stop() says a run is over.',
                    __name__, NONE=0, MAX_EVALUATIONS=1, TARGET=2, XTOL=3, NO_PROGRESS=4)
StepFlags = c_enum('StepFlags', 'NPGPE_FLAG_* bits of Optimizer.step_flags.', __name__,
                   flag=True, HESSIAN_MODIFIED=1, SCORE_FALLBACK=2, STEP_SHORTENED=4,
                   STEP_EXTENDED=8, STEP_REJECTED=16, NOISE_LIMITED=32, NO_INFORMATION=64,
                   MOVED_TO_BEST=128)


def _vector(x, n, name, scalar_ok=False):
    """x as a contiguous 1-D float64 array of n elements (any n if None); a
    number is repeated n times if scalar_ok. TypeError / ValueError name `name`."""
    if x is None:
        raise TypeError('%s must be %s, not None' % (name, 'a sequence of numbers' if n is None
                                                        else '%d numbers' % n))
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError('%s must be numbers, got %r' % (name, type(x).__name__)) from None
    if a.ndim == 0 and scalar_ok and n is not None:
        a = np.full(n, float(a))
    if a.ndim != 1:
        raise ValueError('%s must be 1-D, got shape %s' % (name, a.shape))
    if n is not None and a.size != n:
        raise ValueError('%s must have %d elements, not %d' % (name, n, a.size))
    return np.ascontiguousarray(a)


def _number(x, name):
    """x as a float; TypeError naming `name` if it is not a real number."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        try:
            return float(np.asarray(x, dtype=np.float64).item())
        except (TypeError, ValueError):
            raise TypeError('%s must be a real number, got %r' % (name, type(x).__name__)) from None
    return float(x)


def _integer(x, name, lo=0, hi=2**64):
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        raise TypeError('%s must be an integer, got %r' % (name, type(x).__name__))
    if not lo <= int(x) < hi:
        raise ValueError('%s must be in [%d, %d), got %d' % (name, lo, hi, int(x)))
    return int(x)


def _dptr(a):
    return a.ctypes.data_as(P(c_double))


def _on(on):
    return int(bool(on))


def _setter(function, convert):
    """The method set_<option>(value): function(handle, convert(value))."""
    def set_option(self, value):
        self._call(function, convert(value))
    set_option.__name__ = function[len('npgpe_'):]
    set_option.__qualname__ = 'Optimizer.' + set_option.__name__
    set_option.__doc__ = 'Calls %s.' % function
    return set_option


def _array_property(function, doc, matrix=False):
    """A read-only property: the dim doubles (dim x dim, row-major) function writes."""
    def get(self):
        out = np.empty((self._dim, self._dim) if matrix else self._dim)
        self._call(function, _dptr(out))
        return out
    return property(get, doc=doc)


class Optimizer(Handle):
    """A search distribution N(mu, diag(sigma^2)) driven by ask/tell.

    libnpgpe MAXIMIZES the returns told; with minimize=True every value going
    in (tell, tell_batch, optimize's objective, target_return) and coming out
    (best) is a cost instead, negated at the boundary.

        with Optimizer(mean0, sigma, batch_size=200, max_evaluations=5000) as opt:
            while opt.should_stop() == StopReason.NONE:   # Newton PGPE
                if opt.asks_left > 0:
                    theta, id = opt.ask()
                    opt.tell(id, objective(theta))
                else:
                    opt.step()
            theta, ret = opt.best

    or simply opt.optimize(objective, iterations=10). Options may be given as
    keywords (step_size=..., antithetic=True, bounds=(lower, upper),
    max_evaluations=..., ...) or set later with the set_* methods, before
    the first ask of a batch. Failures raise NPGPEError subclasses carrying
    the library's message; a refused create says which argument.
    """

    def __init__(self, mean0, sigma, batch_size, method=Method.NEWTON, seed=0, minimize=False,
                 **options):
        self._h = None
        mean0 = _vector(mean0, None, 'mean0')
        sigma = _vector(sigma, mean0.size, 'sigma', scalar_ok=True)
        batch_size = _integer(batch_size, 'batch_size')
        seed = _integer(seed, 'seed')
        try:
            method = int(Method(method))
        except ValueError:
            raise ValueError('method must be one of %s, got %r'
                             % (', '.join(m.name for m in Method), method)) from None
        h = ctypes.c_void_p()
        args = (method, mean0.size, _dptr(mean0), _dptr(sigma), batch_size, seed)
        call('npgpe_create', ctypes.byref(h), *args,
             message=lambda: _lib.refusal('npgpe_validate_create', *args))
        self._h = h
        self._dim = mean0.size
        self._sign = -1.0 if minimize else 1.0
        try:
            self.configure(**options)
        except Exception:
            self.close()
            raise

    @classmethod
    def recommended(cls, mean0, sigma, seed=0, minimize=False, **options):
        """Newton PGPE with the library's recommended options and a batch size it
        chooses (npgpe_create_recommended): the configuration for black-box
        objectives, deterministic or noisy, up to dim ~ 20."""
        mean0 = _vector(mean0, None, 'mean0')
        sigma = _vector(sigma, mean0.size, 'sigma', scalar_ok=True)
        seed = _integer(seed, 'seed')
        h = ctypes.c_void_p()
        args = (mean0.size, _dptr(mean0), _dptr(sigma), seed)
        call('npgpe_create_recommended', ctypes.byref(h), *args,
             message=lambda: _lib.refusal('npgpe_validate_create_recommended', *args))
        self = cls._adopt(h, minimize)
        try:
            self.configure(**options)
        except Exception:
            self.close()
            raise
        return self

    @classmethod
    def _adopt(cls, h, minimize=False):
        self = cls.__new__(cls)
        self._h = h
        self._dim = lib()('npgpe_dim')(h)
        self._sign = -1.0 if minimize else 1.0
        return self

    @property
    def minimize(self):
        """Whether values in and out are costs (negated returns)."""
        return self._sign < 0

    _destroy, _last_error = 'npgpe_destroy', 'npgpe_last_error'

    @property
    def closed(self):
        return not self._h

    # ---- options -----------------------------------------------------------

    def configure(self, **options):
        """Sets several options: configure(step_size=0.1, antithetic=True)."""
        for k, v in options.items():
            setter = getattr(self, 'set_' + k, None)
            if setter is None:
                raise TypeError('unknown option %r' % k)
            setter(v)

    def set_option(self, option, value):
        """Sets an Option to a number (a flag 0 or 1, an enumeration its value)."""
        self._call('npgpe_set_option', int(Option(option)), _number(value, 'value'))

    def get_option(self, option):
        """The current value of an Option, as a float."""
        v = c_double()
        self._call('npgpe_get_option', int(Option(option)), ctypes.byref(v))
        return v.value

    # ---- stop criteria, best so far, bounds ----------------------------------

    def set_max_evaluations(self, n):
        """At most n returns told (0: no limit); asks_left never passes it."""
        self._call('npgpe_set_max_evaluations', _integer(n, 'max_evaluations'))

    def set_target_return(self, target):
        """Stop once a told value reaches target (a cost at or below it under minimize)."""
        self._call('npgpe_set_target_return', self._sign * _number(target, 'target_return'))

    def set_xtol(self, tol):
        """Stop once the last accepted step is below tol sigma in every coordinate (0: off)."""
        self._call('npgpe_set_xtol', _number(tol, 'xtol'))

    def set_no_progress_iterations(self, n):
        """Stop after n iterations without a new best (default 20, 100 for a recommended handle, 0: off)."""
        self._call('npgpe_set_no_progress_iterations', _integer(n, 'no_progress_iterations'))

    def set_bounds(self, bounds):
        """bounds = (lower, upper), each None, a number or dim numbers (+-inf allowed)."""
        try:
            lower, upper = bounds
        except (TypeError, ValueError):
            raise TypeError('bounds must be a pair (lower, upper)') from None
        lo = None if lower is None else _vector(lower, self._dim, 'lower bounds', scalar_ok=True)
        hi = None if upper is None else _vector(upper, self._dim, 'upper bounds', scalar_ok=True)
        self._call('npgpe_set_bounds', None if lo is None else _dptr(lo),
                   None if hi is None else _dptr(hi))

    def _scalar_getter(self, name, ctype):
        v = ctype()
        self._call(name, ctypes.byref(v))
        return v.value

    @property
    def max_evaluations(self):
        return self._scalar_getter('npgpe_get_max_evaluations', c_uint64)

    @property
    def target_return(self):
        return self._sign * self._scalar_getter('npgpe_get_target_return', c_double)

    @property
    def xtol(self):
        return self._scalar_getter('npgpe_get_xtol', c_double)

    @property
    def no_progress_iterations(self):
        return self._scalar_getter('npgpe_get_no_progress_iterations', c_size_t)

    @property
    def bounds(self):
        """(lower, upper), arrays of dim values, +-inf where unbounded."""
        lo, hi = np.empty(self._dim), np.empty(self._dim)
        self._call('npgpe_get_bounds', _dptr(lo), _dptr(hi))
        return lo, hi

    def should_stop(self):
        """The StopReason that ends the run, NONE to go on; valid between asks too."""
        return StopReason(lib()('npgpe_should_stop')(self._handle()))

    evaluations = query('npgpe_evaluations',
                        "Returns told over the optimizer's life (what max_evaluations counts).")

    @property
    def best(self):
        """(theta, value): the best value told so far and the theta it was told for."""
        theta, r = np.empty(self._dim), c_double()
        self._call('npgpe_get_best', _dptr(theta), ctypes.byref(r))
        return theta, self._sign * r.value

    # ---- ask / tell --------------------------------------------------------

    def ask(self):
        """(theta, id): a new sample, as a float64 array of dim values, and its id."""
        theta = np.empty(self._dim)
        sid = c_uint64()
        self._call('npgpe_sample', _dptr(theta), ctypes.byref(sid))
        return theta, sid.value

    def tell(self, sample_id, ret):
        """Reports the return (the cost under minimize) of `sample_id`, in any order."""
        self._call('npgpe_report_return', _integer(sample_id, 'sample_id'),
                   self._sign * _number(ret, 'ret'))

    def ask_batch(self, k):
        """(thetas, ids): k samples at once, thetas of shape (k, dim), ids uint64."""
        k = int(k)
        thetas = np.empty((k, self._dim))
        ids = np.empty(k, dtype=np.uint64)
        self._call('npgpe_sample_batch', k, _dptr(thetas), ids.ctypes.data_as(P(c_uint64)))
        return thetas, ids

    def tell_batch(self, ids, returns):
        """Reports many returns at once, all or nothing."""
        ids = np.ascontiguousarray(ids, dtype=np.uint64)
        if ids.ndim != 1:
            raise ValueError('ids must be 1-D, got shape %s' % (ids.shape,))
        returns = self._sign * _vector(returns, ids.size, 'returns')
        self._call('npgpe_report_batch', ids.size, ids.ctypes.data_as(P(c_uint64)),
                   _dptr(returns))

    def step(self):
        """Consumes the batch and moves the mean (or enters the next phase)."""
        self._call('npgpe_step')

    def discard_batch(self):
        self._call('npgpe_discard_batch')

    asks_left = query('npgpe_asks_left')

    def optimize(self, objective, iterations=None):
        """Runs the ask/tell/step loop on objective(theta) -> float (a cost under
        minimize) until `iterations` more iterations are complete (as
        Optimizer.iteration counts them: a line search or trust region takes
        several steps per iteration) or should_stop() gives a reason; with
        iterations=None, only the stop criteria end it. Returns the mean."""
        if not callable(objective):
            raise TypeError('objective must be callable, got %r' % type(objective).__name__)
        end = None if iterations is None else self.iteration + _integer(iterations, 'iterations')
        while (end is None or self.iteration < end) and self.should_stop() == StopReason.NONE:
            if self.asks_left > 0:
                theta, sid = self.ask()
                self.tell(sid, objective(theta))
            else:
                self.step()
        return self.mean

    # ---- getters -----------------------------------------------------------

    mean = _array_property('npgpe_get_mean', 'The search mean (with bounds, its image in the box).')
    average_mean = _array_property(
        'npgpe_get_average_mean',
        'The average of the means over the last fifth of max_evaluations (without a '
        'budget, over the last 20 to 36 % of the returns told) where it lies within one '
        'sigma of the mean (the mean otherwise, or before that): the point to deploy '
        'under noise.')
    sigma = _array_property('npgpe_get_sigma', 'The search standard deviations.')
    gradient = _array_property('npgpe_get_gradient', "The last step's gradient estimate.")
    hessian = _array_property('npgpe_get_hessian',
                              "The last step's raw Hessian estimate, (dim, dim). Newton only.",
                              matrix=True)
    gradient_stderr = _array_property(
        'npgpe_get_gradient_stderr',
        'Standard errors of the last gradient estimate (inf where unknown).')
    hessian_stderr = _array_property(
        'npgpe_get_hessian_stderr',
        'Standard errors of the last Hessian estimate, (dim, dim). Newton only.', matrix=True)

    @property
    def noise_estimate(self):
        """The standard deviation of the return noise estimated so far (regression fits)."""
        sd = c_double()
        self._call('npgpe_get_noise_estimate', ctypes.byref(sd))
        return sd.value

    @property
    def baselines(self):
        """(b_grad, b_hess) used by the last step."""
        g, hb = c_double(), c_double()
        self._call('npgpe_get_baselines', ctypes.byref(g), ctypes.byref(hb))
        return g.value, hb.value

    @property
    def hessian_modified(self):
        m = c_int()
        self._call('npgpe_get_hessian_modified', ctypes.byref(m))
        return bool(m.value)

    @property
    def step_flags(self):
        f = c_uint()
        self._call('npgpe_get_step_flags', ctypes.byref(f))
        return StepFlags(f.value)

    @property
    def step_length(self):
        t = c_double()
        self._call('npgpe_get_step_length', ctypes.byref(t))
        return t.value

    iteration = query('npgpe_iteration')

    @property
    def dim(self):
        return self._dim

    batch_size = query('npgpe_batch_size')

    pending = query('npgpe_pending')

    # ---- checkpoint --------------------------------------------------------

    def save(self):
        """The whole state as bytes; Optimizer.load(blob) continues bit-identically."""
        needed = c_size_t()
        self._call('npgpe_save', None, 0, ctypes.byref(needed))
        buf = ctypes.create_string_buffer(needed.value)
        self._call('npgpe_save', buf, needed.value, ctypes.byref(needed))
        return buf.raw[:needed.value]

    @staticmethod
    def validate_checkpoint(blob):
        """Raises CorruptCheckpointError (with the reason) unless blob would load."""
        blob = bytes(blob)
        msg = ctypes.create_string_buffer(512)
        s = lib()('npgpe_validate_checkpoint')(blob, len(blob), msg, len(msg))
        if s != Status.OK:
            raise _lib.ERRORS.get(s, NPGPEError)(s, _lib.as_str(msg.value) or
                                                 _lib.status_string(s),
                                                 'npgpe_validate_checkpoint')

    @classmethod
    def load(cls, blob, minimize=False):
        """An optimizer restored from Optimizer.save() (the blob holds no minimize flag)."""
        blob = bytes(blob)
        h = ctypes.c_void_p()
        s = lib()('npgpe_load')(ctypes.byref(h), blob, len(blob))
        if s != Status.OK:
            # npgpe_load has no handle to carry its message; the validator has it.
            msg = ctypes.create_string_buffer(512)
            lib()('npgpe_validate_checkpoint')(blob, len(blob), msg, len(msg))
            raise _lib.ERRORS.get(s, NPGPEError)(s, _lib.as_str(msg.value) or
                                                 _lib.status_string(s), 'npgpe_load')
        return cls._adopt(h, minimize)

    def __repr__(self):
        if self.closed:
            return '<npgpe.Optimizer (closed)>'
        return '<npgpe.Optimizer dim=%d batch_size=%d iteration=%d>' % (
            self._dim, self.batch_size, self.iteration)


def option_info(option, method=Method.NEWTON):
    """(name, lower, upper, default, applies) of an Option for handles of `method`."""
    name, lo, hi, default, applies = _lib.c_char_p(), c_double(), c_double(), c_double(), c_int()
    call('npgpe_option_info', int(Option(option)), int(Method(method)), ctypes.byref(name),
         ctypes.byref(lo), ctypes.byref(hi), ctypes.byref(default), ctypes.byref(applies))
    return _lib.as_str(name.value), lo.value, hi.value, default.value, bool(applies.value)


def hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, eps, delta):
    """Theorem IV.4: samples for an eps-accurate Hessian with probability 1-delta.

    Raises InvalidArgumentError when an argument is outside its domain (the C
    function returns NaN).
    """
    sigma = _vector(sigma, None, 'sigma')
    n = lib()('npgpe_hessian_sample_bound')(sigma.size, _dptr(sigma), float(gamma),
                                            int(horizon), float(r_min), float(r_max),
                                            float(eps), float(delta))
    if n != n:
        raise _lib.InvalidArgumentError(Status.EINVAL, 'an argument is outside its domain '
                                        '(see npgpe_hessian_sample_bound in npgpe.h)',
                                        'npgpe_hessian_sample_bound')
    return n


def library_version():
    """(major, minor, patch) of the loaded libnpgpe."""
    return lib().version


def version_string():
    return _lib.as_str(lib()('npgpe_version_string')())


# The options whose setter only converts its value: set_<name>(value) calls
# npgpe_set_<name>(handle, convert(value)).
_OPTION_SETTERS = dict(
    step_size=float, gradient_baseline=Baseline, hessian_baseline=Baseline, double_sampling=_on,
    antithetic=_on, max_pending=int, eigen_floor=float, estimator=Estimator,
    step_control=StepControl, candidate_evaluations=int, sigma_adaptation=_on, sigma_shape=_on,
    safeguard=Safeguard, baseline_split=_on, adaptive_sampling=_on,
    sample_reuse=lambda m: _integer(m, 'sample_reuse'), step_work=lambda w: _integer(w, 'step_work'))
for _name, _convert in _OPTION_SETTERS.items():
    setattr(Optimizer, 'set_' + _name, _setter('npgpe_set_' + _name, _convert))
del _name, _convert
