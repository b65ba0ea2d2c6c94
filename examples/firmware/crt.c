/* C run-time start shared by every board: stack painting, .data copy, .bss clear,
** main, exit. The reset code (arm/startup.c, rv32/start.S) sets the stack pointer
** to __stack_top and calls fw_crt_start().
**
** Stack painting: every word of the stack region below the current frame is set
** to FW_STACK_PAINT before main runs; fw_stack_peak() finds the lowest word that
** was overwritten since, so the figure is measured, not guessed. It is an upper
** bound of what main and everything it called used (a word that happened to be
** written with the paint value would hide, which can only under-report by the
** few words at the very bottom of the used part).
*/
#include "fw.h"

#define FW_STACK_PAINT 0xC5A5C5A5u

/* linker-script symbols (all boards use the same names) */
extern uint32_t __data_load[], __data_start[], __data_end[];
extern uint32_t __bss_start[], __bss_end[];
extern uint32_t __stack_bottom[], __stack_top[];
extern uint32_t __psram_start[], __psram_end[];   /* empty unless the board has one */

int main(void);
void fw_crt_start(void) __attribute__((noreturn, used));

void fw_crt_start(void)
{
	volatile uint32_t here = 0;
	uint32_t *p, *limit = (uint32_t *)((uintptr_t)&here - 64u);

	for (p = __stack_bottom; p < limit; p++) *p = FW_STACK_PAINT;
	for (p = __data_start; p < __data_end; p++) *p = __data_load[p - __data_start];
	for (p = __bss_start; p < __bss_end; p++) *p = 0;
	for (p = __psram_start; p < __psram_end; p++) *p = 0;
	fw_exit(main());
}

size_t fw_stack_peak(void)
{
	const uint32_t *p = __stack_bottom;
	while (p < __stack_top && *p == FW_STACK_PAINT) p++;
	return (size_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

size_t fw_stack_size(void)
{
	return (size_t)((uintptr_t)__stack_top - (uintptr_t)__stack_bottom);
}

void fw_mark(uint32_t id)
{
	/* Must not be inlined or merged: the plugin watches its first instruction. */
	__asm__ volatile("" : : "r"(id) : "memory");
}
