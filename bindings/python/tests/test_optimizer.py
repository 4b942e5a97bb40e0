"""npgpe.Optimizer through ctypes: convergence, errors, ordering, lifetime."""

import math
import unittest

import numpy as np

import npgpe

# J(theta) = c - 1/2 (theta - t)^T M (theta - t): its maximizer is t.
M = np.array([[3.0, 0.5, 0.0], [0.5, 2.0, 0.3], [0.0, 0.3, 1.0]])
T = np.array([1.0, -2.0, 0.5])


def quadratic(theta):
    e = theta - T
    return 5.0 - 0.5 * e @ M @ e


class Convergence(unittest.TestCase):
    def test_newton_converges_on_a_quadratic(self):
        # Mirrored pairs make the Hessian estimate exact in its odd terms; with
        # 500 pairs per estimate the error after 6 steps was below 0.013 on 30
        # seeds (mean 0.0015), so 0.05 fails only on a real regression.
        with npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=2000, seed=11,
                             antithetic=True) as opt:
            for _ in range(6):
                thetas, ids = opt.ask_batch(opt.batch_size)
                opt.tell_batch(ids, [quadratic(t) for t in thetas])
                opt.step()
            self.assertEqual(opt.iteration, 6)
            np.testing.assert_allclose(opt.mean, T, atol=0.05)

    def test_recommended_configuration_reaches_the_optimum(self):
        # A quadratic is fitted exactly by the regression estimator, so the
        # recommended handle lands on its optimum to rounding within a few
        # iterations; 1e-6 leaves room for the line search's last step.
        with npgpe.Optimizer.recommended(np.zeros(3), 0.5, seed=3) as opt:
            opt.optimize(quadratic, iterations=8)
            np.testing.assert_allclose(opt.mean, T, atol=1e-6)

    def test_recommended_refusal_names_the_argument(self):
        with self.assertRaises(npgpe.InvalidArgumentError) as e:
            npgpe.Optimizer.recommended(np.zeros(31), 0.5)
        self.assertIn('dim', str(e.exception))

    def test_natural_pgpe_ascends(self):
        with npgpe.Optimizer([0.0, 0.0, 0.0], [0.5] * 3, batch_size=200, seed=2,
                             method=npgpe.Method.NATURAL, step_size=0.1) as opt:
            start = quadratic(opt.mean)
            for _ in range(20):
                for _ in range(opt.batch_size):
                    theta, sid = opt.ask()
                    opt.tell(sid, quadratic(theta))
                opt.step()
            self.assertGreater(quadratic(opt.mean), start + 0.5 * (5.0 - start))


class Batches(unittest.TestCase):
    def test_batch_ask_draws_what_single_asks_draw(self):
        a = npgpe.Optimizer(np.zeros(3), np.ones(3), batch_size=10, seed=5)
        b = npgpe.Optimizer(np.zeros(3), np.ones(3), batch_size=10, seed=5)
        thetas, ids = a.ask_batch(4)
        for k in range(4):
            theta, sid = b.ask()
            np.testing.assert_array_equal(thetas[k], theta)
            self.assertEqual(int(ids[k]), sid)
        a.close()
        b.close()

    def test_out_of_order_tell_gives_the_same_step(self):
        def run(order):
            with npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=40, seed=3) as opt:
                asked = [opt.ask() for _ in range(opt.batch_size)]
                for k in order:
                    theta, sid = asked[k]
                    opt.tell(sid, quadratic(theta))
                opt.step()
                return opt.mean
        in_order = run(range(40))
        shuffled = run(np.random.default_rng(0).permutation(40))
        # Only the summation order differs.
        np.testing.assert_allclose(shuffled, in_order, rtol=1e-12, atol=1e-12)


class Errors(unittest.TestCase):
    def setUp(self):
        self.opt = npgpe.Optimizer(np.zeros(2), np.ones(2), batch_size=4, seed=1)

    def tearDown(self):
        self.opt.close()

    def assert_carries_last_error(self, e):
        self.assertTrue(self.opt.last_error, 'the handle keeps a message')
        self.assertIn(self.opt.last_error, str(e))
        self.assertEqual(e.message, self.opt.last_error)

    def test_invalid_arguments_raise_value_errors(self):
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            npgpe.Optimizer([0.0, 0.0], [1.0, -1.0], batch_size=10)
        self.assertIsInstance(cm.exception, ValueError)
        self.assertEqual(cm.exception.status, npgpe.Status.EINVAL)
        with npgpe.Optimizer([0.0], [1.0], batch_size=4, method=npgpe.Method.PGPE) as pgpe:
            with self.assertRaises(npgpe.InvalidArgumentError) as cm:
                pgpe.set_step_size(-1.0)
            self.assertEqual(cm.exception.message, pgpe.last_error)
            self.assertTrue(pgpe.last_error)
        # Newton's step is 1: the same setter is then a state error.
        with self.assertRaises(npgpe.StateError):
            self.opt.set_step_size(0.5)

    def test_unknown_id_raises_unknown_id_error_with_the_message(self):
        with self.assertRaises(npgpe.UnknownIdError) as cm:
            self.opt.tell(987654321, 1.0)
        self.assertIsInstance(cm.exception, KeyError)
        self.assert_carries_last_error(cm.exception)

    def test_telling_twice_is_an_unknown_id(self):
        theta, sid = self.opt.ask()
        self.opt.tell(sid, 1.0)
        with self.assertRaises(npgpe.UnknownIdError):
            self.opt.tell(sid, 1.0)

    def test_nan_return_is_numeric_and_the_sample_stays_pending(self):
        theta, sid = self.opt.ask()
        with self.assertRaises(npgpe.NumericError) as cm:
            self.opt.tell(sid, math.nan)
        self.assertIsInstance(cm.exception, ArithmeticError)
        self.assert_carries_last_error(cm.exception)
        self.assertEqual(self.opt.pending, 1)
        self.opt.tell(sid, 2.0)
        self.assertEqual(self.opt.pending, 0)
        self.assertEqual(self.opt.last_error, '', 'a success clears the message')

    def test_step_before_the_batch_is_told_is_a_state_error(self):
        with self.assertRaises(npgpe.StateError) as cm:
            self.opt.step()
        self.assert_carries_last_error(cm.exception)

    def test_asking_past_the_batch_is_a_state_error(self):
        for _ in range(self.opt.batch_size):
            self.opt.ask()
        with self.assertRaises(npgpe.StateError):
            self.opt.ask()

    def test_setter_after_the_first_ask_is_a_state_error(self):
        self.opt.ask()
        with self.assertRaises(npgpe.StateError) as cm:
            self.opt.set_antithetic(True)
        self.assert_carries_last_error(cm.exception)

    def test_get_option_reads_what_set_option_and_the_typed_setter_set(self):
        self.opt.set_option(npgpe.Option.EIGEN_FLOOR, 0.25)
        self.assertEqual(self.opt.get_option(npgpe.Option.EIGEN_FLOOR), 0.25)
        self.opt.set_safeguard(npgpe.Safeguard.PAPER)
        self.assertEqual(self.opt.get_option(npgpe.Option.SAFEGUARD), float(npgpe.Safeguard.PAPER))
        with self.assertRaises(npgpe.InvalidArgumentError):
            self.opt.set_option(npgpe.Option.EIGEN_FLOOR, 2.0)  # outside (0, 1]
        self.assertEqual(self.opt.get_option(npgpe.Option.EIGEN_FLOOR), 0.25)

    def test_option_info_gives_the_documented_default(self):
        name, lower, upper, default, applies = npgpe.option_info(npgpe.Option.CANDIDATE_EVALUATIONS)
        self.assertEqual((name, lower, upper, default, applies),
                         ('candidate_evaluations', 1.0, 2.0 ** 20, 1.0, True))
        self.assertFalse(npgpe.option_info(npgpe.Option.STEP_SIZE, npgpe.Method.NEWTON)[4])

    def test_unknown_option_is_a_type_error(self):
        with self.assertRaises(TypeError):
            npgpe.Optimizer([0.0], [1.0], batch_size=4, no_such_option=1)

    def test_errors_are_npgpe_errors(self):
        for cls in (npgpe.InvalidArgumentError, npgpe.StateError, npgpe.OutOfMemoryError,
                    npgpe.NumericError, npgpe.UnknownIdError, npgpe.CorruptCheckpointError,
                    npgpe.InternalError):
            self.assertTrue(issubclass(cls, npgpe.NPGPEError))


class Lifetime(unittest.TestCase):
    def test_context_manager_releases_the_handle(self):
        with npgpe.Optimizer([0.0], [1.0], batch_size=4) as opt:
            self.assertFalse(opt.closed)
        self.assertTrue(opt.closed)
        with self.assertRaises(npgpe.StateError):
            opt.ask()
        opt.close()  # closing twice is harmless

    def test_checkpoint_continues_identically(self):
        a = npgpe.Optimizer(np.zeros(3), np.full(3, 0.5), batch_size=8, seed=9)
        for _ in range(3):
            theta, sid = a.ask()
            a.tell(sid, quadratic(theta))
        a.ask()  # one left pending
        blob = a.save()
        self.assertIsInstance(blob, bytes)
        npgpe.Optimizer.validate_checkpoint(blob)
        b = npgpe.Optimizer.load(blob)
        self.assertEqual(b.pending, a.pending)
        for _ in range(2):
            (ta, ia), (tb, ib) = a.ask(), b.ask()
            np.testing.assert_array_equal(ta, tb)
            self.assertEqual(ia, ib)
        a.close()
        b.close()

    def test_damaged_checkpoint_raises_with_the_reason(self):
        with npgpe.Optimizer([0.0, 1.0], [1.0, 1.0], batch_size=4) as opt:
            blob = bytearray(opt.save())
        blob[len(blob) // 2] ^= 0xFF
        with self.assertRaises(npgpe.CorruptCheckpointError) as cm:
            npgpe.Optimizer.load(bytes(blob))
        self.assertIsInstance(cm.exception, ValueError)
        self.assertNotEqual(cm.exception.message, npgpe._lib.status_string(npgpe.Status.ECORRUPT),
                            'the reason, not just the status text')
        with self.assertRaises(npgpe.CorruptCheckpointError):
            npgpe.Optimizer.validate_checkpoint(b'not a checkpoint')


class Theory(unittest.TestCase):
    def test_hessian_sample_bound_is_theorem_iv4(self):
        sigma, gamma, horizon, r_min, r_max, eps, delta = [0.5, 2.0], 0.9, 10, 0.1, 1.0, 0.1, 0.05
        s = 0.0
        for i in range(2):
            for j in range(i, 2):
                s += 1.0 / (sigma[i] ** 2 * sigma[j] ** 2)
        expected = ((1 - gamma ** horizon) ** 2 / (eps ** 2 * delta * (1 - gamma) ** 2)
                    * (r_max ** 2 - r_min ** 2) * s)
        got = npgpe.hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, eps, delta)
        self.assertAlmostEqual(got / expected, 1.0, places=12)
        with self.assertRaises(npgpe.InvalidArgumentError):
            npgpe.hessian_sample_bound(sigma, gamma, horizon, r_min, r_max, -1.0, delta)


if __name__ == '__main__':
    unittest.main()
