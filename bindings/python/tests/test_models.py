"""npgpe.LQR and npgpe.Quadrotor against truths computed here."""

import math
import unittest

import numpy as np

import npgpe

# The paper's scalar LQR: A = B = Q = R = 1, x0 = 10, T = 30, gamma = 0.95.
X0, HORIZON, GAMMA = 10.0, 30, 0.95


def scalar_return(theta, a=1.0, b=1.0, q=1.0, r=1.0):
    """J = -x0^2 (q + r theta^2) sum_t (gamma (a + b theta)^2)^t."""
    rho = GAMMA * (a + b * theta) ** 2
    return -X0 ** 2 * (q + r * theta ** 2) * sum(rho ** t for t in range(HORIZON))


def golden_max(f, lo, hi, tol=1e-12):
    phi = (math.sqrt(5.0) - 1.0) / 2.0
    while hi - lo > tol:
        c, d = hi - phi * (hi - lo), lo + phi * (hi - lo)
        if f(c) > f(d):
            hi = d
        else:
            lo = c
    return 0.5 * (lo + hi)


class ScalarLQR(unittest.TestCase):
    def setUp(self):
        self.lqr = npgpe.LQR(1.0, 1.0, 1.0, 1.0, X0, GAMMA, HORIZON)

    def tearDown(self):
        self.lqr.close()

    def test_returns_match_the_geometric_series(self):
        for theta in (-1.2, -0.6, -0.1, 0.3):
            expected = scalar_return(theta)
            self.assertAlmostEqual(self.lqr(theta) / expected, 1.0, places=12)
            self.assertAlmostEqual(self.lqr.closed_form_return([[theta]]) / expected, 1.0,
                                   places=12)

    def test_optimal_gain_is_the_maximum_of_the_series(self):
        # J is unimodal on [-1, 0], which contains the optimum (-0.6037).
        star = golden_max(scalar_return, -1.0, 0.0)
        K = self.lqr.optimal_gain()
        self.assertEqual(K.shape, (1, 1))
        self.assertAlmostEqual(K[0, 0], star, places=6)

    def test_infinite_horizon_gain_solves_the_discounted_riccati_equation(self):
        p = 1.0  # value iteration on P = q + g a^2 P - (g a b P)^2 / (r + g b^2 P)
        for _ in range(10000):
            p = 1.0 + GAMMA * p - (GAMMA * p) ** 2 / (1.0 + GAMMA * p)
        K, P = self.lqr.infinite_horizon_gain()
        self.assertAlmostEqual(P[0, 0], p, places=9)
        self.assertAlmostEqual(K[0, 0], -GAMMA * p / (1.0 + GAMMA * p), places=9)

    def test_newton_pgpe_from_python_reaches_the_optimum(self):
        # The paper's setting: sigma 0.01, mu0 -0.1, N = 1000 per estimate.
        star = golden_max(scalar_return, -1.0, 0.0)
        with npgpe.Optimizer([-0.1], [0.01], batch_size=2000, seed=4) as opt:
            for _ in range(20):
                thetas, ids = opt.ask_batch(opt.batch_size)
                opt.tell_batch(ids, [self.lqr(t) for t in thetas])
                opt.step()
                if abs(opt.mean[0] - star) < 0.01:
                    break
            self.assertLess(abs(opt.mean[0] - star), 0.01)

    def test_bad_gain_raises_with_the_message(self):
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            self.lqr(math.nan)
        self.assertEqual(cm.exception.message, self.lqr.last_error)
        self.assertTrue(cm.exception.message)


class MatrixLQR(unittest.TestCase):
    def test_rollout_matches_a_simulation_written_here(self):
        A = np.array([[1.0, 0.1], [0.0, 1.0]])
        B = np.array([[0.0], [0.1]])
        Q, R = np.diag([1.0, 0.5]), np.array([[0.2]])
        x0, gamma, T = np.array([1.0, -0.5]), 0.99, 50
        K = np.array([[-1.0, -1.5]])
        x, J = x0.copy(), 0.0
        for t in range(T):
            u = K @ x
            J -= gamma ** t * (x @ Q @ x + u @ R @ u)
            x = A @ x + B @ u
        with npgpe.LQR(A, B, Q, R, x0, gamma, T) as lqr:
            self.assertEqual((lqr.state_dim, lqr.input_dim), (2, 1))
            self.assertAlmostEqual(lqr.rollout_return(K) / J, 1.0, places=10)
            self.assertAlmostEqual(lqr.closed_form_return(K) / J, 1.0, places=10)


DEFAULT_GAINS = [1.0, -1.0, 80.0, 0.8, 0.8, 1.6]


class QuadrotorModel(unittest.TestCase):
    def setUp(self):
        self.q = npgpe.Quadrotor(npgpe.Distance.L1)

    def tearDown(self):
        self.q.close()

    def test_hover_thrust_balances_gravity(self):
        P = npgpe.QuadrotorParameter
        m, g, b = (self.q.get_parameter(p) for p in (P.MASS, P.GRAVITY, P.THRUST_COEFF))
        hover = math.sqrt(m * g / (4.0 * b))  # 4 b Omega^2 = m g
        state = np.zeros(12)
        state[2] = 1.0
        np.testing.assert_allclose(self.q.derivative(state, [hover] * 4), np.zeros(12),
                                   atol=1e-9)
        free_fall = self.q.derivative(state, [0.0] * 4)
        self.assertAlmostEqual(free_fall[5], -g, places=12)

    def test_default_flight_completes_and_is_recorded(self):
        ret = self.q(DEFAULT_GAINS)
        outcome, flown = self.q.last_flight
        t, xyz = self.q.reference
        self.assertEqual(outcome, npgpe.FlightOutcome.COMPLETED)
        self.assertAlmostEqual(flown, t[-1])
        self.assertLess(ret, 0.0)
        rows, ret2 = self.q.trajectory(DEFAULT_GAINS)
        period = self.q.get_parameter(npgpe.QuadrotorParameter.CONTROL_PERIOD)
        self.assertEqual(rows.shape, (int(round(t[-1] / period)) + 1, 16))
        self.assertEqual(ret2, ret, 'the return is a deterministic function of the gains')
        np.testing.assert_allclose(rows[0, 1:4], xyz[0], atol=1e-12)

    def test_builtin_references_are_selected_by_name(self):
        # The default visits waypoints at 1 m; the figure-eight climbs to 2 m.
        self.assertAlmostEqual(self.q.reference[1][-1, 2], 1.0, places=12)
        self.q.use_reference(npgpe.QuadrotorReference.FIGURE_EIGHT)
        self.assertAlmostEqual(self.q.reference[1][-1, 2], 2.0, places=12)
        with self.assertRaises(npgpe.InvalidArgumentError):
            self.q.use_reference(7)
        self.assertAlmostEqual(self.q.reference[1][-1, 2], 2.0, places=12)
        self.q.use_reference(npgpe.QuadrotorReference.WAYPOINTS)
        self.assertAlmostEqual(self.q.reference[1][-1, 2], 1.0, places=12)

    def test_parameters_round_trip_and_are_checked(self):
        self.q.set_parameter(npgpe.QuadrotorParameter.MASS, 0.7)
        self.assertEqual(self.q.get_parameter(npgpe.QuadrotorParameter.MASS), 0.7)
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            self.q.set_parameter(npgpe.QuadrotorParameter.MASS, -1.0)
        self.assertEqual(cm.exception.message, self.q.last_error)

    def test_non_finite_gains_raise_with_the_message(self):
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            self.q([math.nan] * 6)
        self.assertEqual(cm.exception.message, self.q.last_error)
        self.assertTrue(cm.exception.message)


if __name__ == '__main__':
    unittest.main()
