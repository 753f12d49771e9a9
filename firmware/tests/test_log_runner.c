/* The record log's test cases, declared as data, and the power-cut x fault matrix: every
 * case marked reentrant runs with a power cut at every write (and none), combined with
 * every fault class and every variant of it (a stuck cell on every byte of a record, a
 * dropped write, a write failing although it took, reads failing or lying, from every
 * write position), each run checked against the committed-record model of
 * log_harness.c. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>
#include <cmocka.h>

#include "log_harness.h"

/* Which cuts a variant runs with. A class with one variant: every cut. A class swept
 * over every write position: the cuts just before and after its write (a fault
 * striking before the cut and after it), and every sixth cut besides, so that each cut
 * meets many positions. A stuck cell on every byte: every fourth cut, staggered. */
static bool swept(uint32_t variants, uint32_t writes, uint32_t at, uint32_t cut)
{
    if (variants == 1u) {
        return true;
    }
    if (variants == writes) {
        return (cut + 2u >= at && cut <= at + 4u) || (cut + at) % 6u == 0;
    }
    return (cut + at) % 4u == 0;
}

static void run_case(uint32_t ci, uint32_t *runs, uint32_t *failures)
{
    const h_case *c = &h_cases[ci];
    for (int cls = 0; cls < FC_CLASSES; cls++) {
        uint32_t first_failures = *failures;
        h_fault plain = {(h_fault_class)cls, 0};
        uint32_t writes = 0;
        (void)h_run(c, &plain, 0, 1u, &writes);
        uint32_t variants = h_variants((h_fault_class)cls, writes);
        for (uint32_t v = 0; v < variants; v++) {
            h_fault f = {(h_fault_class)cls, variants == writes ? v + 1u : v};
            uint32_t total = 0;
            const char *why = h_run(c, &f, 0, 7u + v, &total);
            uint32_t cuts = c->reentrant ? total + 1u : 0u;
            for (uint32_t cut = 0; cut <= cuts; cut++) {
                if (cut > 0 && !swept(variants, writes, f.at, cut)) {
                    continue;
                }
                if (cut > 0) {
                    uint32_t ignored;
                    why = h_run(c, &f, cut, 7919u * cut + v, &ignored);
                }
                (*runs)++;
                if (why != NULL) {
                    if ((*failures)++ == first_failures) {
                        print_error("case '%s', fault '%s' at %u, cut at write %u: %s\n"
                                    "  again: log_explorer --replay %u %d %u %u %u\n",
                                    c->name, h_fault_names[cls], f.at, cut, why, ci, cls,
                                    f.at, cut, cut > 0 ? 7919u * cut + v : 7u + v);
                    }
                }
            }
        }
    }
}

static void every_case_every_cut_every_fault(void **state)
{
    (void)state;
    uint32_t runs = 0, failures = 0;
    clock_t start = clock();
    for (uint32_t i = 0; i < h_n_cases; i++) {
        run_case(i, &runs, &failures);
    }
    print_message("log runner: %u cases, %d fault classes, %u runs in %.1f s CPU, %u failed\n",
                  h_n_cases, FC_CLASSES, runs, (double)(clock() - start) / CLOCKS_PER_SEC,
                  failures);
    assert_int_equal(failures, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_case_every_cut_every_fault),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
