/* The record log's test cases, as data (log_harness.h): a geometry and a list of
 * operations each. All are reentrant: test_log_runner runs each with a power cut at
 * every write, combined with every fault class. */
#include "log_harness.h"

#define A(id) {H_APPEND, id}
#define ERASE {H_ERASE, 0}
#define REMOUNT {H_REMOUNT, 0}
#define CASE(nm, sz, pg, list, re) {nm, sz, pg, list, sizeof list / sizeof list[0], re}

static const h_op appends[] = {A(1), A(2), A(3), A(4), A(5), A(6), A(7), A(8), A(9)};
static const h_op erases[] = {A(1), A(2), A(3), ERASE, A(4), A(5), ERASE, A(6), A(7)};
static const h_op remounts[] = {A(1), A(2), REMOUNT, A(3), REMOUNT, A(4), A(5), REMOUNT, A(6)};
static const h_op erase_at_once[] = {ERASE, ERASE, A(1), A(2), ERASE, A(3)};
static const h_op to_full[] = {A(1), A(2), A(3), A(4), A(5), A(6), A(7), A(8), A(9), A(10),
                               A(11), A(12), A(13), A(14), A(15), A(16)};
static const h_op wide_pages[] = {A(1), A(2), A(3), A(4), A(5), A(6), REMOUNT, A(7), A(8)};

const h_case h_cases[] = {
    CASE("appends", 4096u, 128u, appends, true),
    CASE("appends and erases", 4096u, 128u, erases, true),
    CASE("remounts between appends", 4096u, 128u, remounts, true),
    CASE("erases of an empty log", 4096u, 128u, erase_at_once, true),
    CASE("to a full log (14 slots)", 2048u, 128u, to_full, true),
    CASE("four slots a page", 8192u, 256u, wide_pages, true),
};

const uint32_t h_n_cases = sizeof h_cases / sizeof h_cases[0];
