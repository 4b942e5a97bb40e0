/* Writes the seed corpus of the fuzzers: checkpoint blobs of each method and
 * option at several points of a run (corpus/load/, each behind the mode byte
 * of fuzz_load.c, named after their format version: the corpus keeps the
 * blobs of older versions that earlier libraries wrote), and API programs in
 * the encoding of fuzz_api.c that
 * create handles and drive them through every phase (corpus/api/).
 *   cc -Iinclude tests/fuzz/make_corpus.c -Lbuild/src -lnpgpe -o mk && ./mk tests/fuzz/corpus */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <npgpe.h>

static void put(const char *dir, const char *name, const unsigned char *p, size_t n, int prefix)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(1);
    }
    if (prefix >= 0)
        fputc(prefix, f);
    fwrite(p, 1, n, f);
    fclose(f);
}

static double value(const double *t, size_t d)
{
    double q = 0;
    for (size_t i = 0; i < d; ++i)
        q += (t[i] - 1) * (t[i] - 1);
    return 3 - q / (1 + q / 100);
}

/* Noise of sd about 0.03 from a fixed sequence, so that the corpus is the
 * same at every run. */
static double noise(void)
{
    static unsigned x = 12345u;
    x = x * 1103515245u + 12345u;
    return 0.1 * ((double)(x >> 16) / 65536.0 - 0.5);
}

static void blobs(const char *dir)
{
    static unsigned char buf[1 << 16];
    /* recommended: npgpe_create_recommended (the other fields unused), its
     * returns noisy or exact, a budget; phases: run before each save point
     * after the first. */
    struct {
        const char *name;
        npgpe_method m;
        size_t d, batch;
        int anti, est, ctl;
        int recommended, noisy, phases;
    } cfg[] = {
        {"pgpe", NPGPE_PGPE, 2, 8, 0, 0, 0, 0, 0, 1},
        {"natural-anti", NPGPE_NATURAL, 3, 8, 1, 0, 0, 0, 0, 1},
        {"newton", NPGPE_NEWTON, 3, 12, 0, 0, 0, 0, 0, 1},
        {"newton-anti", NPGPE_NEWTON, 2, 12, 1, 0, 0, 0, 0, 1},
        {"newton-regression", NPGPE_NEWTON, 2, 12, 0, 1, 0, 0, 0, 1},
        {"newton-linesearch", NPGPE_NEWTON, 2, 12, 0, 0, 1, 0, 0, 1},
        {"newton-trust", NPGPE_NEWTON, 1, 8, 1, 0, 2, 0, 0, 1},
        /* the ring, the noise estimate, the stall restart, the average's windows */
        {"recommended-exact", NPGPE_NEWTON, 3, 0, 0, 0, 0, 1, 0, 40},
        {"recommended-noisy", NPGPE_NEWTON, 2, 0, 0, 0, 0, 1, 1, 8},
    };
    for (size_t c = 0; c < sizeof cfg / sizeof *cfg; ++c) {
        const double mu[3] = {0.1, 0.2, 0.3}, s[3] = {0.2, 0.3, 0.1};
        npgpe *h = NULL;
        if (cfg[c].recommended) {
            npgpe_create_recommended(&h, cfg[c].d, mu, s, 5);
            npgpe_set_max_evaluations(h, 4000);
        } else {
            npgpe_create(&h, cfg[c].m, cfg[c].d, mu, s, cfg[c].batch, 5);
            if (cfg[c].m == NPGPE_NEWTON) {
                npgpe_set_estimator(h, (npgpe_estimator)cfg[c].est);
                npgpe_set_step_control(h, (npgpe_step_control)cfg[c].ctl);
            }
            npgpe_set_antithetic(h, cfg[c].anti);
        }
        for (int point = 0; point < 4; ++point) {
            /* point 0: fresh; then mid-phase after 1, 2, 3 times `phases` phases */
            double theta[3];
            uint64_t id;
            for (int p = 0; p < point * cfg[c].phases; ++p) {
                while (npgpe_asks_left(h) > 0) {
                    npgpe_sample(h, theta, &id);
                    npgpe_report_return(h, id, value(theta, cfg[c].d) + (cfg[c].noisy ? noise() : 0.0));
                }
                if (npgpe_step(h) != NPGPE_OK)
                    npgpe_discard_batch(h);
            }
            if (point > 0 && npgpe_asks_left(h) >= 3) {
                npgpe_sample(h, theta, &id);
                npgpe_sample(h, theta, &id);
                npgpe_report_return(h, id, 1.0);
                npgpe_sample(h, theta, &id);
            }
            size_t n = 0;
            npgpe_save(h, buf, sizeof buf, &n);
            char name[64]; /* the format version (offset 8, u32 little-endian), the configuration, the point */
            const unsigned version = buf[8] | buf[9] << 8 | buf[10] << 16 | (unsigned)buf[11] << 24;
            snprintf(name, sizeof name, "v%u-%s-%d", version, cfg[c].name, point);
            put(dir, name, buf, n, point % 2); /* raw and with checksum fix-up */
        }
        npgpe_destroy(h);
    }
}

static void api(const char *dir)
{
    /* slot, op, args... (fuzz_api.c). create: op 0, method, dim index,
     * batch index, mode 0, then per dim a mu and a sigma byte, then 8 seed
     * bytes. run_phases: op 21, phases, scale (table index 2 = 1.0). */
    const unsigned char newton[] = {0, 0, 2, 4, 12, 0, 10, 4, 12, 6, 8, 2, 0, 0, 0, 0, 0, 0, 0, 9,
                                    0, 21, 7, 2, 0, 20, 0, 19, 0, 0, 24, 0, 22, 0, 77, 1, 0, 21, 3, 2};
    const unsigned char pgpe_anti[] = {1, 0, 0, 2, 8, 0, 10, 4, 14, 6, 0, 0, 0, 0, 0, 0, 0, 3,
                                       1, 6, 1, 1, 2, 7, 1, 21, 5, 2, 1, 13, 0, 1, 13, 0, 1, 15, 0, 0,
                                       1, 17, 1, 20, 1, 16, 2, 0, 1, 0, 2, 1, 17};
    const unsigned char linesearch[] = {2, 0, 2, 2, 12, 0, 3, 3, 16, 4, 0, 0, 0, 0, 0, 0, 0, 1,
                                        2, 10, 2, 2, 11, 3, 2, 21, 7, 2, 2, 20, 2, 21, 6, 2, 2, 14, 4,
                                        2, 18, 2, 21, 2, 2};
    const unsigned char trust[] = {0, 0, 2, 4, 13, 0, 1, 2, 3, 4, 5, 6, 0, 0, 0, 0, 0, 0, 0, 2,
                                   0, 10, 3, 0, 6, 1, 0, 12, 1, 0, 21, 7, 13, 0, 20, 0, 21, 7, 2};
    const unsigned char regression[] = {0, 0, 2, 2, 14, 0, 1, 2, 3, 4, 0, 0, 0, 0, 0, 0, 0, 4,
                                        0, 9, 2, 0, 21, 7, 2, 0, 20, 0, 21, 7, 15, 0, 19, 0};
    const unsigned char misuse[] = {0, 0, 9, 9, 1, 0, 0, 0, 4, 0, 5, 5, 5, 5, 0, 0, 0, 0, 0, 0, 0, 0,
                                    0, 0, 1, 1, 8, 29, 0, 0, 0, 0, 0, 0, 0, 0,
                                    1, 2, 29, 1, 7, 13, 1, 15, 220, 1, 2, 3, 4, 5, 6, 7, 8, 29,
                                    1, 17, 1, 13, 1, 1, 13, 2, 1, 23, 3, 0, 0, 1, 19, 255};
    put(dir, "newton", newton, sizeof newton, -1);
    put(dir, "pgpe-antithetic", pgpe_anti, sizeof pgpe_anti, -1);
    put(dir, "line-search", linesearch, sizeof linesearch, -1);
    put(dir, "trust-region", trust, sizeof trust, -1);
    put(dir, "regression", regression, sizeof regression, -1);
    put(dir, "misuse", misuse, sizeof misuse, -1);
}

int main(int argc, char **argv)
{
    if (argc != 2)
        return 2;
    char d[512];
    snprintf(d, sizeof d, "%s/load", argv[1]);
    blobs(d);
    snprintf(d, sizeof d, "%s/api", argv[1]);
    api(d);
    return 0;
}
