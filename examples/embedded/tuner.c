/* See tuner.h. */
#include "tuner.h"

#include <string.h>

double tuner_episode_return(const double *theta)
{
    /* x'' = u, u = -kp x - kd x', from x = 1 at rest, 80 steps of 25 ms
     * (explicit Euler), cost x^2 + 0.05 u^2 per step; the cost is squashed so
     * that an unstable pair of gains gives a bounded, finite return. */
    const double dt = 0.025;
    double x = 1.0, v = 0.0, cost = 0.0;
    for (int k = 0; k < 80; ++k) {
        const double u = -theta[0] * x - theta[1] * v;
        cost += dt * (x * x + 0.05 * u * u);
        x += dt * v;
        v += dt * u;
    }
    return -cost / (1.0 + cost / 100.0);
}

npgpe_status tuner_init(tuner *t, tuner_storage *storage, size_t checkpoint_every, uint64_t seed)
{
    const double mean0[TUNER_DIM] = {2.0, 1.0}, sigma[TUNER_DIM] = {0.5, 0.25};
    npgpe_status s;
    memset(t, 0, sizeof *t);
    t->storage = storage;
    t->checkpoint_every = checkpoint_every;
    if ((s = npgpe_create(&t->h, NPGPE_NEWTON, TUNER_DIM, mean0, sigma, TUNER_BATCH, seed)) != NPGPE_OK)
        return s;
    if ((s = npgpe_set_estimator(t->h, NPGPE_ESTIMATOR_REGRESSION)) != NPGPE_OK ||
        (s = npgpe_set_step_control(t->h, NPGPE_STEP_LINE_SEARCH)) != NPGPE_OK ||
        (s = npgpe_set_step_work(t->h, TUNER_STEP_WORK)) != NPGPE_OK ||
        (s = npgpe_save(t->h, NULL, 0, &t->checkpoint_size)) != NPGPE_OK)
        goto fail;
    if (t->checkpoint_size > TUNER_CHECKPOINT_CAP) {
        s = NPGPE_ENOMEM;
        goto fail;
    }
    return NPGPE_OK;
fail:
    tuner_destroy(t);
    return s;
}

/* Into the older slot; only a complete blob gets a serial. */
static npgpe_status checkpoint(tuner *t)
{
    tuner_slot *a = &t->storage->slot[0], *b = &t->storage->slot[1];
    tuner_slot *older = a->serial <= b->serial ? a : b;
    size_t len = 0;
    older->len = 0;
    const npgpe_status s = npgpe_save(t->h, older->blob, sizeof older->blob, &len);
    if (s != NPGPE_OK)
        return s;
    older->len = len;
    older->serial = ++t->serial;
    return NPGPE_OK;
}

npgpe_status tuner_period(tuner *t, int *stepped)
{
    double theta[TUNER_DIM];
    uint64_t id;
    npgpe_status s;
    if (stepped)
        *stepped = 0;
    if (npgpe_asks_left(t->h) > 0) {
        if ((s = npgpe_sample(t->h, theta, &id)) != NPGPE_OK ||
            (s = npgpe_report_return(t->h, id, tuner_episode_return(theta))) != NPGPE_OK)
            return s;
    }
    if (npgpe_asks_left(t->h) > 0)
        return NPGPE_OK;
    const size_t it = npgpe_iteration(t->h);
    s = npgpe_step(t->h);
    if (s == NPGPE_ENUMERIC) /* a degenerate batch: draw a new one */
        return npgpe_discard_batch(t->h);
    /* An error, the next line-search phase, or a step whose work goes on in
     * the next period (npgpe_asks_left stays 0 until it is done). */
    if (s != NPGPE_OK || npgpe_iteration(t->h) == it)
        return s;
    if (stepped)
        *stepped = 1;
    return npgpe_iteration(t->h) % t->checkpoint_every == 0 ? checkpoint(t) : NPGPE_OK;
}

npgpe_status tuner_restore(tuner *t)
{
    tuner_slot *a = &t->storage->slot[0], *b = &t->storage->slot[1];
    tuner_slot *order[2] = {a->serial >= b->serial ? a : b, a->serial >= b->serial ? b : a};
    npgpe_destroy(t->h);
    t->h = NULL;
    for (int i = 0; i < 2; ++i) {
        if (order[i]->len == 0 || npgpe_load(&t->h, order[i]->blob, order[i]->len) != NPGPE_OK) {
            order[i]->len = 0; /* the next checkpoint goes here */
            order[i]->serial = 0;
            continue;
        }
        t->serial = order[i]->serial;
        return NPGPE_OK;
    }
    return NPGPE_ECORRUPT;
}

void tuner_destroy(tuner *t)
{
    npgpe_destroy(t->h);
    t->h = NULL;
}
