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

static bool read_fails(xmem_sim *m, uint32_t addr, size_t len)
{
    bool fail = false;
    for (uint32_t i = 0; i < m->n_read_faults; i++) {
        xmem_read_fault *f = &m->read_faults[i];
        if (f->reads_left == 0 || addr >= f->addr + f->len || addr + len <= f->addr) {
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
    if (read_fails(m, addr, len)) {
        return -1;
    }
    memcpy(buf, m->data + addr, len);
    return 0;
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
        return -1;
    }
    if (m->drop_at_write != 0 && m->writes == m->drop_at_write) {
        return 0; /* the part acknowledged, the cells did not change */
    }
    memcpy(m->data + addr, buf, len);
    if (page < XMEM_SIM_MAX_PAGES && ++m->page_writes[page] > m->wear_limit &&
        m->wear_limit != 0) {
        m->data[addr + (uint32_t)(next_random(m) % len)] ^= (uint8_t)(1u << (next_random(m) % 8u));
    }
    apply_stuck(m);
    return 0;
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
    if (m->n_read_faults < XMEM_SIM_MAX_FAULTS) {
        m->read_faults[m->n_read_faults++] = (xmem_read_fault){addr, len, count};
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
