/* RV32 qemu virt: board services and the trap handler.
** minstret counts retired instructions (exact under -icount shift=0). */
#include "fw.h"

const char fw_board[] = "riscv32-virt";

void fw_counter_init(void) {}
uint32_t fw_counter_read(void)
{
	uint32_t v;
	__asm__ volatile("csrr %0, minstret" : "=r"(v));
	return v;
}
uint32_t fw_counter_scale(void) { return 1; }

void fw_trap(void) __attribute__((noreturn, used));
void fw_trap(void)
{
	uint32_t cause, epc, tval;
	__asm__ volatile("csrr %0, mcause" : "=r"(cause));
	__asm__ volatile("csrr %0, mepc" : "=r"(epc));
	__asm__ volatile("csrr %0, mtval" : "=r"(tval));
	fw_puts("fw: FAULT mcause=");
	fw_putx(cause);
	fw_puts(" mepc=");
	fw_putx(epc);
	fw_puts(" mtval=");
	fw_putx(tval);
	fw_puts("\n");
	fw_exit(3);
}
