"""Stop criteria, best so far, bounds, minimize and argument checking in the
Python binding; optimize() counts iterations under every step control."""

import unittest

import numpy as np

import npgpe

T = np.array([1.0, -2.0])


def reward(theta):
    return -float(np.sum((theta - T) ** 2))


def cost(theta):
    return float(np.sum((theta - T) ** 2))


class IterationsNotPhases(unittest.TestCase):
    def test_optimize_runs_exactly_the_iterations_asked_under_every_step_control(self):
        for control in npgpe.StepControl:
            with self.subTest(control=control.name):
                with npgpe.Optimizer([0.0, 0.0], 0.5, batch_size=40, seed=3,
                                     step_control=control, no_progress_iterations=0) as opt:
                    opt.optimize(reward, iterations=10)
                    self.assertEqual(opt.iteration, 10)
                    opt.optimize(reward, iterations=3)
                    self.assertEqual(opt.iteration, 13)


class StopCriteria(unittest.TestCase):
    def test_budget_stops_mid_batch_with_its_reason(self):
        with npgpe.Optimizer([0.0, 0.0], [0.5, 0.5], batch_size=10, max_evaluations=25) as opt:
            opt.optimize(reward)
            self.assertEqual(opt.should_stop(), npgpe.StopReason.MAX_EVALUATIONS)
            self.assertEqual(opt.evaluations, 25)
            self.assertEqual(opt.iteration, 2)
            self.assertEqual(opt.asks_left, 0)

    def test_average_mean_is_that_of_the_means_of_the_budgets_last_fifth(self):
        with npgpe.Optimizer([0.0, 0.0], [0.5, 0.5], batch_size=10, seed=2, max_evaluations=100,
                             no_progress_iterations=0) as opt:
            means = []
            while opt.evaluations < 100:
                opt.optimize(reward, iterations=1)
                means.append((opt.evaluations, opt.mean.copy()))
            window = [m for told, m in means if told >= 80]
            self.assertEqual(len(window), 3)
            average = np.mean(window, axis=0)
            self.assertLessEqual(np.sqrt(np.mean(((average - opt.mean) / opt.sigma) ** 2)), 1.0)  # within reach
            np.testing.assert_allclose(opt.average_mean, average, rtol=1e-13, atol=1e-15)

    def test_average_mean_without_a_budget_starts_at_a_grid_point(self):
        # The window starts at the largest point <= T - T // 5 of 4, 5, 6, 7, 8, 10, ...
        # (each the one before plus its quarter, rounded down), T the returns told.
        with npgpe.Optimizer([0.0, 0.0], [0.5, 0.5], batch_size=10, seed=2,
                             no_progress_iterations=0) as opt:
            means = []
            while opt.evaluations < 100:
                opt.optimize(reward, iterations=1)
                means.append((opt.evaluations, opt.mean.copy()))
            told, start, g = opt.evaluations, 0, 4
            while g <= told - told // 5:
                start, g = g, g + g // 4
            self.assertEqual(start, 78)
            window = [m for t, m in means if t >= start]
            self.assertEqual(len(window), 3)
            average = np.mean(window, axis=0)
            self.assertLessEqual(np.sqrt(np.mean(((average - opt.mean) / opt.sigma) ** 2)), 1.0)  # within reach
            np.testing.assert_allclose(opt.average_mean, average, rtol=1e-13, atol=1e-15)

    def test_target_under_minimize_is_a_cost_and_best_is_a_cost(self):
        with npgpe.Optimizer([0.0, 0.0], 0.5, batch_size=40, minimize=True, seed=1) as opt:
            opt.set_target_return(0.05)
            self.assertEqual(opt.target_return, 0.05)
            opt.optimize(cost)
            self.assertEqual(opt.should_stop(), npgpe.StopReason.TARGET)
            theta, value = opt.best
            self.assertLessEqual(value, 0.05)
            self.assertAlmostEqual(value, cost(theta), places=12)

    def test_minimize_finds_the_minimizer_that_maximize_finds_for_the_negation(self):
        with npgpe.Optimizer([0.0, 0.0], 0.5, batch_size=40, seed=9, minimize=True) as a, \
                npgpe.Optimizer([0.0, 0.0], 0.5, batch_size=40, seed=9) as b:
            a.optimize(cost, iterations=5)
            b.optimize(reward, iterations=5)
            np.testing.assert_array_equal(a.mean, b.mean)
            self.assertEqual(a.best[1], -b.best[1])

    def test_settings_round_trip_and_survive_a_checkpoint(self):
        with npgpe.Optimizer([0.5, 0.5], 0.2, batch_size=10, max_evaluations=99, xtol=1e-4,
                             no_progress_iterations=7, bounds=([0, 0], [1, np.inf])) as opt:
            opt.set_target_return(3.0)
            with npgpe.Optimizer.load(opt.save()) as again:
                self.assertEqual((again.max_evaluations, again.xtol, again.no_progress_iterations,
                                  again.target_return), (99, 1e-4, 7, 3.0))
                lo, hi = again.bounds
                np.testing.assert_array_equal(lo, [0, 0])
                np.testing.assert_array_equal(hi, [1, np.inf])


class Bounds(unittest.TestCase):
    def test_no_sample_outside_and_an_optimum_on_the_face_is_reached(self):
        # maximize -(x - 1)^2 - (y + 2)^2 on [-1, 0.5] x [-1, 1]: the optimum (0.5, -1) is a corner.
        with npgpe.Optimizer([0.0, 0.0], 0.3, batch_size=100, seed=5, bounds=([-1, -1], [0.5, 1]),
                             step_control=npgpe.StepControl.LINE_SEARCH, sigma_adaptation=True,
                             max_evaluations=15000, no_progress_iterations=0) as opt:
            while opt.should_stop() == npgpe.StopReason.NONE:
                if opt.asks_left > 0:
                    theta, sid = opt.ask()
                    self.assertTrue(np.all(theta >= [-1, -1]) and np.all(theta <= [0.5, 1]))
                    opt.tell(sid, reward(theta))
                else:
                    opt.step()
            np.testing.assert_allclose(opt.mean, [0.5, -1.0], atol=1e-3)

    def test_bad_bounds_name_the_coordinate(self):
        with npgpe.Optimizer([0.0, 0.0], 0.3, batch_size=10) as opt:
            with self.assertRaises(npgpe.InvalidArgumentError) as cm:
                opt.set_bounds(([0, 1], [1, 0]))
            self.assertIn('coordinate 1', str(cm.exception))
            with self.assertRaises(ValueError) as cm:
                opt.set_bounds(([0, 0, 0], None))
            self.assertIn('lower bounds', str(cm.exception))


class ArgumentChecks(unittest.TestCase):
    def test_create_refusals_raise_with_the_librarys_reason(self):
        cases = [(([0.0, float('nan')], [1, 1], 10), 'mean0[1]'),
                 (([0.0, 0.0], [1, -1], 10), 'sigma[1]'),
                 (([0.0, 0.0], [1, 1], 1), 'batch_size'),
                 (([], [], 10), 'dim')]
        for args, needle in cases:
            with self.subTest(needle=needle):
                with self.assertRaises(npgpe.InvalidArgumentError) as cm:
                    npgpe.Optimizer(*args)
                self.assertIn(needle, cm.exception.message)

    def test_shapes_and_types_are_checked_with_the_argument_named(self):
        with self.assertRaises(ValueError) as cm:
            npgpe.Optimizer(np.zeros((2, 2)), 0.5, batch_size=10)
        self.assertIn('mean0 must be 1-D', str(cm.exception))
        with self.assertRaises(TypeError) as cm:
            npgpe.Optimizer(None, 0.5, batch_size=10)
        self.assertIn('mean0', str(cm.exception))
        with self.assertRaises(TypeError) as cm:
            npgpe.Optimizer([0.0], None, batch_size=10)
        self.assertIn('sigma', str(cm.exception))
        with self.assertRaises(ValueError) as cm:
            npgpe.Optimizer([0.0, 0.0], [1.0, 1.0, 1.0], batch_size=10)
        self.assertIn('sigma must have 2 elements', str(cm.exception))
        with self.assertRaises(TypeError) as cm:
            npgpe.Optimizer([0.0], 1.0, batch_size=10.5)
        self.assertIn('batch_size', str(cm.exception))
        with self.assertRaises(ValueError) as cm:
            npgpe.Optimizer([0.0], 1.0, batch_size=10, method=7)
        self.assertIn('method', str(cm.exception))
        with npgpe.Optimizer([0.0], 1.0, batch_size=10) as opt:
            theta, sid = opt.ask()
            with self.assertRaises(TypeError) as cm:
                opt.tell(sid, 'high')
            self.assertIn('ret', str(cm.exception))
            with self.assertRaises(TypeError):
                opt.optimize(None)

    def test_model_create_refusals_carry_the_reason(self):
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            npgpe.LQR([[1.0]], [[1.0]], [[1.0]], [[1.0]], [10.0], gamma=2.0, horizon=10)
        self.assertIn('gamma', cm.exception.message)
        with self.assertRaises(npgpe.InvalidArgumentError) as cm:
            npgpe.Quadrotor(distance=9)
        self.assertIn('distance', cm.exception.message)


if __name__ == '__main__':
    unittest.main()
