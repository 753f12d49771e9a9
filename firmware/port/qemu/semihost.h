/* ARM semihosting (BKPT 0xAB): host file access through QEMU's
 * `-semihosting-config enable=on,target=native`. Without it the BKPT faults. */
#ifndef BT_SEMIHOST_H
#define BT_SEMIHOST_H

#include <stddef.h>
#include <stdint.h>

/* open modes (the fopen strings they stand for) */
#define SH_MODE_RB_PLUS 3 /* "r+b": an existing file, read and write */
#define SH_MODE_WB_PLUS 7 /* "w+b": create or truncate, read and write */

int sh_open(const char *name, size_t name_len, int mode); /* handle, or -1 */
int sh_seek(int handle, uint32_t pos);                     /* 0, or negative */
int32_t sh_flen(int handle);                               /* length, or -1 */
/* both return the number of bytes NOT transferred (0: all of them) */
size_t sh_read(int handle, uint8_t *buf, size_t len);
size_t sh_write(int handle, const uint8_t *buf, size_t len);
/* the command line given with `-semihosting-config ...,arg=...`; 0 on success */
int sh_cmdline(char *buf, size_t cap);

#endif
