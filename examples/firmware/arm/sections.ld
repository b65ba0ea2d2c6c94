/* Cortex-M sections, shared by the board scripts (which define MEMORY and
** INCLUDE this). Flash holds the vector table, code, const data (the scene) and
** the initial values of .data; RAM holds .data, .bss (the static arena) and the
** stack region, painted at reset so its peak use can be measured.
** FW_STACK_SIZE may be set with -Wl,--defsym=FW_STACK_SIZE=... */
ENTRY(Reset_Handler)

SECTIONS
{
	.text : {
		KEEP(*(.vectors))
		*(.text .text.*)
		*(.glue_7 .glue_7t)
	} > FLASH

	.rodata : ALIGN(4) {
		*(.rodata .rodata.*)
		. = ALIGN(4);
	} > FLASH

	.ARM.exidx : ALIGN(4) {
		*(.ARM.exidx* .gnu.linkonce.armexidx.*)
	} > FLASH

	.data : ALIGN(4) {
		__data_start = .;
		*(.data .data.*)
		. = ALIGN(4);
		__data_end = .;
	} > RAM AT > FLASH
	__data_load = LOADADDR(.data);

	.bss (NOLOAD) : ALIGN(8) {
		__bss_start = .;
		*(.bss .bss.* COMMON)
		. = ALIGN(8);
		__bss_end = .;
	} > RAM

	.stack (NOLOAD) : ALIGN(8) {
		__stack_bottom = .;
		. += DEFINED(FW_STACK_SIZE) ? FW_STACK_SIZE : 0x4000;
		. = ALIGN(8);
		__stack_top = .;
	} > RAM
}
/* a board with a second RAM (mps2.ld: PSRAM) defines these around its .psram */
PROVIDE(__psram_start = 0);
PROVIDE(__psram_end = 0);
