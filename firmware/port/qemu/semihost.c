/* ARM semihosting calls: r0 = operation, r1 = parameter block, result in r0. */
#include "semihost.h"

#define SYS_OPEN 0x01
#define SYS_WRITE 0x05
#define SYS_READ 0x06
#define SYS_SEEK 0x0A
#define SYS_FLEN 0x0C
#define SYS_GET_CMDLINE 0x15

/* AAPCS puts op in r0 and args in r1, where semihosting wants them; the result
 * comes back in r0 */
__attribute__((naked, noinline)) static int32_t call(uint32_t op, void *args)
{
    (void)op;
    (void)args;
    __asm__ volatile("bkpt 0xab\n"
                     "bx lr\n");
}

int sh_open(const char *name, size_t name_len, int mode)
{
    uint32_t args[3] = {(uint32_t)(uintptr_t)name, (uint32_t)mode, (uint32_t)name_len};
    return (int)call(SYS_OPEN, args);
}

int sh_seek(int handle, uint32_t pos)
{
    uint32_t args[2] = {(uint32_t)handle, pos};
    return (int)call(SYS_SEEK, args);
}

int32_t sh_flen(int handle)
{
    uint32_t args[1] = {(uint32_t)handle};
    return call(SYS_FLEN, args);
}

size_t sh_read(int handle, uint8_t *buf, size_t len)
{
    uint32_t args[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)buf, (uint32_t)len};
    return (size_t)(uint32_t)call(SYS_READ, args);
}

size_t sh_write(int handle, const uint8_t *buf, size_t len)
{
    uint32_t args[3] = {(uint32_t)handle, (uint32_t)(uintptr_t)buf, (uint32_t)len};
    return (size_t)(uint32_t)call(SYS_WRITE, args);
}

int sh_cmdline(char *buf, size_t cap)
{
    uint32_t args[2] = {(uint32_t)(uintptr_t)buf, (uint32_t)cap};
    return (int)call(SYS_GET_CMDLINE, args);
}
