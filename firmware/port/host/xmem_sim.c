/* Simulated EEPROM. A torn write leaves each byte of the page old, new or random. */
#include "xmem_sim.h"

#include <string.h>

static uint32_t next_random(xmem_sim *m)
{
    m->rng = m->rng * 1664525u + 1013904223u;
    return m->rng >> 8;
}

static void apply_stuck(xmem_sim *m)
{
    for (uint32_t i = 0; i < m->n_stuck; i++) {
        const xmem_stuck *s = &m->stuck[i];
        m->data[s->addr] = (uint8_t)((m->data[s->addr] & ~s->mask) | (s->value & s->mask));
    }
}

/* Whether a read of [addr, addr+len) hits one of `faults` (and uses one of its times). */
static bool hits(xmem_read_fault *faults, uint32_t n, uint32_t writes, uint32_t addr,
                 size_t len)
{
    bool fail = false;
    for (uint32_t i = 0; i < n; i++) {
        xmem_read_fault *f = &faults[i];
        if (f->reads_left == 0 || writes < f->from_write || addr >= f->addr + f->len ||
            addr + len <= f->addr) {
            continue;
        }
        if (f->reads_left != XMEM_FOREVER) {
            f->reads_left--;
        }
        fail = true;
    }
    return fail;
}

static int sim_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    xmem_sim *m = ctx;
    if (m->dead || addr > m->size || len > m->size - addr) {
        return -1;
    }
    m->reads++;
    if (hits(m->read_faults, m->n_read_faults, m->writes, addr, len)) {
        return -1;
    }
    memcpy(buf, m->data + addr, len);
    for (uint32_t i = 0; i < m->n_lies; i++) {
        xmem_read_fault *f = &m->lies[i];
        if (hits(f, 1, m->writes, addr, len)) {
            uint32_t at = f->addr > addr ? f->addr - addr : 0u; /* the range's first byte */
            buf[at] ^= (uint8_t)(1u << (next_random(m) % 8u));
        }
    }
    return 0;
}

static void notify(xmem_sim *m, uint32_t addr, size_t len)
{
    if (m->observer != NULL) {
        m->observer(m->observer_ctx, addr, (uint32_t)len);
    }
}

static void tear(xmem_sim *m, uint32_t addr, const uint8_t *buf, size_t len)
{
    uint32_t page = addr - addr % m->page_size;
    for (uint32_t i = 0; i < m->page_size; i++) {
        uint32_t a = page + i;
        uint32_t pick = next_random(m) % 3u;
        if (pick == 1u && a >= addr && a < addr + len) {
            m->data[a] = buf[a - addr];
        } else if (pick == 2u) {
            m->data[a] = (uint8_t)next_random(m);
        }
    }
}

static int sim_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    xmem_sim *m = ctx;
    if (m->dead || addr > m->size || len > m->size - addr || len == 0 ||
        addr / m->page_size != (addr + (uint32_t)len - 1u) / m->page_size) {
        return -1;
    }
    m->writes++;
    uint32_t page = addr / m->page_size;
    if (m->cut_at_write != 0 && m->writes == m->cut_at_write) {
        tear(m, addr, buf, len);
        apply_stuck(m);
        m->dead = true;
        notify(m, addr, len);
        return -1;
    }
    if (m->drop_at_write != 0 && m->writes == m->drop_at_write) {
        return 0; /* the part acknowledged, the cells did not change */
    }
    bool fails = m->fail_count != 0 && m->writes >= m->fail_from &&
                 m->writes - m->fail_from < m->fail_count;
    if (fails && m->fail_took != XMEM_TOOK_ALL) {
        if (m->fail_took == XMEM_TOOK_PART) {
            size_t part = len > 1u ? 1u + next_random(m) % (len - 1u) : 0u;
            memcpy(m->data + addr, buf, part); /* a first part took, never all of it */
            apply_stuck(m);
            notify(m, addr, len);
        }
        return -1;
    }
    memcpy(m->data + addr, buf, len);
    if (page < XMEM_SIM_MAX_PAGES && ++m->page_writes[page] > m->wear_limit &&
        m->wear_limit != 0) {
        m->data[addr + (uint32_t)(next_random(m) % len)] ^= (uint8_t)(1u << (next_random(m) % 8u));
    }
    apply_stuck(m);
    notify(m, addr, len);
    return fails ? -1 : 0;
}

const bt_xmem *xmem_sim_init(xmem_sim *m, uint32_t size, uint32_t page_size, uint32_t seed)
{
    memset(m->data, 0xFF, sizeof m->data);
    m->size = size <= XMEM_SIM_MAX_SIZE ? size : XMEM_SIM_MAX_SIZE;
    m->page_size = page_size;
    m->writes = 0;
    m->reads = 0;
    m->cut_at_write = 0;
    m->dead = false;
    m->rng = seed;
    m->observer = NULL;
    m->observer_ctx = NULL;
    xmem_sim_clear_faults(m);
    m->port = (bt_xmem){.ctx = m, .read = sim_read, .write = sim_write, .size = m->size,
                       .page_size = page_size};
    return &m->port;
}

void xmem_sim_clear_faults(xmem_sim *m)
{
    m->n_read_faults = 0;
    m->n_stuck = 0;
    m->drop_at_write = 0;
    m->fail_from = m->fail_count = 0;
    m->fail_took = XMEM_TOOK_NOTHING;
    m->n_lies = 0;
    m->wear_limit = 0;
    memset(m->page_writes, 0, sizeof m->page_writes);
}

void xmem_sim_cut_after(xmem_sim *m, uint32_t n)
{
    m->cut_at_write = n == 0 ? 0 : m->writes + n;
}

void xmem_sim_power_on(xmem_sim *m)
{
    m->dead = false;
    m->cut_at_write = 0;
}

void xmem_sim_fail_reads(xmem_sim *m, uint32_t addr, uint32_t len, uint32_t count)
{
    xmem_sim_fail_reads_after(m, 0, addr, len, count);
}

void xmem_sim_fail_reads_after(xmem_sim *m, uint32_t n, uint32_t addr, uint32_t len,
                               uint32_t count)
{
    if (m->n_read_faults < XMEM_SIM_MAX_FAULTS) {
        uint32_t from = n == 0 ? 0 : m->writes + n;
        m->read_faults[m->n_read_faults++] = (xmem_read_fault){addr, len, count, from};
    }
}

void xmem_sim_flip(xmem_sim *m, uint32_t addr, uint8_t bit)
{
    if (addr < m->size) {
        m->data[addr] ^= (uint8_t)(1u << (bit % 8u));
    }
}

void xmem_sim_stick(xmem_sim *m, uint32_t addr, uint8_t bit, bool value)
{
    if (addr < m->size && m->n_stuck < XMEM_SIM_MAX_FAULTS) {
        uint8_t mask = (uint8_t)(1u << (bit % 8u));
        m->stuck[m->n_stuck++] = (xmem_stuck){addr, mask, value ? mask : 0u};
        apply_stuck(m);
    }
}

void xmem_sim_drop_after(xmem_sim *m, uint32_t n)
{
    m->drop_at_write = n == 0 ? 0 : m->writes + n;
}

void xmem_sim_wear_limit(xmem_sim *m, uint32_t limit)
{
    m->wear_limit = limit;
}

void xmem_sim_fail_writes(xmem_sim *m, uint32_t n, uint32_t count, xmem_took took)
{
    m->fail_from = m->writes + n;
    m->fail_count = n == 0 ? 0 : count;
    m->fail_took = took;
}

void xmem_sim_lie_reads(xmem_sim *m, uint32_t addr, uint32_t len, uint32_t count)
{
    xmem_sim_lie_reads_after(m, 0, addr, len, count);
}

void xmem_sim_lie_reads_after(xmem_sim *m, uint32_t n, uint32_t addr, uint32_t len,
                              uint32_t count)
{
    if (m->n_lies < XMEM_SIM_MAX_FAULTS) {
        uint32_t from = n == 0 ? 0 : m->writes + n;
        m->lies[m->n_lies++] = (xmem_read_fault){addr, len, count, from};
    }
}

void xmem_sim_observe(xmem_sim *m, xmem_observer fn, void *ctx)
{
    m->observer = fn;
    m->observer_ctx = ctx;
}
