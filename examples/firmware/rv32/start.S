/* RV32 qemu virt reset: -bios none jumps to the ELF entry at 0x80000000 in
** machine mode. Sets gp, sp and mtvec, then the shared C start (crt.c). */
	.section .text.start, "ax"
	.globl _start
_start:
	.option push
	.option norelax
	la gp, __global_pointer$
	.option pop
	la sp, __stack_top
	la t0, fw_trap_entry
	csrw mtvec, t0
	call fw_crt_start
1:	j 1b

/* Trap vector (direct mode: 4-byte aligned). Faults are reported and end the run. */
	.balign 4
fw_trap_entry:
	call fw_trap
2:	j 2b

/* One semihosting call: a0 = operation, a1 = argument; result in a0.
** The three-instruction magic sequence must be uncompressed and must not cross a
** page boundary: the 16-byte alignment keeps it inside one. */
	.section .text.semihost, "ax"
	.globl fw_sh_call
	.balign 16
	.option push
	.option norvc
fw_sh_call:
	slli zero, zero, 0x1f
	ebreak
	srai zero, zero, 7
	ret
	.option pop
