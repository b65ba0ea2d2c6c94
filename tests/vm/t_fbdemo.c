/* examples/fbdemo on a real frame buffer:
**   fbdemo TAG DEVICE   (TAG names the screendumps)
** With --spin 0 the screen must show exactly the frame the host's plrender writes
** for the same options (QEMU screendump against plrender's picture); frames per
** second are printed; SIGTERM stops it with the console back in text mode; a
** missing device is a clear error. */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <linux/kd.h>
#include "patchline.h"
#include "patchline/fbdev.h"
#include "vmlink.h"
#include "plvm.h"

static int kd_text(void)
{
	int fd = open("/dev/tty0", O_RDWR | O_NOCTTY), m = -1;
	if (fd >= 0) {
		if (ioctl(fd, KDGETMODE, &m) != 0)
			m = -1;
		close(fd);
	}
	return m == KD_TEXT;
}

/* Runs /plvm/fbdemo with args; stops it with SIGTERM after term_ms (0: never).
** Returns its exit status (or -1), stderr text in err. */
static int run_fbdemo(const char *const *args, long term_ms, char *err, size_t n)
{
	const char *argv[40];
	int p[2], st = -1, i = 0;
	size_t got = 0;
	long end;
	pid_t pid;

	argv[i++] = "/plvm/fbdemo";
	while (*args && i < 38)
		argv[i++] = *args++;
	argv[i] = NULL;
	err[0] = '\0';
	if (pipe(p) != 0)
		return -1;
	pid = fork();
	if (pid == 0) {
		dup2(p[1], 2);
		close(p[0]);
		execv(argv[0], (char *const *)(uintptr_t)argv);
		_exit(127);
	}
	close(p[1]);
	fcntl(p[0], F_SETFL, O_NONBLOCK);
	end = term_ms ? vm_ms() + term_ms : 0;
	for (;;) {
		ssize_t k = read(p[0], err + got, n - 1 - got);
		if (k > 0) {
			got += (size_t)k;
			continue;
		}
		if (k == 0)
			break;
		if (end && vm_ms() >= end) {
			kill(pid, SIGTERM);
			end = 0;
		}
		vm_sleep_ms(20);
	}
	err[got] = '\0';
	close(p[0]);
	waitpid(pid, &st, 0);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int plvm_fbdemo(int argc, char **argv)
{
	static char err[8192];
	pl_fbdev fb;
	pl_fbdev_config c;
	char fmt[16], name[64];
	const char *tag;
	int rc;

	if (argc < 3)
		return 2;
	tag = argv[1];
	argv++;
	pl_fbdev_config_default(&c);
	c.device = argv[1];
	c.console = PL_FBDEV_OFF;
	if (!vm_check(pl_fbdev_open(&fb, &c) == 0, "open %s: %s", argv[1], fb.msg))
		return 0;
	snprintf(fmt, sizeof fmt, "%s", pl_format_name(fb.format));
	pl_fbdev_close(&fb);
	{
		const char *a[] = { "--fb", argv[1], "--frames", "1", "--spin", "0", "--size", "400x300", "teapot", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0, "fbdemo teapot 400x300, one frame: status %d", rc);
		snprintf(name, sizeof name, "%s-fbdemo-teapot", tag);
		vm_shot(name, fmt, 400, 300, 0, "plrender:teapot");
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "2", "--spin", "0", "--size", "300x400", "--rotate", "90",
		                    "--order", "interlaced", "--shade", "phong", "--algo", "zbuffer", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0, "fbdemo turned 90, interlaced, phong, zbuffer: status %d", rc);
		snprintf(name, sizeof name, "%s-fbdemo-rot90-interlaced-phong", tag);
		vm_shot(name, fmt, 300, 400, 90,
		        "plrender:teapot+--order+interlaced+--shade+phong+--algo+zbuffer");
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "4", "--spin", "30", "--size", "160x120", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 0 && strstr(err, "fps") != NULL, "fbdemo prints frames per second: %s",
		         strstr(err, "fbdemo: 4 frames") ? strstr(err, "fbdemo: 4 frames") : err);
	}
	{
		const char *a[] = { "--fb", argv[1], "--frames", "0", "--spin", "10", "--size", "200x150", NULL };
		rc = run_fbdemo(a, 1500, err, sizeof err);
		vm_check(rc == 0 && strstr(err, "interrupted") != NULL, "SIGTERM stops fbdemo cleanly (status %d)", rc);
		vm_check(kd_text(), "the console is back in text mode after SIGTERM");
	}
	{
		const char *a[] = { "--fb", "/dev/fb9", "--frames", "1", NULL };
		rc = run_fbdemo(a, 0, err, sizeof err);
		vm_check(rc == 1 && strstr(err, "/dev/fb9"), "a missing frame buffer: status %d, %s", rc, err);
	}
	return 0;
}
