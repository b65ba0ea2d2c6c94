/* mps2-an385 / mps2-an386 (QEMU): 4 MiB SSRAM at 0 (code, vector table), 4 MiB
** at 0x20000000 (data, stack), 16 MiB PSRAM at 0x21000000. The budget checks (64
** KiB flash, 20 KiB RAM) are made on the measured figures, not by shrinking these
** regions. An image built with -DFW_ARENA_PSRAM keeps its arena in PSRAM (.psram,
** zeroed by crt.c): the frame-buffer methods at 320x240 need more than 4 MiB. */
MEMORY
{
	FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
	RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
	PSRAM (rwx) : ORIGIN = 0x21000000, LENGTH = 16M
}
INCLUDE sections.ld

SECTIONS
{
	.psram (NOLOAD) : ALIGN(8) {
		__psram_start = .;
		*(.psram .psram.*)
		. = ALIGN(8);
		__psram_end = .;
	} > PSRAM
}
