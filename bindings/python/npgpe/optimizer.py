"""The optimizer handle (npgpe *) as a Python object."""

import ctypes
import enum

import numpy as np

from . import _lib
from ._lib import Handle, NPGPEError, P, Status, c_double, c_int, c_size_t, c_uint, c_uint64, call, lib


class Method(enum.IntEnum):
    """npgpe_method."""
    PGPE = 0
    NATURAL = 1
    NEWTON = 2


class Baseline(enum.IntEnum):
    """npgpe_baseline."""
    NONE = 0
    OPTIMAL = 1


class Estimator(enum.IntEnum):
    """npgpe_estimator (Newton only)."""
    SCORE = 0
    REGRESSION = 1


class StepControl(enum.IntEnum):
    """npgpe_step_control (Newton only)."""
    UNIT = 0
    LINE_SEARCH = 1
    TRUST_REGION = 2


class Safeguard(enum.IntEnum):
    """npgpe_safeguard (Newton only)."""
    NOISE = 0
    PAPER = 1


class StepFlags(enum.IntFlag):
    """NPGPE_FLAG_* bits of Optimizer.step_flags."""
    HESSIAN_MODIFIED = 1
    SCORE_FALLBACK = 2
    STEP_SHORTENED = 4
    STEP_EXTENDED = 8
    STEP_REJECTED = 16
    NOISE_LIMITED = 32
    NO_INFORMATION = 64


def _vector(x, n, name):
    a = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    if n is not None and a.size != n:
        raise ValueError('%s must have %d elements, not %d' % (name, n, a.size))
    return a


def _dptr(a):
    return a.ctypes.data_as(P(c_double))


class Optimizer(Handle):
    """A search distribution N(mu, diag(sigma^2)) driven by ask/tell.

        with Optimizer(mean0, sigma, batch_size=200) as opt:   # Newton PGPE
            for _ in range(10):
                for _ in range(opt.batch_size):
                    theta, id = opt.ask()
                    opt.tell(id, objective(theta))
                opt.step()
            print(opt.mean)

    Options may be given as keywords (step_size=..., antithetic=True, ...) or
    set later with the set_* methods, before the first ask of a batch.
    Failures raise NPGPEError subclasses carrying npgpe_last_error's message.
    """

    def __init__(self, mean0, sigma, batch_size, method=Method.NEWTON, seed=0, **options):
        mean0 = _vector(mean0, None, 'mean0')
        sigma = _vector(sigma, mean0.size, 'sigma')
        self._h = None
        if not 0 <= int(seed) < 2**64:
            raise ValueError('seed must be in [0, 2^64)')
        h = ctypes.c_void_p()
        call('npgpe_create', ctypes.byref(h), int(Method(method)), mean0.size, _dptr(mean0),
             _dptr(sigma), int(batch_size), int(seed),
             message=lambda: 'npgpe_create refused its arguments (method %s, dim %d, '
                             'batch_size %d); see npgpe.h' % (Method(method).name, mean0.size,
                                                              int(batch_size)))
        self._h = h
        self._dim = mean0.size
        try:
            self.configure(**options)
        except Exception:
            self.close()
            raise

    @classmethod
    def _adopt(cls, h):
        self = cls.__new__(cls)
        self._h = h
        self._dim = lib()('npgpe_dim')(h)
        return self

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

    def set_step_size(self, alpha):
        self._call('npgpe_set_step_size', float(alpha))

    def set_gradient_baseline(self, b):
        self._call('npgpe_set_gradient_baseline', int(Baseline(b)))

    def set_hessian_baseline(self, b):
        self._call('npgpe_set_hessian_baseline', int(Baseline(b)))

    def set_double_sampling(self, on):
        self._call('npgpe_set_double_sampling', int(bool(on)))

    def set_antithetic(self, on):
        self._call('npgpe_set_antithetic', int(bool(on)))

    def set_max_pending(self, n):
        self._call('npgpe_set_max_pending', int(n))

    def set_eigen_floor(self, delta_rel):
        self._call('npgpe_set_eigen_floor', float(delta_rel))

    def set_estimator(self, e):
        self._call('npgpe_set_estimator', int(Estimator(e)))

    def set_step_control(self, c):
        self._call('npgpe_set_step_control', int(StepControl(c)))

    def set_candidate_evaluations(self, m):
        self._call('npgpe_set_candidate_evaluations', int(m))

    def set_sigma_adaptation(self, on):
        self._call('npgpe_set_sigma_adaptation', int(bool(on)))

    def set_safeguard(self, s):
        self._call('npgpe_set_safeguard', int(Safeguard(s)))

    def set_baseline_split(self, on):
        self._call('npgpe_set_baseline_split', int(bool(on)))

    # ---- ask / tell --------------------------------------------------------

    def ask(self):
        """(theta, id): a new sample, as a float64 array of dim values, and its id."""
        theta = np.empty(self._dim)
        sid = c_uint64()
        self._call('npgpe_sample', _dptr(theta), ctypes.byref(sid))
        return theta, sid.value

    def tell(self, sample_id, ret):
        """Reports the return of the sample `sample_id`, in any order."""
        self._call('npgpe_report_return', int(sample_id), float(ret))

    def ask_batch(self, k):
        """(thetas, ids): k samples at once, thetas of shape (k, dim), ids uint64."""
        k = int(k)
        thetas = np.empty((k, self._dim))
        ids = np.empty(k, dtype=np.uint64)
        self._call('npgpe_sample_batch', k, _dptr(thetas), ids.ctypes.data_as(P(c_uint64)))
        return thetas, ids

    def tell_batch(self, ids, returns):
        """Reports many returns at once, all or nothing."""
        ids = np.ascontiguousarray(ids, dtype=np.uint64).reshape(-1)
        returns = _vector(returns, ids.size, 'returns')
        self._call('npgpe_report_batch', ids.size, ids.ctypes.data_as(P(c_uint64)),
                   _dptr(returns))

    def step(self):
        """Consumes the batch and moves the mean (or enters the next phase)."""
        self._call('npgpe_step')

    def discard_batch(self):
        self._call('npgpe_discard_batch')

    @property
    def asks_left(self):
        return lib()('npgpe_asks_left')(self._handle())

    def optimize(self, objective, iterations):
        """Runs `iterations` ask/tell/step rounds on objective(theta) -> float; returns mean."""
        for _ in range(int(iterations)):
            while self.asks_left > 0:
                theta, sid = self.ask()
                self.tell(sid, objective(theta))
            self.step()
        return self.mean

    # ---- getters -----------------------------------------------------------

    def _vector_getter(self, name, n):
        out = np.empty(n)
        self._call(name, _dptr(out))
        return out

    @property
    def mean(self):
        return self._vector_getter('npgpe_get_mean', self._dim)

    @property
    def sigma(self):
        return self._vector_getter('npgpe_get_sigma', self._dim)

    @property
    def gradient(self):
        """The last step's gradient estimate."""
        return self._vector_getter('npgpe_get_gradient', self._dim)

    @property
    def hessian(self):
        """The last step's raw Hessian estimate, (dim, dim). Newton only."""
        return self._vector_getter('npgpe_get_hessian', self._dim * self._dim).reshape(
            self._dim, self._dim)

    @property
    def gradient_stderr(self):
        """Standard errors of the last gradient estimate (inf where unknown)."""
        return self._vector_getter('npgpe_get_gradient_stderr', self._dim)

    @property
    def hessian_stderr(self):
        """Standard errors of the last Hessian estimate, (dim, dim). Newton only."""
        return self._vector_getter('npgpe_get_hessian_stderr', self._dim * self._dim).reshape(
            self._dim, self._dim)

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

    @property
    def iteration(self):
        return lib()('npgpe_iteration')(self._handle())

    @property
    def dim(self):
        return self._dim

    @property
    def batch_size(self):
        return lib()('npgpe_batch_size')(self._handle())

    @property
    def pending(self):
        return lib()('npgpe_pending')(self._handle())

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
    def load(cls, blob):
        """An optimizer restored from Optimizer.save()."""
        blob = bytes(blob)
        h = ctypes.c_void_p()
        s = lib()('npgpe_load')(ctypes.byref(h), blob, len(blob))
        if s != Status.OK:
            # npgpe_load has no handle to carry its message; the validator has it.
            msg = ctypes.create_string_buffer(512)
            lib()('npgpe_validate_checkpoint')(blob, len(blob), msg, len(msg))
            raise _lib.ERRORS.get(s, NPGPEError)(s, _lib.as_str(msg.value) or
                                                 _lib.status_string(s), 'npgpe_load')
        return cls._adopt(h)

    def __repr__(self):
        if self.closed:
            return '<npgpe.Optimizer (closed)>'
        return '<npgpe.Optimizer dim=%d batch_size=%d iteration=%d>' % (
            self._dim, self.batch_size, self.iteration)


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
