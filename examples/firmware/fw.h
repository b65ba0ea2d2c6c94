/* patchline firmware example: what the board-independent parts share.
**
** Layers (one file each, lowest first):
**   arm/startup.c, rv32/start.S   reset, vector table / trap, stack painting
**   semihost.c (+ arch call)      ARM / RISC-V semihosting, raw (no libc)
**   libc/string.c                 the few string.h routines the core and GCC need
**   sink_*.c                      THE SEAM: where a finished line leaves the chip
**   port.c                        the pl_port (ops->line) on top of the sink
**   main.c                        scene in flash, static arena, render, report
**
** The seam a board port replaces (see README.md): fw_sink_begin, fw_sink_line,
** fw_sink_sync, fw_sink_end. sink_semihost.c writes lines into a file in QEMU's
** working directory; sink_ssd0323.c drives the lm3s6965evb OLED over SPI.
*/
#ifndef FW_H
#define FW_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"

/* --- semihosting (semihost.c; fw_sh_call is per architecture) --- */
enum {
	FW_SYS_OPEN = 0x01, FW_SYS_CLOSE = 0x02, FW_SYS_WRITE0 = 0x04,
	FW_SYS_WRITE = 0x05, FW_SYS_SEEK = 0x0A, FW_SYS_EXIT_EXTENDED = 0x20
};
/* One semihosting call: op in r0/a0, arg (a pointer or a value) in r1/a1. */
long fw_sh_call(long op, void *arg);
/* Prints a NUL-terminated string on the host's console (QEMU's stderr). */
void fw_puts(const char *s);
/* Prints "key=value " pieces; fw_putu is decimal, fw_putx is 0x-prefixed hex. */
void fw_putu(uint32_t v);
void fw_putu64(uint64_t v);
void fw_putx(uint32_t v);
void fw_putkv(const char *key, uint32_t v);
/* Opens `name` on the host for writing ("wb"); returns a handle >= 0 or -1. */
long fw_sh_open_wb(const char *name);
/* Writes n bytes; returns 0 or -1. */
int fw_sh_write(long h, const void *buf, size_t n);
/* Moves the write position to `pos` bytes from the start; returns 0 or -1. */
int fw_sh_seek(long h, uint32_t pos);
void fw_sh_close(long h);
/* Ends the emulation with exit code `code` (SYS_EXIT_EXTENDED). */
void fw_exit(int code) __attribute__((noreturn));

/* --- the sink: the seam a board port replaces with SPI/DMA --- */
/* A frame starts: fi gives size, format, order and bytes per line; tag names the
** frame (the semihosting sink opens "<tag>.raw"). Returns 0 or a pl_err. */
int fw_sink_begin(const pl_frame_info *fi, const char *tag);
/* Sends the finished line of row y (nbytes packed pixels). The bytes stay valid
** only until fw_sink_line returns (one line buffer) or, with two line buffers,
** until the next fw_sink_sync(). Returns 0 or a pl_err. */
int fw_sink_line(int32_t y, const uint8_t *px, size_t nbytes);
/* Waits until the last line handed over has left (DMA complete). */
int fw_sink_sync(void);
/* The frame is complete (latch, page flip, close the file). */
int fw_sink_end(void);
/* How many line buffers the sink wants (1, or 2 for DMA double buffering). */
unsigned fw_sink_line_buffers(void);

/* --- the line port (port.c): pl_port whose ops call the sink --- */
typedef struct fw_port_state {
	const char *tag;
	uint32_t lines;        /* lines sent in this frame */
	int32_t last_y;
} fw_port_state;
void fw_port_make(pl_port *p, fw_port_state *st, pl_format f, pl_order o, const char *tag);

/* --- per-architecture services --- */
/* Cheap instruction-count estimate, a free-running counter: mps2 FPGAIO (25 MHz of
** virtual time = 40 instructions a tick under -icount shift=0), RV32 minstret
** (1 a tick; minstreth:minstret). Read as 64 bits. fw_counter_scale() gives
** instructions per tick, 0 when the board has no counter (lm3s: reads 0). */
void fw_counter_init(void);
uint64_t fw_counter_read(void);
uint32_t fw_counter_scale(void);
/* The stack region painted at reset (startup code) and its measured peak use. */
size_t fw_stack_peak(void);
size_t fw_stack_size(void);
/* An empty function whose address the instruction-counting plugin watches: each
** call records the executed-instruction count at that point (mark=ADDR). */
void fw_mark(uint32_t id);

/* The board's name for the report ("mps2-an385" ...). */
extern const char fw_board[];

#endif
