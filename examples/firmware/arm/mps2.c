/* mps2-an385 (Cortex-M3) / mps2-an386 (Cortex-M4): board services.
** The FPGAIO block's 32-bit COUNTER (0x40028018) counts the 25 MHz board clock.
** Under QEMU's -icount shift=0 one instruction is 1 ns of virtual time, so the
** counter advances once per 40 instructions, identically on every run. It is
** extended to 64 bits here (reads must come at least once per 2^32 ticks, 171 G
** instructions: each frame reads it twice). */
#include "fw.h"

#define FPGAIO_COUNTER (*(volatile uint32_t *)0x40028018u)

#ifdef FW_CPU_M4
const char fw_board[] = "mps2-an386";
#else
const char fw_board[] = "mps2-an385";
#endif

static uint32_t last, high;

void fw_counter_init(void) { last = FPGAIO_COUNTER; high = 0; }

uint64_t fw_counter_read(void)
{
	uint32_t now = FPGAIO_COUNTER;
	if (now < last) high++;
	last = now;
	return (uint64_t)high << 32 | now;
}
uint32_t fw_counter_scale(void) { return 40; }
