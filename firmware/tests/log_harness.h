/* The record log's test runner, in the manner of littlefs's: test cases are data (a
 * memory geometry and a list of operations), and a case marked reentrant is run with a
 * power cut at every write, combined with every fault class. Each run is checked
 * against a model of what was committed, taken from the memory itself: a record is
 * committed from the moment its copy A is durable (docs/log-format.md), whatever its
 * append returned; an erase from its first durable write. Shared by test_log_runner
 * (the matrix) and log_explorer (random cuts and faults). With H_TRACE set in the
 * environment every write and append goes to stderr (`H_TRACE=1 log_explorer --replay
 * ...` retraces one failing run). */
#ifndef BT_LOG_HARNESS_H
#define BT_LOG_HARNESS_H

#include <stdbool.h>
#include <stdint.h>

typedef enum { H_APPEND = 0, H_ERASE = 1, H_REMOUNT = 2 } h_op_kind;

typedef struct {
    uint8_t kind; /* h_op_kind */
    uint16_t id;  /* append: which record (the harness makes its contents from it) */
} h_op;

#define H_MAX_OPS 64u

typedef struct {
    const char *name;
    uint32_t size, page; /* record memory geometry, bytes */
    const h_op *ops;
    uint32_t n_ops;
    bool reentrant; /* run with a cut at every write and every fault class */
} h_case;

typedef enum {
    FC_NONE,
    /* before the cut: the part misbehaves while the session runs, from write `at` on */
    FC_READ_FAIL, /* the next 12 reads fail (the part busy after a write, a stuck bus) */
    FC_READ_LIE,  /* the next 2 reads return a flipped bit without an error */
    FC_FAIL_TOOK, /* 4 writes report failure although the data took */
    FC_FAIL_PART, /* 4 writes report failure, and a first part of each took */
    FC_DROP,      /* write `at` reports success and does not take */
    FC_STUCK,     /* a stuck cell at byte `at` % 64 of a slot appends go to */
    FC_WEAR,      /* every page takes 3 writes cleanly, later ones leave a bit wrong */
    FC_FLIP_EARLY, /* at write `at`, a bit of one copy of a committed record flips */
    /* after the cut: what the next mount meets */
    FC_UNREAD_ONE,  /* one copy of a committed record unreadable for good */
    FC_UNREAD_BOTH, /* both copies: it may read as damaged */
    FC_FLIP_ONE,    /* a bit flipped in one copy */
    FC_FLIP_BOTH,   /* a bit flipped in each copy: it may read as damaged */
    FC_HEADERS,     /* both headers damaged */
    FC_MOUNT_READ,  /* the record's copies fail their next two reads each */
    FC_MOUNT_LIE,   /* the record's copies read wrong (no error) twice each */
    FC_CLASSES
} h_fault_class;

typedef struct {
    h_fault_class cls;
    uint32_t at; /* the write it strikes at, or its variant (a stuck cell's byte) */
} h_fault;

extern const char *const h_fault_names[FC_CLASSES];

/* The declared cases (log_cases.c). */
extern const h_case h_cases[];
extern const uint32_t h_n_cases;

/* Variants of a class to sweep, for a run that makes `writes` writes: every write
 * position for the classes that strike at a write, every byte for a stuck cell. */
uint32_t h_variants(h_fault_class cls, uint32_t writes);

/* Whether the class strikes before the cut (during the session). */
bool h_strikes_before(h_fault_class cls);

/* Run case `c` with fault `f` and a power cut during write `cut` (0: none); after the
 * cut, check, then (reentrant) run the case's remaining operations and check again.
 * Returns NULL when the log kept its promise, else what broke. *writes: the writes made
 * before the cut (all of them without one). */
const char *h_run(const h_case *c, const h_fault *f, uint32_t cut, uint32_t tear_seed,
                  uint32_t *writes);

#endif
