/* mps2-an385 (Cortex-M3) / mps2-an386 (Cortex-M4): board services.
** The FPGAIO block's 32-bit COUNTER (0x40028018) counts the 25 MHz board clock.
** Under QEMU's -icount shift=0 one instruction is 1 ns of virtual time, so the
** counter advances once per 40 instructions, identically on every run. */
#include "fw.h"

#define FPGAIO_COUNTER (*(volatile uint32_t *)0x40028018u)

#ifdef FW_CPU_M4
const char fw_board[] = "mps2-an386";
#else
const char fw_board[] = "mps2-an385";
#endif

void fw_counter_init(void) {}
uint32_t fw_counter_read(void) { return FPGAIO_COUNTER; }
uint32_t fw_counter_scale(void) { return 40; }
