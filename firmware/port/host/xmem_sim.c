/* Simulated EEPROM. A torn write leaves each byte of the page old, new or random. */
#include "xmem_sim.h"

#include <string.h>

static uint32_t next_random(xmem_sim *m)
{
    m->rng = m->rng * 1664525u + 1013904223u;
    return m->rng >> 8;
}

static int sim_read(void *ctx, uint32_t addr, uint8_t *buf, size_t len)
{
    xmem_sim *m = ctx;
    if (m->dead || addr > m->size || len > m->size - addr) {
        return -1;
    }
    memcpy(buf, m->data + addr, len);
    return 0;
}

static int sim_write(void *ctx, uint32_t addr, const uint8_t *buf, size_t len)
{
    xmem_sim *m = ctx;
    if (m->dead || addr > m->size || len > m->size - addr || len == 0 ||
        addr / m->page_size != (addr + (uint32_t)len - 1u) / m->page_size) {
        return -1;
    }
    m->writes++;
    if (m->cut_at_write != 0 && m->writes == m->cut_at_write) {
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
        m->dead = true;
        return -1;
    }
    memcpy(m->data + addr, buf, len);
    return 0;
}

const bt_xmem *xmem_sim_init(xmem_sim *m, uint32_t size, uint32_t page_size, uint32_t seed)
{
    memset(m->data, 0xFF, sizeof m->data);
    m->size = size <= XMEM_SIM_MAX_SIZE ? size : XMEM_SIM_MAX_SIZE;
    m->page_size = page_size;
    m->writes = 0;
    m->cut_at_write = 0;
    m->dead = false;
    m->rng = seed;
    m->port = (bt_xmem){.ctx = m, .read = sim_read, .write = sim_write, .size = m->size,
                       .page_size = page_size};
    return &m->port;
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
