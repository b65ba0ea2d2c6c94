/* RV32 qemu virt: board services and the trap handler.
** minstret counts retired instructions (exact under -icount shift=0). */
#include "fw.h"

const char fw_board[] = "riscv32-virt";

void fw_counter_init(void) {}
uint64_t fw_counter_read(void)
{
	uint32_t hi, lo, hi2;
	do {   /* the usual RV32 read of a 64-bit counter: retry if the high half moved */
		__asm__ volatile("csrr %0, minstreth" : "=r"(hi));
		__asm__ volatile("csrr %0, minstret" : "=r"(lo));
		__asm__ volatile("csrr %0, minstreth" : "=r"(hi2));
	} while (hi != hi2);
	return (uint64_t)hi << 32 | lo;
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
