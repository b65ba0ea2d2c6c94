/* mps2-an385 / mps2-an386 (QEMU): 4 MiB SSRAM at 0 (code, vector table), 4 MiB
** at 0x20000000 (data, stack). The budget checks (64 KiB flash, 20 KiB RAM) are
** made on the measured figures, not by shrinking these regions. */
MEMORY
{
	FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
	RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld
