"""Loading libnpgpe and its C prototypes; status codes to exceptions.

The library is found, in this order, through
  1. $NPGPE_LIBRARY: a path to libnpgpe.so.1 (or any name ctypes can load);
  2. the libdir recorded in _installed.py when `meson install` installed the
     package with the library;
  3. ctypes.util.find_library('npgpe') (ldconfig's cache, LD_LIBRARY_PATH...);
  4. the SONAME 'libnpgpe.so.1' handed to the dynamic loader.
Only ABI 1 is accepted (npgpe_version major 1).

Every C function the binding calls is declared once, in PROTOTYPES, with the
C types of include/npgpe.h; bindings/python/tests/test_prototypes.py checks
this table against the header. A function the loaded library lacks (an older
1.x) raises NPGPEError when called, not when the package is imported.
"""

import ctypes
import ctypes.util
import enum
import os

ABI_MAJOR = 1

c_int, c_uint, c_size_t, c_uint64, c_double = (ctypes.c_int, ctypes.c_uint, ctypes.c_size_t,
                                               ctypes.c_uint64, ctypes.c_double)
c_char_p, c_void_p = ctypes.c_char_p, ctypes.c_void_p
P = ctypes.POINTER
handle = c_void_p            # npgpe *, npgpe_lqr *, npgpe_quadrotor *
handle_out = P(c_void_p)     # npgpe **
enum_t = c_int               # every public enum is passed as int
# npgpe_objective: double (*)(const double *theta, void *user)
objective_t = ctypes.CFUNCTYPE(c_double, P(c_double), c_void_p)

# name: (return type, argument types), as declared in include/*.h.
PROTOTYPES = {
    # lifetime
    'npgpe_create': (enum_t, [handle_out, enum_t, c_size_t, P(c_double), P(c_double),
                              c_size_t, c_uint64]),
    'npgpe_create_recommended': (enum_t, [handle_out, c_size_t, P(c_double), P(c_double), c_uint64]),
    'npgpe_validate_create_recommended': (enum_t, [c_size_t, P(c_double), P(c_double), c_uint64,
                                                   c_char_p, c_size_t]),
    'npgpe_destroy': (None, [handle]),
    # options
    'npgpe_set_step_size': (enum_t, [handle, c_double]),
    'npgpe_set_gradient_baseline': (enum_t, [handle, enum_t]),
    'npgpe_set_hessian_baseline': (enum_t, [handle, enum_t]),
    'npgpe_set_double_sampling': (enum_t, [handle, c_int]),
    'npgpe_set_antithetic': (enum_t, [handle, c_int]),
    'npgpe_set_max_pending': (enum_t, [handle, c_size_t]),
    'npgpe_set_eigen_floor': (enum_t, [handle, c_double]),
    'npgpe_set_estimator': (enum_t, [handle, enum_t]),
    'npgpe_set_step_control': (enum_t, [handle, enum_t]),
    'npgpe_set_safeguard': (enum_t, [handle, enum_t]),
    'npgpe_set_baseline_split': (enum_t, [handle, c_int]),
    'npgpe_set_sample_reuse': (enum_t, [handle, c_size_t]),
    'npgpe_set_adaptive_sampling': (enum_t, [handle, c_int]),
    'npgpe_set_step_work': (enum_t, [handle, c_size_t]),
    'npgpe_get_noise_estimate': (enum_t, [handle, P(c_double)]),
    'npgpe_set_candidate_evaluations': (enum_t, [handle, c_size_t]),
    'npgpe_set_sigma_adaptation': (enum_t, [handle, c_int]),
    'npgpe_set_sigma_shape': (enum_t, [handle, c_int]),
    'npgpe_set_option': (enum_t, [handle, enum_t, c_double]),
    'npgpe_get_option': (enum_t, [handle, enum_t, P(c_double)]),
    'npgpe_option_info': (enum_t, [enum_t, enum_t, P(c_char_p), P(c_double), P(c_double),
                                   P(c_double), P(c_int)]),
    # ask / tell
    'npgpe_asks_left': (c_size_t, [handle]),
    'npgpe_sample': (enum_t, [handle, P(c_double), P(c_uint64)]),
    'npgpe_report_return': (enum_t, [handle, c_uint64, c_double]),
    'npgpe_sample_batch': (enum_t, [handle, c_size_t, P(c_double), P(c_uint64)]),
    'npgpe_report_batch': (enum_t, [handle, c_size_t, P(c_uint64), P(c_double)]),
    'npgpe_step': (enum_t, [handle]),
    'npgpe_discard_batch': (enum_t, [handle]),
    # getters
    'npgpe_get_mean': (enum_t, [handle, P(c_double)]),
    'npgpe_get_sigma': (enum_t, [handle, P(c_double)]),
    'npgpe_get_gradient': (enum_t, [handle, P(c_double)]),
    'npgpe_get_hessian': (enum_t, [handle, P(c_double)]),
    'npgpe_get_gradient_stderr': (enum_t, [handle, P(c_double)]),
    'npgpe_get_hessian_stderr': (enum_t, [handle, P(c_double)]),
    'npgpe_get_baselines': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_get_hessian_modified': (enum_t, [handle, P(c_int)]),
    'npgpe_get_step_flags': (enum_t, [handle, P(c_uint)]),
    'npgpe_get_step_length': (enum_t, [handle, P(c_double)]),
    'npgpe_iteration': (c_size_t, [handle]),
    'npgpe_dim': (c_size_t, [handle]),
    'npgpe_batch_size': (c_size_t, [handle]),
    'npgpe_pending': (c_size_t, [handle]),
    # checkpoint
    'npgpe_save': (enum_t, [handle, c_void_p, c_size_t, P(c_size_t)]),
    'npgpe_load': (enum_t, [handle_out, c_void_p, c_size_t]),
    'npgpe_validate_checkpoint': (enum_t, [c_void_p, c_size_t, c_char_p, c_size_t]),
    # errors, version, theory
    'npgpe_status_string': (c_char_p, [enum_t]),
    'npgpe_last_error': (c_char_p, [handle]),
    'npgpe_version_string': (c_char_p, []),
    'npgpe_version': (None, [P(c_int), P(c_int), P(c_int)]),
    # stop criteria, best so far, bounds, whole loop
    'npgpe_validate_create': (enum_t, [enum_t, c_size_t, P(c_double), P(c_double), c_size_t,
                                       c_uint64, c_char_p, c_size_t]),
    'npgpe_set_max_evaluations': (enum_t, [handle, c_uint64]),
    'npgpe_get_max_evaluations': (enum_t, [handle, P(c_uint64)]),
    'npgpe_set_target_return': (enum_t, [handle, c_double]),
    'npgpe_get_target_return': (enum_t, [handle, P(c_double)]),
    'npgpe_set_xtol': (enum_t, [handle, c_double]),
    'npgpe_get_xtol': (enum_t, [handle, P(c_double)]),
    'npgpe_set_no_progress_iterations': (enum_t, [handle, c_size_t]),
    'npgpe_get_no_progress_iterations': (enum_t, [handle, P(c_size_t)]),
    'npgpe_should_stop': (enum_t, [handle]),
    'npgpe_stop_reason_string': (c_char_p, [enum_t]),
    'npgpe_evaluations': (c_uint64, [handle]),
    'npgpe_get_best': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_get_average_mean': (enum_t, [handle, P(c_double)]),
    'npgpe_set_bounds': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_get_bounds': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_optimize': (enum_t, [handle, objective_t, c_void_p, P(enum_t)]),
    'npgpe_hessian_sample_bound': (c_double, [c_size_t, P(c_double), c_double, c_size_t,
                                              c_double, c_double, c_double, c_double]),
    # LQR
    'npgpe_lqr_create': (enum_t, [handle_out, c_size_t, c_size_t, P(c_double), P(c_double),
                                  P(c_double), P(c_double), P(c_double), c_double, c_size_t]),
    'npgpe_lqr_validate_create': (enum_t, [c_size_t, c_size_t, P(c_double), P(c_double),
                                           P(c_double), P(c_double), P(c_double), c_double,
                                           c_size_t, c_char_p, c_size_t]),
    'npgpe_lqr_destroy': (None, [handle]),
    'npgpe_lqr_return': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_lqr_closed_form_return': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_lqr_optimal_gain': (enum_t, [handle, P(c_double)]),
    'npgpe_lqr_infinite_horizon_gain': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_lqr_state_dim': (c_size_t, [handle]),
    'npgpe_lqr_input_dim': (c_size_t, [handle]),
    'npgpe_lqr_last_error': (c_char_p, [handle]),
    # quadrotor
    'npgpe_quadrotor_create': (enum_t, [handle_out, enum_t]),
    'npgpe_quadrotor_validate_create': (enum_t, [enum_t, c_char_p, c_size_t]),
    'npgpe_quadrotor_destroy': (None, [handle]),
    'npgpe_quadrotor_return': (enum_t, [handle, P(c_double), P(c_double)]),
    'npgpe_quadrotor_trajectory': (enum_t, [handle, P(c_double), P(c_double), c_size_t,
                                            P(c_size_t), P(c_double)]),
    'npgpe_quadrotor_last_flight': (enum_t, [handle, P(enum_t), P(c_double)]),
    'npgpe_quadrotor_derivative': (enum_t, [handle, P(c_double), P(c_double), P(c_double)]),
    'npgpe_quadrotor_integrate': (enum_t, [handle, P(c_double), P(c_double), c_double]),
    'npgpe_quadrotor_set_parameter': (enum_t, [handle, enum_t, c_double]),
    'npgpe_quadrotor_get_parameter': (enum_t, [handle, enum_t, P(c_double)]),
    'npgpe_quadrotor_set_distance': (enum_t, [handle, enum_t]),
    'npgpe_quadrotor_set_reference': (enum_t, [handle, c_size_t, P(c_double), P(c_double)]),
    'npgpe_quadrotor_use_reference': (enum_t, [handle, enum_t]),
    'npgpe_quadrotor_get_reference': (enum_t, [handle, P(c_double), P(c_double), c_size_t,
                                               P(c_size_t)]),
    'npgpe_quadrotor_set_initial_state': (enum_t, [handle, P(c_double)]),
    'npgpe_quadrotor_last_error': (c_char_p, [handle]),
}


def c_enum(name, doc, module, flag=False, **members):
    """A C enum (or NPGPE_FLAG_* bits) as an IntEnum (IntFlag) of `module`."""
    e = (enum.IntFlag if flag else enum.IntEnum)(name, list(members.items()), module=module)
    e.__doc__ = doc
    return e


Status = c_enum('Status', 'npgpe_status; the values never change.', __name__,
                OK=0, EINVAL=-1, ESTATE=-2, ENOMEM=-3, ENUMERIC=-4, EUNKNOWN_ID=-5, ECORRUPT=-6,
                EINTERNAL=-99)


class NPGPEError(Exception):
    """A libnpgpe call failed. status is the Status, message the library's text."""

    def __init__(self, status, message, function=None):
        try:
            status = Status(status)
        except ValueError:
            pass  # a code added by a newer library
        self.status, self.message, self.function = status, message, function
        super().__init__(status, message)

    def __str__(self):
        name = self.status.name if isinstance(self.status, Status) else str(self.status)
        where = self.function + ': ' if self.function else ''
        return '%s%s (%s)' % (where, self.message, name)


class InvalidArgumentError(NPGPEError, ValueError):
    """NPGPE_EINVAL: an argument is out of its domain."""


class StateError(NPGPEError, RuntimeError):
    """NPGPE_ESTATE: the call is not valid in the handle's current state."""


class OutOfMemoryError(NPGPEError, MemoryError):
    """NPGPE_ENOMEM."""


class NumericError(NPGPEError, ArithmeticError):
    """NPGPE_ENUMERIC: a non-finite value, or a degenerate estimate."""


class UnknownIdError(NPGPEError, KeyError):
    """NPGPE_EUNKNOWN_ID: a sample id that is not pending."""


class CorruptCheckpointError(NPGPEError, ValueError):
    """NPGPE_ECORRUPT: a checkpoint blob that is damaged or foreign."""


class InternalError(NPGPEError, RuntimeError):
    """NPGPE_EINTERNAL: a defect in libnpgpe."""


ERRORS = {
    Status.EINVAL: InvalidArgumentError,
    Status.ESTATE: StateError,
    Status.ENOMEM: OutOfMemoryError,
    Status.ENUMERIC: NumericError,
    Status.EUNKNOWN_ID: UnknownIdError,
    Status.ECORRUPT: CorruptCheckpointError,
    Status.EINTERNAL: InternalError,
}


def _candidates():
    env = os.environ.get('NPGPE_LIBRARY')
    if env:
        return [env]
    try:
        from . import _installed
        recorded = [os.path.join(_installed.LIBDIR, 'libnpgpe.so.%d' % ABI_MAJOR)]
    except ImportError:
        recorded = []
    found = ctypes.util.find_library('npgpe')
    return recorded + ([found] if found else []) + ['libnpgpe.so.%d' % ABI_MAJOR]


class _Library:
    def __init__(self):
        errors = []
        for name in _candidates():
            try:
                self.cdll = ctypes.CDLL(name)
                self.path = name
                break
            except OSError as e:
                errors.append('%s: %s' % (name, e))
        else:
            raise ImportError('libnpgpe not found (set NPGPE_LIBRARY to the path of '
                              'libnpgpe.so.%d): %s' % (ABI_MAJOR, '; '.join(errors)))
        self._functions = {}
        major, minor, patch = c_int(), c_int(), c_int()
        self('npgpe_version')(ctypes.byref(major), ctypes.byref(minor), ctypes.byref(patch))
        self.version = (major.value, minor.value, patch.value)
        if major.value != ABI_MAJOR:
            raise ImportError('%s is libnpgpe %d.%d.%d; this binding needs %d.x'
                              % (self.path, major.value, minor.value, patch.value, ABI_MAJOR))

    def __call__(self, name):
        f = self._functions.get(name)
        if f is None:
            restype, argtypes = PROTOTYPES[name]
            try:
                f = getattr(self.cdll, name)
            except AttributeError:
                v = getattr(self, 'version', None)
                raise NPGPEError(Status.ESTATE, 'not in %s (libnpgpe %s); it needs a '
                                 'newer 1.x' % (self.path,
                                                '.'.join(map(str, v)) if v else '?'), name)
            f.restype, f.argtypes = restype, argtypes
            self._functions[name] = f
        return f


_library = None


def lib():
    """The loaded library (loaded at first use)."""
    global _library
    if _library is None:
        _library = _Library()
    return _library


def call(name, *args, message=None):
    """Calls name(*args) and raises the status's exception on failure.

    message() gives the text of the failure (the handle's last error); by
    default npgpe_status_string.
    """
    s = lib()(name)(*args)
    if s != Status.OK:
        text = message() if message else ''
        if not text:
            text = status_string(s)
        raise ERRORS.get(s, NPGPEError)(s, text, name)


def refusal(validate, *args):
    """Why a create function refused args: its validate twin's message
    (npgpe_validate_create and the like take the create arguments but `out`,
    then a message buffer)."""
    msg = ctypes.create_string_buffer(512)
    lib()(validate)(*args, msg, len(msg))
    return as_str(msg.value)


def status_string(s):
    return lib()('npgpe_status_string')(int(s)).decode('utf-8', 'replace')


def as_str(b):
    return b.decode('utf-8', 'replace') if b is not None else ''


def query(function, doc=None):
    """A read-only property: function(handle), for the getters that return
    their value (counts, sizes)."""
    return property(lambda self: lib()(function)(self._handle()), doc=doc or 'Calls %s.' % function)


class Handle:
    """Owns one libnpgpe handle: closed by close(), the context manager or the
    collector. Subclasses name their destroy and last-error functions."""

    _destroy = None
    _last_error = None

    def close(self):
        if getattr(self, '_h', None):
            lib()(self._destroy)(self._h)
        self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if not getattr(self, '_h', None):
            raise StateError(Status.ESTATE, 'the %s is closed' % type(self).__name__)
        return self._h

    def _call(self, name, *args):
        h = self._handle()
        call(name, h, *args, message=lambda: as_str(lib()(self._last_error)(h)))

    @property
    def last_error(self):
        """The message of the handle's last failure, '' after a success."""
        return as_str(lib()(self._last_error)(self._handle()))
