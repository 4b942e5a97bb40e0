"""The bundled models of npgpe_models.h: the LQR and the quadrotor."""

import ctypes

import numpy as np

from . import _lib
from ._lib import Handle, P, c_double, c_enum, c_size_t, call, query

TRAJECTORY_COLUMNS = 16  # NPGPE_QUADROTOR_TRAJECTORY_COLUMNS
STATE_DIM = 12


# The enums of npgpe_models.h (values are the ABI's).
Distance = c_enum('Distance', "npgpe_distance: the reward's distance to the reference.",
                  __name__, L1=1, L2_SQUARED=2)
QuadrotorParameter = c_enum(
    'QuadrotorParameter', 'npgpe_quadrotor_parameter (units and defaults in npgpe_models.h).',
    __name__, MASS=0, INERTIA_X=1, INERTIA_Y=2, INERTIA_Z=3, ARM_LENGTH=4, THRUST_COEFF=5,
    DRAG_COEFF=6, ROTOR_INERTIA=7, GRAVITY=8, OMEGA_MAX=9, CONTROL_PERIOD=10, DISCOUNT=11,
    ABS_TOLERANCE=12, REL_TOLERANCE=13, MAX_POSITION_ERROR=14)
QuadrotorReference = c_enum(
    'QuadrotorReference', 'npgpe_quadrotor_reference: the built-in references (npgpe_models.h).',
    __name__, WAYPOINTS=1, FIGURE_EIGHT=2)
FlightOutcome = c_enum(
    'FlightOutcome', 'npgpe_flight_outcome: how the last flight ended.', __name__,
    NONE=0, COMPLETED=1, DIVERGED_NONFINITE=2, DIVERGED_ATTITUDE=3, DIVERGED_POSITION=4,
    DIVERGED_INTEGRATOR=5)


def _array(x, shape, name):
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.size != int(np.prod(shape)):
        raise ValueError('%s must have shape %s, not %s' % (name, shape, a.shape))
    return a.reshape(shape)


def _dptr(a):
    return a.ctypes.data_as(P(c_double)) if a is not None else None


class LQR(Handle):
    """x' = A x + B u, u = K x, r = -(x'Qx + u'Ru), J(K) = sum_t gamma^t r_t from x0.

    A (n, n), B (n, m), Q (n, n), R (m, m), x0 (n,); scalars are 1x1.
    Gains K are (m, n) arrays (or anything of m*n values, row-major).
    """
    _destroy, _last_error = 'npgpe_lqr_destroy', 'npgpe_lqr_last_error'

    def __init__(self, A, B, Q, R, x0, gamma, horizon):
        self._h = None
        A = np.atleast_2d(np.asarray(A, dtype=np.float64))
        n = A.shape[0]
        B = np.asarray(B, dtype=np.float64)
        m = B.size // n if n else 0
        A, B = _array(A, (n, n), 'A'), _array(B, (n, m), 'B')
        Q, R = _array(Q, (n, n), 'Q'), _array(R, (m, m), 'R')
        x0 = _array(x0, (n,), 'x0')
        h = ctypes.c_void_p()
        call('npgpe_lqr_create', ctypes.byref(h), n, m, _dptr(A), _dptr(B), _dptr(Q), _dptr(R),
             _dptr(x0), float(gamma), int(horizon),
             message=lambda: _lib.refusal('npgpe_lqr_validate_create', n, m, _dptr(A), _dptr(B),
                                          _dptr(Q), _dptr(R), _dptr(x0), float(gamma),
                                          int(horizon)))
        self._h, self.n, self.m = h, n, m

    def _gain(self, K):
        return _array(K, (self.m, self.n), 'K')

    def rollout_return(self, K):
        """J(K) by stepping through the horizon."""
        K, r = self._gain(K), c_double()
        self._call('npgpe_lqr_return', _dptr(K), ctypes.byref(r))
        return r.value

    __call__ = rollout_return

    def closed_form_return(self, K):
        """J(K) = -x0' P_T x0 without stepping through the horizon."""
        K, r = self._gain(K), c_double()
        self._call('npgpe_lqr_closed_form_return', _dptr(K), ctypes.byref(r))
        return r.value

    def optimal_gain(self):
        """The gain maximizing the finite-horizon return, (m, n)."""
        K = np.empty((self.m, self.n))
        self._call('npgpe_lqr_optimal_gain', _dptr(K))
        return K

    def infinite_horizon_gain(self):
        """(K, P): the discounted infinite-horizon optimum and Riccati solution."""
        K, Pm = np.empty((self.m, self.n)), np.empty((self.n, self.n))
        self._call('npgpe_lqr_infinite_horizon_gain', _dptr(K), _dptr(Pm))
        return K, Pm

    state_dim = query('npgpe_lqr_state_dim')

    input_dim = query('npgpe_lqr_input_dim')


class Quadrotor(Handle):
    """The OS4 quadrotor of Eq. (3) under cascaded PD control (npgpe_models.h).

    Gains are rho = [k_x, k_y, k_z, k_phi, k_theta, k_psi]; states are the
    12 values (x, y, z, xdot, ydot, zdot, phi, theta, psi, p, q, r).
    """
    _destroy, _last_error = 'npgpe_quadrotor_destroy', 'npgpe_quadrotor_last_error'

    def __init__(self, distance=Distance.L1):
        self._h = None
        h = ctypes.c_void_p()
        call('npgpe_quadrotor_create', ctypes.byref(h), int(distance),
             message=lambda: _lib.refusal('npgpe_quadrotor_validate_create', int(distance)))
        self._h = h

    def flight_return(self, gains):
        """The return of one closed-loop flight with these gains."""
        g, r = _array(gains, (6,), 'gains'), c_double()
        self._call('npgpe_quadrotor_return', _dptr(g), ctypes.byref(r))
        return r.value

    __call__ = flight_return

    def trajectory(self, gains):
        """(rows, ret): the flight recorded, rows of shape (k, 16): t, state, reference."""
        g = _array(gains, (6,), 'gains')
        rows, r = c_size_t(), c_double()
        self._call('npgpe_quadrotor_trajectory', _dptr(g), None, 0, ctypes.byref(rows), None)
        buf = np.empty((rows.value, TRAJECTORY_COLUMNS))
        self._call('npgpe_quadrotor_trajectory', _dptr(g), _dptr(buf), rows.value,
                   ctypes.byref(rows), ctypes.byref(r))
        return buf[:rows.value].copy(), r.value

    @property
    def last_flight(self):
        """(FlightOutcome, time flown in s) of the last flight."""
        o, t = _lib.enum_t(), c_double()
        self._call('npgpe_quadrotor_last_flight', ctypes.byref(o), ctypes.byref(t))
        try:
            return FlightOutcome(o.value), t.value
        except ValueError:
            return o.value, t.value  # an outcome added by a newer library

    def derivative(self, state, omega):
        """d state / dt of Eq. (3) at rotor speeds omega (4 values, rad/s)."""
        s, w = _array(state, (STATE_DIM,), 'state'), _array(omega, (4,), 'omega')
        out = np.empty(STATE_DIM)
        self._call('npgpe_quadrotor_derivative', _dptr(s), _dptr(w), _dptr(out))
        return out

    def integrate(self, state, omega, duration):
        """The state after `duration` s at fixed rotor speeds (a new array)."""
        s = _array(state, (STATE_DIM,), 'state').copy()
        w = _array(omega, (4,), 'omega')
        self._call('npgpe_quadrotor_integrate', _dptr(s), _dptr(w), float(duration))
        return s

    def set_parameter(self, which, value):
        self._call('npgpe_quadrotor_set_parameter', int(which), float(value))

    def get_parameter(self, which):
        v = c_double()
        self._call('npgpe_quadrotor_get_parameter', int(which), ctypes.byref(v))
        return v.value

    def set_distance(self, distance):
        self._call('npgpe_quadrotor_set_distance', int(distance))

    def set_reference(self, t, xyz):
        """A new reference: times t (n,) from 0, positions xyz (n, 3)."""
        t = np.ascontiguousarray(t, dtype=np.float64).reshape(-1)
        xyz = _array(xyz, (t.size, 3), 'xyz')
        self._call('npgpe_quadrotor_set_reference', t.size, _dptr(t), _dptr(xyz))

    def use_reference(self, which):
        """Replaces the reference by a built-in one (a QuadrotorReference)."""
        self._call('npgpe_quadrotor_use_reference', int(which))

    @property
    def reference(self):
        """(t, xyz) of the reference's points."""
        n = c_size_t()
        self._call('npgpe_quadrotor_get_reference', None, None, 0, ctypes.byref(n))
        t, xyz = np.empty(n.value), np.empty((n.value, 3))
        self._call('npgpe_quadrotor_get_reference', _dptr(t), _dptr(xyz), n.value,
                   ctypes.byref(n))
        return t, xyz

    def set_initial_state(self, state=None):
        """The start state of every flight; None restores the default."""
        s = None if state is None else _array(state, (STATE_DIM,), 'state')
        self._call('npgpe_quadrotor_set_initial_state', _dptr(s))
