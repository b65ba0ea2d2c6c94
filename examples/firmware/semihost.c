/* Semihosting without a C library: the ARM/RISC-V semihosting calls the firmware
** needs (console, files in QEMU's working directory, exit with a code). Each call
** passes one pointer to a block of 32-bit words, as the ARM semihosting spec says
** for 32-bit targets; RISC-V semihosting uses the same numbers and blocks.
*/
#include "fw.h"

void fw_puts(const char *s)
{
	fw_sh_call(FW_SYS_WRITE0, (void *)(uintptr_t)s);
}

void fw_putu(uint32_t v)
{
	char b[11];
	int i = 10;
	b[i] = 0;
	do { b[--i] = (char)('0' + v % 10u); v /= 10u; } while (v);
	fw_puts(b + i);
}

void fw_putu64(uint64_t v)
{
	char b[21];
	int i = 20;
	b[i] = 0;
	do { b[--i] = (char)('0' + v % 10u); v /= 10u; } while (v);
	fw_puts(b + i);
}

void fw_putx(uint32_t v)
{
	char b[11];
	int i;
	b[0] = '0'; b[1] = 'x'; b[10] = 0;
	for (i = 0; i < 8; i++)
		b[9 - i] = "0123456789abcdef"[(v >> (4 * i)) & 15u];
	fw_puts(b);
}

void fw_putkv(const char *key, uint32_t v)
{
	fw_puts(key);
	fw_puts("=");
	fw_putu(v);
	fw_puts(" ");
}

static size_t len(const char *s)
{
	size_t n = 0;
	while (s[n]) n++;
	return n;
}

long fw_sh_open_wb(const char *name)
{
	/* mode 5 = "wb" in the semihosting fopen-mode table */
	uintptr_t blk[3];
	blk[0] = (uintptr_t)name;
	blk[1] = 5;
	blk[2] = len(name);
	return fw_sh_call(FW_SYS_OPEN, blk);
}

int fw_sh_write(long h, const void *buf, size_t n)
{
	uintptr_t blk[3];
	blk[0] = (uintptr_t)h;
	blk[1] = (uintptr_t)buf;
	blk[2] = n;
	/* returns the number of bytes NOT written */
	return fw_sh_call(FW_SYS_WRITE, blk) == 0 ? 0 : -1;
}

int fw_sh_seek(long h, uint32_t pos)
{
	uintptr_t blk[2];
	blk[0] = (uintptr_t)h;
	blk[1] = pos;
	return fw_sh_call(FW_SYS_SEEK, blk) == 0 ? 0 : -1;
}

void fw_sh_close(long h)
{
	uintptr_t blk[1];
	blk[0] = (uintptr_t)h;
	fw_sh_call(FW_SYS_CLOSE, blk);
}

void fw_exit(int code)
{
	/* ADP_Stopped_ApplicationExit with a subcode: QEMU exits with `code`. */
	uintptr_t blk[2];
	blk[0] = 0x20026;
	blk[1] = (uintptr_t)(unsigned)code;
	for (;;)
		fw_sh_call(FW_SYS_EXIT_EXTENDED, blk);
}
