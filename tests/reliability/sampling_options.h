/* The sampling options the reliability tests vary, set on a new handle with
 * the typed setters, each asserted to succeed: the step size (PGPE and
 * natural PGPE), the baselines, double sampling (Newton), max_pending (0:
 * the default) and antithetic sampling. Include after <cmocka.h>. */
#ifndef NPGPE_TEST_SAMPLING_OPTIONS_H
#define NPGPE_TEST_SAMPLING_OPTIONS_H

#include <npgpe.h>

static inline void set_sampling_options(npgpe *h, npgpe_method m, double pgpe_step, double natural_step,
                                        npgpe_baseline grad_baseline, npgpe_baseline hess_baseline,
                                        int double_sampling, size_t max_pending, int antithetic)
{
    if (m != NPGPE_NEWTON)
        assert_int_equal(npgpe_set_step_size(h, m == NPGPE_PGPE ? pgpe_step : natural_step), NPGPE_OK);
    assert_int_equal(npgpe_set_gradient_baseline(h, grad_baseline), NPGPE_OK);
    if (m == NPGPE_NEWTON) {
        assert_int_equal(npgpe_set_hessian_baseline(h, hess_baseline), NPGPE_OK);
        assert_int_equal(npgpe_set_double_sampling(h, double_sampling), NPGPE_OK);
    }
    if (max_pending)
        assert_int_equal(npgpe_set_max_pending(h, max_pending), NPGPE_OK);
    assert_int_equal(npgpe_set_antithetic(h, antithetic), NPGPE_OK);
}

#endif
