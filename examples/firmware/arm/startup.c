/* Cortex-M3/M4 reset and vector table (mps2-an385, mps2-an386, lm3s6965evb).
**
** The vector table sits in .vectors at the start of flash (address 0, VTOR's reset
** value). Only the core exceptions and the first 32 IRQs are populated; nothing
** enables interrupts. A fault prints the stacked pc/lr and the fault status, then
** leaves QEMU with exit code 3 through semihosting instead of spinning for ever.
*/
#include "fw.h"

extern uint32_t __stack_top[];
void fw_crt_start(void) __attribute__((noreturn));
void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void);
void Default_Handler(void);
void fw_fault_report(const uint32_t *frame, uint32_t exc) __attribute__((noreturn, used));

long fw_sh_call(long op, void *arg)
{
	register long r0 __asm__("r0") = op;
	register void *r1 __asm__("r1") = arg;
	__asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
	return r0;
}

void Reset_Handler(void)
{
	fw_crt_start();
}

/* Picks the stack the faulting code used (EXC_RETURN bit 2) and the exception
** number, and hands them to C. Naked: it must not push anything first. */
__attribute__((naked)) void Fault_Handler(void)
{
	__asm__ volatile(
		"tst lr, #4\n"
		"ite eq\n"
		"mrseq r0, msp\n"
		"mrsne r0, psp\n"
		"mrs r1, ipsr\n"
		"b fw_fault_report\n");
}

void fw_fault_report(const uint32_t *frame, uint32_t exc)
{
	fw_puts("fw: FAULT exc=");
	fw_putu(exc);
	fw_puts(" pc=");
	fw_putx(frame[6]);
	fw_puts(" lr=");
	fw_putx(frame[5]);
	fw_puts(" cfsr=");
	fw_putx(*(volatile uint32_t *)0xE000ED28u);
	fw_puts(" bfar=");
	fw_putx(*(volatile uint32_t *)0xE000ED38u);
	fw_puts("\n");
	fw_exit(3);
}

void Default_Handler(void)
{
	fw_puts("fw: unexpected interrupt\n");
	fw_exit(4);
}

typedef void (*vector)(void);

__attribute__((section(".vectors"), used))
const vector fw_vectors[16 + 32] = {
	(vector)(uintptr_t)__stack_top,
	Reset_Handler,
	Fault_Handler,     /* NMI */
	Fault_Handler,     /* HardFault */
	Fault_Handler,     /* MemManage */
	Fault_Handler,     /* BusFault */
	Fault_Handler,     /* UsageFault */
	0, 0, 0, 0,
	Default_Handler,   /* SVCall */
	Default_Handler,   /* DebugMonitor */
	0,
	Default_Handler,   /* PendSV */
	Default_Handler,   /* SysTick */
#define D4 Default_Handler, Default_Handler, Default_Handler, Default_Handler
	D4, D4, D4, D4, D4, D4, D4, D4   /* IRQ 0..31 */
};
