/*
 * Tuning task of an embedded controller: libnpgpe tunes the two gains of a
 * PD position controller, one episode per control period. Everything is
 * allocated in tuner_init (the optimizer) or is static (the checkpoint
 * slots); tuner_period allocates nothing.
 *
 * The checkpoint slots stand for memory that survives a reset (retained RAM,
 * flash): two slots written alternately, so that a reset in the middle of a
 * write leaves the other one intact; a slot whose blob fails its CRC is
 * skipped on restore.
 */
#ifndef TUNER_H
#define TUNER_H

#include <stddef.h>
#include <stdint.h>

#include <npgpe.h>

#define TUNER_DIM 2
#define TUNER_BATCH 12          /* the regression fit needs (d+1)(d+2)/2 = 6 */
#define TUNER_CHECKPOINT_CAP 4096 /* bytes per slot, checked in tuner_init */
/* Multiply-adds of the fit's work per period (npgpe_set_step_work): the
 * step's eigen-decomposition is spread over a few periods, each bounded. */
#define TUNER_STEP_WORK 200

typedef struct {
    size_t len;      /* 0: empty */
    uint64_t serial; /* the newer of the two slots has the larger serial */
    unsigned char blob[TUNER_CHECKPOINT_CAP];
} tuner_slot;

typedef struct {
    tuner_slot slot[2];
} tuner_storage;

typedef struct {
    npgpe *h;
    size_t checkpoint_every; /* iterations between checkpoints */
    size_t checkpoint_size;  /* the blob's size at an iteration boundary */
    uint64_t serial;
    tuner_storage *storage;
} tuner;

/* Creates the optimizer and sizes the checkpoint once. Returns NPGPE_OK, or
 * the failing call's status (and t->h is NULL). */
npgpe_status tuner_init(tuner *t, tuner_storage *storage, size_t checkpoint_every, uint64_t seed);

/* One control period: asks one parameter vector, runs its episode, tells the
 * return; steps when the phase is complete, and writes a checkpoint after
 * every checkpoint_every-th iteration. *stepped (may be NULL) is set to 1 when
 * an iteration completed. Allocates nothing. */
npgpe_status tuner_period(tuner *t, int *stepped);

/* After a reset: drops what is left of the optimizer and restores it from
 * the newest valid checkpoint slot (NPGPE_ECORRUPT if neither is valid).
 * Allocates, like tuner_init. */
npgpe_status tuner_restore(tuner *t);

void tuner_destroy(tuner *t);

/* The episode's return for gains theta: position loop of a double integrator. */
double tuner_episode_return(const double *theta);

#endif
