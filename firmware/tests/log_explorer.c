/* Random explorer of the record log: random sequences of appends, erases and remounts on
 * random geometries, a power cut at a random write and one fault of a random class at a
 * random moment, checked against the committed-record model (log_harness.c). Seeded and
 * bounded: `log_explorer [--seed S] [--trials N] [--seconds T]` stops at whichever limit
 * comes first and prints the seed; a failure prints the trial and exits 1, and
 * `log_explorer --seed S --trial K` runs that one trial again. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "log_harness.h"

static uint32_t next(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(*x >> 33);
}

static h_op ops[H_MAX_OPS];

/* Trial k of seed s: its case, fault, cut and tear seed. */
static void make_trial(uint32_t seed, uint32_t k, h_case *c, h_fault *f, uint32_t *cut,
                       uint32_t *tear)
{
    uint64_t x = ((uint64_t)seed << 32) ^ (k * 2654435761u) ^ 0x9E3779B97F4A7C15ull;
    static const uint32_t sizes[3][2] = {{4096u, 128u}, {2048u, 128u}, {8192u, 256u}};
    uint32_t g = next(&x) % 3u;
    uint32_t n = 4u + next(&x) % 24u;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t r = next(&x) % 16u;
        ops[i].kind = r == 0 ? H_ERASE : r == 1 ? H_REMOUNT : H_APPEND;
        ops[i].id = (uint16_t)(i + 1u);
    }
    *c = (h_case){"random", sizes[g][0], sizes[g][1], ops, n, true};
    f->cls = (h_fault_class)(next(&x) % FC_CLASSES);
    uint32_t writes = 0;
    h_fault none = {FC_NONE, 0};
    (void)h_run(c, &none, 0, 1u, &writes);
    f->at = f->cls == FC_STUCK ? next(&x) % 64u : 1u + next(&x) % (writes + 4u);
    *cut = next(&x) % (writes + 6u); /* 0: no cut; a few beyond the end: none either */
    *tear = next(&x);
}

int main(int argc, char **argv)
{
    uint32_t seed = 1, trials = 1000000u, only = 0xFFFFFFFFu;
    double seconds = 1e9;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--seed") == 0) {
            seed = (uint32_t)strtoul(argv[i + 1], NULL, 0);
        } else if (strcmp(argv[i], "--trials") == 0) {
            trials = (uint32_t)strtoul(argv[i + 1], NULL, 0);
        } else if (strcmp(argv[i], "--seconds") == 0) {
            seconds = strtod(argv[i + 1], NULL);
        } else if (strcmp(argv[i], "--trial") == 0) {
            only = (uint32_t)strtoul(argv[i + 1], NULL, 0);
        } else if (strcmp(argv[i], "--replay") == 0 && i + 5 < argc) {
            /* one run of test_log_runner's matrix: case class at cut tear */
            uint32_t v[5];
            for (int j = 0; j < 5; j++) {
                v[j] = (uint32_t)strtoul(argv[i + 1 + j], NULL, 0);
            }
            h_fault f = {(h_fault_class)(v[1] % FC_CLASSES), v[2]};
            uint32_t writes;
            const char *why = h_run(&h_cases[v[0] % h_n_cases], &f, v[3], v[4], &writes);
            printf("%s (%u writes)\n", why == NULL ? "passed" : why, writes);
            return why != NULL;
        } else {
            fprintf(stderr, "usage: log_explorer [--seed S] [--trials N] [--seconds T] [--trial K]\n");
            return 2;
        }
    }
    struct timespec t0, now;
    timespec_get(&t0, TIME_UTC);
    double elapsed = 0;
    uint32_t done = 0;
    for (uint32_t k = only == 0xFFFFFFFFu ? 0 : only; k < trials; k++) {
        h_case c;
        h_fault f;
        uint32_t cut, tear, writes;
        make_trial(seed, k, &c, &f, &cut, &tear);
        const char *why = h_run(&c, &f, cut, tear, &writes);
        done++;
        if (why != NULL) {
            printf("log_explorer: seed %u trial %u FAILED: %u ops on %u/%u, fault '%s' at %u, "
                   "cut at write %u: %s\n", seed, k, c.n_ops, c.size, c.page,
                   h_fault_names[f.cls], f.at, cut, why);
            printf("  ops:");
            for (uint32_t i = 0; i < c.n_ops; i++) {
                printf(" %s", c.ops[i].kind == H_APPEND ? "A" : c.ops[i].kind == H_ERASE ? "E" : "M");
            }
            printf("\n  again: log_explorer --seed %u --trial %u\n", seed, k);
            return 1;
        }
        timespec_get(&now, TIME_UTC);
        elapsed = (double)(now.tv_sec - t0.tv_sec) + 1e-9 * (double)(now.tv_nsec - t0.tv_nsec);
        if (only != 0xFFFFFFFFu || elapsed >= seconds) {
            break;
        }
    }
    printf("log_explorer: seed %u, %u trials passed in %.1f s (cuts + one fault of %d classes)\n",
           seed, done, elapsed, FC_CLASSES);
    return 0;
}
