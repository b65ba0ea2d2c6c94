/* plvm-usb: the libusb GUD host (ports/gud) against the gudev test device (which
** the kernel's gud driver has already accepted, see t_gud.c).
**
**   plvm-usb usb gud-host SOCKET
**
** Linked dynamically (libusb-1.0.a needs libudev.a, which Debian lacks). */
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "patchline.h"
#include "patchline/gud.h"
#include "frames.h"
#include "gudctl.h"
#include "vmlink.h"

static const char *sock;

/* Is a frame buffer of the kernel's gud driver there? */
static int kernel_fb_present(void)
{
	DIR *d = opendir("/sys/class/graphics");
	struct dirent *e;
	int found = 0;
	while (d && (e = readdir(d))) {
		char p[300], name[64] = "";
		FILE *f;
		snprintf(p, sizeof p, "/sys/class/graphics/%s/name", e->d_name);
		f = fopen(p, "r");
		if (f) {
			if (fgets(name, sizeof name, f) && strstr(name, "gud"))
				found = 1;
			fclose(f);
		}
	}
	if (d)
		closedir(d);
	return found;
}

static int wait_kernel_fb(int present, int ms)
{
	long end = vm_ms() + ms;
	while (kernel_fb_present() != present && vm_ms() < end)
		vm_sleep_ms(50);
	return kernel_fb_present() == present;
}

static void set(const char *what)
{
	char out[256];
	if (gudctl(sock, out, sizeof out, "SET %s", what) != 0)
		vm_check(0, "gudev SET %s: %s", what, out);
}

/* Opens with cfg, sends spec, checks what the device received. Returns the
** error of the open or the frame. */
static int frame_case(const char *what, const pl_gud_config *c, const char *spec, pl_gud *keep)
{
	pl_gud g;
	pl_port port;
	char msg[256], info[200];
	unsigned long frames;
	int err = pl_gud_open(&g, c);
	if (!vm_check(err == 0, "%s: open: %s", what, err ? g.msg : "ok"))
		return err;
	pl_gud_port(&g, &port);
	err = vm_frame_send(spec, &port, g.width, g.height, msg, sizeof msg);
	vm_check(err == 0, "%s: %dx%d %s frame: %s", what, (int)g.width, (int)g.height, pl_format_name(g.format),
	         err ? g.msg : "sent");
	if (err == 0)
		vm_check(gud_wait_picture(sock, spec, 30000, &frames, info, sizeof info),
		         "%s: the device received the memory render: %s (%u bands, %u LZ4, %llu -> %llu bytes)",
		         what, info, (unsigned)g.bands, (unsigned)g.bands_compressed,
		         (unsigned long long)g.bytes_raw, (unsigned long long)g.bytes_sent);
	if (keep)
		*keep = g;
	pl_gud_close(&g);
	return err;
}

static int gud_host(void)
{
	pl_gud_config c;
	pl_gud g;
	char out[4608];
	int err;

	vm_check(kernel_fb_present(), "the kernel's gud driver is bound before the host opens the device");

	/* First open: the kernel driver is detached, the device described. */
	pl_gud_config_default(&c);
	set("formats=80,40,30,01 lz4=0 maxbuf=0 clearlog=1");
	err = pl_gud_open(&g, &c);
	if (!vm_check(err == 0, "open the first GUD display: %s", err ? g.msg : "ok"))
		return 0;
	vm_check(g.detached, "the kernel driver was detached from the interface");
	vm_check(wait_kernel_fb(0, 30000), "and its frame buffer is gone");
	vm_log("gud: %04x:%04x version %u flags 0x%x compression 0x%x max_buffer %u, %u formats, %u properties, "
	       "%u connectors (status %u), %u modes, %dx%d %s", g.vid, g.pid, g.version, (unsigned)g.flags,
	       g.compression, (unsigned)g.max_buffer_size, g.nformats, g.nproperties, g.nconnectors,
	       g.connector_status, g.nmodes, (int)g.width, (int)g.height, pl_format_name(g.format));
	vm_check(g.width == 320 && g.height == 240 && g.nformats == 4 && g.format == PL_FMT_XRGB8888,
	         "descriptor, formats and preferred mode read (richest format chosen)");
	pl_gud_close(&g);
	gudctl(sock, out, sizeof out, "STATS");
	vm_check(strstr(out, "log=01 40 41 50 51 53") && strstr(out, "61") && strstr(out, " 63") && strstr(out, " 62") &&
	         strstr(out, " 64"), "the host's request sequence: %s", strstr(out, "log=") ? strstr(out, "log=") : out);
	/* Closing gave the interface back to the kernel driver. */
	vm_check(wait_kernel_fb(1, 30000), "after close the kernel's gud driver is attached again");
	return 0;
}

/* The rest, with the kernel driver unloaded (guest.sh), so that its re-probes
** after each close do not race with the checks. */
static int gud_host2(void)
{
	static const struct { pl_format f; const char *codes; } fmts[] = {
		{ PL_FMT_XRGB8888, "80" }, { PL_FMT_RGB565, "40" }, { PL_FMT_RGB332, "30" }, { PL_FMT_MONO1, "01" },
	};
	pl_gud_config c;
	pl_gud g;
	pl_port port;
	char msg[256], out[4608], info[200];
	unsigned long frames;
	unsigned i;
	int err;

	/* Every format, uncompressed. */
	for (i = 0; i < sizeof fmts / sizeof fmts[0]; i++) {
		char what[64], spec[16];
		pl_gud_config_default(&c);
		c.format = fmts[i].f;
		snprintf(what, sizeof what, "%s raw", pl_format_name(fmts[i].f));
		snprintf(spec, sizeof spec, "pattern:%u", i);
		frame_case(what, &c, spec, NULL);
	}
	/* The device offers only one format: it is taken; a format it lacks is refused. */
	set("formats=30");
	pl_gud_config_default(&c);
	frame_case("rgb332 only", &c, "pattern:5", NULL);
	c.format = PL_FMT_RGB565;
	err = pl_gud_open(&g, &c);
	vm_check(err == PL_ERR_UNSUPPORTED && strstr(g.msg, "RGB332"), "a format the device lacks: %s", g.msg);
	if (err == 0)
		pl_gud_close(&g);

	/* LZ4, and bands split by the device's buffer size. */
	set("formats=80,40,30,01 lz4=1 maxbuf=0");
	pl_gud_config_default(&c);
	frame_case("xrgb8888 lz4", &c, "pattern:6", &g);
	vm_check(g.compressing && g.bands_compressed > 0, "LZ4 used (%u of %u bands)", (unsigned)g.bands_compressed,
	         (unsigned)g.bands);
	c.format = PL_FMT_MONO1;
	frame_case("mono1 lz4", &c, "pattern:7", NULL);
	set("maxbuf=20000");
	c.format = PL_FMT_RGB565;
	frame_case("rgb565 lz4 in bands", &c, "pattern:8", &g);
	vm_check(g.bands == 8, "bands of 31 lines (20000 / 640 bytes): %u bands", (unsigned)g.bands);
	set("lz4=0");
	frame_case("rgb565 raw in bands", &c, "pattern:9", &g);

	/* A stall: GET_STATUS tells why. */
	set("maxbuf=0 stall=61:4");
	pl_gud_config_default(&c);
	err = pl_gud_open(&g, &c);
	vm_check(err == PL_ERR_DEVICE && strstr(g.msg, "SET_STATE_CHECK") && strstr(g.msg, "invalid parameter"),
	         "a stalled STATE_CHECK, then GET_STATUS: %s", g.msg);
	if (err == 0)
		pl_gud_close(&g);
	set("stall=60:5");
	err = pl_gud_open(&g, &c);
	if (vm_check(err == 0, "open for the SET_BUFFER stall: %s", err ? g.msg : "ok")) {
		pl_gud_port(&g, &port);
		err = vm_frame_send("pattern:1", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == PL_ERR_DEVICE && strstr(g.msg, "SET_BUFFER") && strstr(g.msg, "status: error"),
		         "a stalled SET_BUFFER: %s", g.msg);
		err = vm_frame_send("pattern:1", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == 0 && gud_wait_picture(sock, "pattern:1", 30000, &frames, info, sizeof info),
		         "and the next frame goes through: %s", err ? g.msg : info);
		pl_gud_close(&g);
	}
	/* A device that stops taking data: the bulk transfer times out. */
	c.timeout_ms = 300;
	err = pl_gud_open(&g, &c);
	if (vm_check(err == 0, "open for the timeout: %s", err ? g.msg : "ok")) {
		pl_gud_port(&g, &port);
		set("hang=1");
		err = vm_frame_send("pattern:2", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == PL_ERR_TIMEOUT, "a device that hangs gives PL_ERR_TIMEOUT: %s", g.msg);
		set("hang=0");
		err = vm_frame_send("pattern:3", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == 0 && gud_wait_picture(sock, "pattern:3", 30000, &frames, info, sizeof info),
		         "and when it takes data again frames go through: %s", err ? g.msg : info);
		pl_gud_close(&g);
	}
	/* The caller's stop flag. */
	{
		static volatile sig_atomic_t stop = 1;
		c.timeout_ms = 3000;
		c.stop = &stop;
		if (pl_gud_open(&g, &c) == 0) {
			pl_gud_port(&g, &port);
			err = vm_frame_send("pattern:3", &port, g.width, g.height, msg, sizeof msg);
			vm_check(err == PL_ERR_INTR, "stop flag: PL_ERR_INTR (%s)", g.msg);
			pl_gud_close(&g);
		}
		c.stop = NULL;
	}
	/* Unplugged in the middle of a frame: a clear error, and the process carries on. */
	set("maxbuf=20000 unplug=30000");
	c.format = PL_FMT_RGB565;
	err = pl_gud_open(&g, &c);
	if (vm_check(err == 0, "open for the unplug: %s", err ? g.msg : "ok")) {
		pl_gud_port(&g, &port);
		err = vm_frame_send("pattern:4", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == PL_ERR_DEVICE && g.bands >= 1 && g.bands < 8,
		         "unplugged after %u of 8 bands: PL_ERR_DEVICE: %s", (unsigned)g.bands, g.msg);
		err = vm_frame_send("pattern:4", &port, g.width, g.height, msg, sizeof msg);
		vm_check(err == PL_ERR_DEVICE && g.gone, "later frames fail the same way: %s", g.msg);
		vm_check(pl_gud_close(&g) == 0, "close after the unplug");
	}
	gudctl(sock, out, sizeof out, "REPLUG");
	vm_sleep_ms(500);
	set("maxbuf=0");
	pl_gud_config_default(&c);
	{
		long end = vm_ms() + 30000;
		/* Until the device has enumerated again (opening may fail on the way). */
		do err = pl_gud_open(&g, &c); while (err != 0 && vm_ms() < end && (vm_sleep_ms(100), 1));
		vm_check(err == 0, "plugged in again, it opens: %s", err ? g.msg : "ok");
		if (err == 0)
			pl_gud_close(&g);
	}
	frame_case("after the replug", &c, "pattern:5", NULL);

	/* No such device. */
	c.vid = 0x1234;
	c.pid = 0x5678;
	err = pl_gud_open(&g, &c);
	vm_check(err == PL_ERR_NODEV, "no such device: %s", g.msg);
	gudctl(sock, out, sizeof out, "STATS");
	vm_log("gudev: %.300s", out);
	return 0;
}

int main(int argc, char **argv)
{
	vm_frames_data_dir("/plvm/data");
	if (argc < 4 || (strcmp(argv[2], "gud-host") != 0 && strcmp(argv[2], "gud-host2") != 0)) {
		fprintf(stderr, "usage: plvm-usb PORT gud-host|gud-host2 SOCKET\n");
		return 2;
	}
	sock = argv[3];
	vm_check_begin(argv[1]);
	if (strcmp(argv[2], "gud-host") == 0)
		gud_host();
	else
		gud_host2();
	return vm_result() ? 1 : 0;
}
