/* plvm: the test program that runs inside the VM (statically linked).
**
**   plvm begin PORT            start counting checks for PORT
**   plvm fbdev-screen TAG DEV [FORMAT]
**   plvm fbdev-vfb DEV
**   ...
** Each run of plvm is one port's worth of checks ending in a RESULT line, unless
** it is given "--part" (the checks then add to a RESULT sent by "plvm result"). */
#include <stdio.h>
#include <string.h>
#include "vmlink.h"
#include "frames.h"
#include "plvm.h"

static const struct { const char *name; int (*fn)(int, char **); } cmds[] = {
	{ "fbdev-screen", plvm_fbdev_screen },
	{ "fbdev-vfb", plvm_fbdev_vfb },
	{ "v4l2", plvm_v4l2 },
	{ "gud-kernel", plvm_gud_kernel },
	{ "gpio", plvm_gpio },
	{ "spi", plvm_spi },
	{ "fbdemo", plvm_fbdemo },
	{ "plrender-fbdev", plvm_plrender_fbdev },
	{ "plrender-gud", plvm_plrender_gud },
	{ "plrender-spi", plvm_plrender_spi },
};

int main(int argc, char **argv)
{
	unsigned i;
	vm_frames_data_dir("/plvm/data");
	if (argc >= 2 && strcmp(argv[1], "say") == 0) {
		for (i = 2; i < (unsigned)argc; i++)
			vm_say("%s", argv[i]);
		return 0;
	}
	for (i = 0; argc >= 3 && i < sizeof cmds / sizeof cmds[0]; i++)
		if (strcmp(argv[2], cmds[i].name) == 0) {
			/* plvm PORT CMD ARGS: checks counted under PORT. */
			vm_check_begin(argv[1]);
			cmds[i].fn(argc - 2, argv + 2);
			return vm_result() ? 1 : 0;
		}
	fprintf(stderr, "usage: plvm PORT COMMAND ARGS | plvm say LINE...\ncommands:");
	for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
		fprintf(stderr, " %s", cmds[i].name);
	fprintf(stderr, "\n");
	return 2;
}
