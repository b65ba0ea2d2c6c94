/* RV32 qemu virt: 128 MiB RAM at 0x80000000, reset jumps to its start. The first
** 4 MiB play the part of flash (code, const data, .data's initial values), the
** rest is RAM, so the layout and the size figures match the Cortex-M images.
** FW_STACK_SIZE may be set with -Wl,--defsym=FW_STACK_SIZE=... */
ENTRY(_start)

MEMORY
{
	FLASH (rx)  : ORIGIN = 0x80000000, LENGTH = 4M
	RAM   (rwx) : ORIGIN = 0x80400000, LENGTH = 124M
}

SECTIONS
{
	.text : {
		KEEP(*(.text.start))
		*(.text .text.*)
	} > FLASH

	.rodata : ALIGN(4) {
		*(.rodata .rodata.* .srodata .srodata.*)
		. = ALIGN(4);
	} > FLASH

	.data : ALIGN(4) {
		__data_start = .;
		*(.data .data.*)
		__global_pointer$ = . + 0x800;
		*(.sdata .sdata.*)
		. = ALIGN(4);
		__data_end = .;
	} > RAM AT > FLASH
	__data_load = LOADADDR(.data);

	.bss (NOLOAD) : ALIGN(8) {
		__bss_start = .;
		*(.sbss .sbss.* .bss .bss.* COMMON)
		. = ALIGN(8);
		__bss_end = .;
	} > RAM

	.stack (NOLOAD) : ALIGN(16) {
		__stack_bottom = .;
		. += DEFINED(FW_STACK_SIZE) ? FW_STACK_SIZE : 0x4000;
		. = ALIGN(16);
		__stack_top = .;
	} > RAM
}
/* one RAM: no second zeroed region (crt.c) */
PROVIDE(__psram_start = 0);
PROVIDE(__psram_end = 0);
