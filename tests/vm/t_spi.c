/* GPIO and SPI panel tests in the VM, on gpio-mockup's real GPIO lines:
**   gpio CHIP     the port's libgpiod layer: output levels (read back through
**                 gpio-mockup's debugfs), TE edge events with timeouts, stale
**                 edges, busy lines, release, missing chip / line
**   spi CHIP      the SPI port with real D/C, RESET, backlight and TE lines and the
**                 byte stream going to the controller model (spimodel.c); the
**                 model takes each transfer's D/C level from the real line
**   plrender-spi CHIP SPIDEV   plrender --port spi:... through spidev into the
**                 VM's recording SPI controller (spi-plvm.c), then the model
** Lines: 0 D/C, 1 RESET, 2 backlight, 3 TE. */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <gpiod.h>
#include "patchline.h"
#include "patchline/spi.h"
#include "frames.h"
#include "spimodel.h"
#include "vmlink.h"
#include "plvm.h"

static char dbg[128];   /* /sys/kernel/debug/gpio-mockup/CHIP */

static int level(int line)
{
	char p[160], b[4] = "";
	int fd, v = -1;
	snprintf(p, sizeof p, "%s/%d", dbg, line);
	fd = open(p, O_RDONLY);
	if (fd >= 0) {
		if (read(fd, b, sizeof b - 1) > 0)
			v = b[0] - '0';
		close(fd);
	}
	return v;
}

static void drive(int line, int v)
{
	char p[160];
	int fd;
	snprintf(p, sizeof p, "%s/%d", dbg, line);
	fd = open(p, O_WRONLY);
	if (fd >= 0) {
		if (write(fd, v ? "1" : "0", 1) != 1)
			vm_log("debugfs write %s: %s", p, strerror(errno));
		close(fd);
	}
}

/* A thread that pulses TE (line 3) every period_ms while running. */
static volatile int te_run, te_period = 20;
static volatile unsigned te_edges;
static void *te_main(void *arg)
{
	(void)arg;
	while (te_run) {
		drive(3, 1);
		te_edges++;
		vm_sleep_ms(2);
		drive(3, 0);
		vm_sleep_ms(te_period);
	}
	return NULL;
}

static void *late_edge(void *arg)
{
	vm_sleep_ms(*(int *)arg);
	drive(3, 1);
	return NULL;
}

int plvm_gpio(int argc, char **argv)
{
	pl_spi_gpiod g, g2;
	pl_spi_gpio ops;
	pthread_t th;
	long t0, dt;
	int err, ms = 60;

	if (argc < 2)
		return 2;
	snprintf(dbg, sizeof dbg, "/sys/kernel/debug/gpio-mockup/%s", argv[1]);
	err = pl_spi_gpiod_open(&g, argv[1], 0, 1, 2, 3);
	if (!vm_check(err == 0, "request D/C, RESET, backlight, TE on %s: %s", argv[1], err ? g.msg : "ok"))
		return 0;
	pl_spi_gpiod_ops(&g, &ops);
	vm_check(level(1) == 1 && level(2) == 0, "RESET starts high, backlight low (levels %d, %d)", level(1), level(2));
	ops.set(ops.ctx, PL_SPI_DC, 1);
	vm_check(level(0) == 1, "D/C set high reads 1 at the line");
	ops.set(ops.ctx, PL_SPI_DC, 0);
	vm_check(level(0) == 0, "D/C set low reads 0 at the line");
	ops.set(ops.ctx, PL_SPI_BL, 1);
	ops.set(ops.ctx, PL_SPI_RESET, 0);
	vm_check(level(2) == 1 && level(1) == 0, "backlight on, RESET low");
	ops.set(ops.ctx, PL_SPI_RESET, 1);

	/* A TE edge 60 ms into a wait ends the wait. The upper bounds only say the
	** wait ended: they are far above what a loaded host could add. */
	drive(3, 0);
	pthread_create(&th, NULL, late_edge, &ms);
	t0 = vm_ms();
	err = ops.wait_te(ops.ctx, 20000);
	dt = vm_ms() - t0;
	pthread_join(th, NULL);
	vm_check(err == 0 && dt >= 40 && dt < 19000, "a TE rising edge ends the wait (%d after %ld ms)", err, dt);
	/* No edge: the wait ends at its bound. */
	t0 = vm_ms();
	err = ops.wait_te(ops.ctx, 150);
	dt = vm_ms() - t0;
	vm_check(err == PL_ERR_TIMEOUT && dt >= 140 && dt < 20000, "no edge: PL_ERR_TIMEOUT after %ld ms (%s)", dt, g.msg);
	/* An edge from before the wait does not count. It must be in the line's
	** event queue before the wait starts (a sleep is not enough on a loaded
	** host): poll the line for it, without reading it. */
	drive(3, 0);
	drive(3, 1);
	{
		struct timespec ts = { 20, 0 };
		vm_check(gpiod_line_event_wait((struct gpiod_line *)g.line[PL_SPI_TE], &ts) == 1,
		         "the edge before the wait is queued at the line");
	}
	err = ops.wait_te(ops.ctx, 100);
	vm_check(err == PL_ERR_TIMEOUT, "a stale edge is dropped (%d)", err);
	drive(3, 0);
	/* Busy lines, missing chips and lines. */
	err = pl_spi_gpiod_open(&g2, argv[1], 0, -1, -1, -1);
	vm_check(err == PL_ERR_DEVICE && strstr(g2.msg, "another program"), "a held line is busy: %s", g2.msg);
	pl_spi_gpiod_close(&g);
	err = pl_spi_gpiod_open(&g2, argv[1], 0, 1, 2, 3);
	vm_check(err == 0, "after close the lines are free again: %s", err ? g2.msg : "ok");
	pl_spi_gpiod_close(&g2);
	err = pl_spi_gpiod_open(&g2, "gpiochip9", 0, -1, -1, -1);
	vm_check(err == PL_ERR_NODEV, "no such chip: %s", g2.msg);
	err = pl_spi_gpiod_open(&g2, argv[1], 99, -1, -1, -1);
	vm_check(err == PL_ERR_NODEV && strstr(g2.msg, "lines"), "no such line: %s", g2.msg);
	return 0;
}

/* ---- the SPI port on real lines --------------------------------------------------------- */

typedef struct vbus { spimodel m; int last_reset; char delays[200]; size_t dl; unsigned wrong_dc; } vbus;

static int vb_write(void *ctx, const uint8_t *buf, size_t n)
{
	vbus *b = ctx;
	int dc = level(0);   /* the D/C line as the panel would see it */
	if (dc < 0)
		b->wrong_dc++;
	spimodel_feed(&b->m, dc, buf, n);
	return 0;
}

/* Delays are where the port holds RESET: sample it there, as the panel would. */
static void vb_delay(void *ctx, unsigned ms)
{
	vbus *b = ctx;
	int r = level(1);
	if (b->dl + 12 < sizeof b->delays)
		b->dl += (size_t)snprintf(b->delays + b->dl, sizeof b->delays - b->dl, "R%d:%u ", r, ms);
	if (b->last_reset == 0 && r == 1)
		spimodel_reset(&b->m);
	b->last_reset = r;
	vm_sleep_ms(ms > 20 ? 20 : (long)ms);   /* the model needs no real waits */
}

static int glass_ok(const vbus *b, const pl_spi_config *c, const pl_spi *s, const char *spec)
{
	size_t lb = pl_format_line_bytes(PL_FMT_RGB565BE, s->width);
	uint8_t *ref = calloc((size_t)s->height, lb);
	char msg[128];
	int32_t x, y, bad = 0;
	if (!ref || vm_frame_image(spec, PL_FMT_RGB565BE, s->width, s->height, ref, lb, msg, sizeof msg) != 0) {
		free(ref);
		return 0;
	}
	for (y = 0; y < s->height; y++)
		for (x = 0; x < s->width; x++) {
			int gx, gy;
			const uint8_t *p = ref + (size_t)y * lb + 2 * (size_t)x;
			switch (c->rotate) {
			case 90: gx = s->height - 1 - y; gy = x; break;
			case 180: gx = s->width - 1 - x; gy = s->height - 1 - y; break;
			case 270: gx = y; gy = s->width - 1 - x; break;
			default: gx = x; gy = y; break;
			}
			if (spimodel_glass(&b->m, c->x_offset, c->y_offset, c->width, c->height, c->mirror_x, c->mirror_y,
			                   gx, gy) != (uint16_t)(p[0] << 8 | p[1]))
				bad++;
		}
	free(ref);
	return bad == 0;
}

static void panel_case(const char *chip, pl_spi_panel panel, int rot, int32_t w, int32_t h, int32_t ox, int32_t oy)
{
	static vbus b;
	pl_spi_bus bus;
	pl_spi_config c;
	pl_spi s;
	pl_port port;
	pthread_t th;
	char msg[128], what[96];
	int err, i;

	memset(&b, 0, sizeof b);
	spimodel_init(&b.m);
	b.last_reset = 1;
	snprintf(what, sizeof what, "%s rot %d %dx%d at %d,%d", pl_spi_panel_name(panel), rot, (int)w, (int)h,
	         (int)ox, (int)oy);
	bus.write = vb_write;
	bus.ctx = &b;
	bus.max_transfer = 4096;   /* spidev's default bufsiz */
	pl_spi_config_default(&c, panel);
	c.bus = &bus;
	c.gpiochip = chip;
	c.dc = 0; c.reset = 1; c.backlight = 2; c.te = 3;
	c.te_timeout_ms = 1500;   /* generous: a loaded CI machine may starve the pulse thread */
	c.rotate = rot;
	c.width = w; c.height = h; c.x_offset = ox; c.y_offset = oy;
	c.delay_ms = vb_delay;
	c.delay_ctx = &b;
	err = pl_spi_open(&s, &c);
	if (!vm_check(err == 0, "%s: open with real lines: %s", what, err ? s.msg : "ok"))
		return;
	vm_check(strncmp(b.delays, "R1:5 R0:20 R1:150", 17) == 0 && b.m.resets == 1,
	         "%s: RESET pulsed low at the line (%s)", what, b.delays);
	vm_check(level(2) == 1, "%s: backlight line high after init", what);
	te_run = 1;
	te_edges = 0;
	pthread_create(&th, NULL, te_main, NULL);
	pl_spi_port(&s, &port);
	for (i = 0; i < 2; i++) {
		char spec[16];
		snprintf(spec, sizeof spec, "pattern:%d", rot / 90 + i);
		err = vm_frame_send(spec, &port, s.width, s.height, msg, sizeof msg);
		vm_check(err == 0, "%s: frame %d: %s", what, i, err ? s.msg : "ok");
		vm_check(b.m.errors == 0 && b.wrong_dc == 0, "%s: the controller model saw a valid command stream (%s)",
		         what, b.m.errors ? b.m.err : "no violation");
		vm_check(glass_ok(&b, &c, &s, spec), "%s: the model's picture equals the memory render", what);
	}
	te_run = 0;
	pthread_join(th, NULL);
	vm_check(s.te_waits == 2 && s.te_timeouts == 0, "%s: each frame started on a TE edge (%u waits, %u timeouts, "
	         "%u edges)", what, (unsigned)s.te_waits, (unsigned)s.te_timeouts, (unsigned)te_edges);
	/* TE stops: the frame still goes out after the bound. */
	err = vm_frame_send("pattern:9", &port, s.width, s.height, msg, sizeof msg);
	vm_check(err == 0 && s.te_timeouts == 1 && glass_ok(&b, &c, &s, "pattern:9"),
	         "%s: without TE the frame is drawn after the timeout (%s)", what, s.msg);
	pl_spi_close(&s);
}

int plvm_spi(int argc, char **argv)
{
	pl_spi_config c;
	pl_spi s;
	int err;
	if (argc < 2)
		return 2;
	snprintf(dbg, sizeof dbg, "/sys/kernel/debug/gpio-mockup/%s", argv[1]);
	panel_case(argv[1], PL_SPI_ST7789, 90, 240, 240, 0, 80);
	panel_case(argv[1], PL_SPI_ST7789, 0, 240, 320, 0, 0);
	panel_case(argv[1], PL_SPI_ILI9341, 270, 240, 320, 0, 0);
	panel_case(argv[1], PL_SPI_ILI9341, 180, 240, 320, 0, 0);
	/* The real transport: this VM has no SPI controller, so no spidev node. */
	pl_spi_config_default(&c, PL_SPI_ST7789);
	c.spidev = "/dev/spidev0.0";
	c.gpiochip = argv[1];
	c.dc = 0;
	err = pl_spi_open(&s, &c);
	vm_check(err == PL_ERR_NODEV, "spidev missing: a clear error: %s", s.msg);
	/* A line another program holds: open fails and leaves nothing held. */
	{
		static vbus b;
		pl_spi_gpiod hold, again;
		pl_spi_bus bus;
		memset(&b, 0, sizeof b);
		spimodel_init(&b.m);
		bus.write = vb_write;
		bus.ctx = &b;
		bus.max_transfer = 4096;
		if (pl_spi_gpiod_open(&hold, argv[1], -1, -1, 2, -1) == 0) {
			c.bus = &bus;
			c.reset = 1;
			c.backlight = 2;
			err = pl_spi_open(&s, &c);
			vm_check(err == PL_ERR_DEVICE && strstr(s.msg, "backlight"), "a busy backlight line: %s", s.msg);
			pl_spi_gpiod_close(&hold);
			err = pl_spi_gpiod_open(&again, argv[1], 0, 1, -1, -1);
			vm_check(err == 0, "and D/C and RESET were released by the failed open: %s", err ? again.msg : "ok");
			pl_spi_gpiod_close(&again);
		} else {
			vm_check(0, "holding line 2: %s", hold.msg);
		}
	}
	return 0;
}

/* ---- plrender --port spi through spidev ------------------------------------------------- */

#define SPI_STREAM "/sys/kernel/debug/spi-plvm/stream"

/* Feeds spi-plvm's record stream (dc, le32 length, bytes) to a fresh model.
** Returns the transfers read, -1 if the stream is unreadable or malformed. */
static long feed_stream(spimodel *m, unsigned *unknown_dc)
{
	FILE *f = fopen(SPI_STREAM, "rb");
	static uint8_t buf[1 << 16];
	long n = 0;
	int dc;
	spimodel_init(m);
	*unknown_dc = 0;
	if (!f)
		return -1;
	while ((dc = fgetc(f)) != EOF) {
		uint8_t l[4];
		uint32_t len;
		if (fread(l, 1, 4, f) != 4)
			break;
		len = (uint32_t)l[0] | (uint32_t)l[1] << 8 | (uint32_t)l[2] << 16 | (uint32_t)l[3] << 24;
		if (len > sizeof buf || fread(buf, 1, len, f) != len) {
			n = -1;
			break;
		}
		if (dc > 1)
			(*unknown_dc)++;
		spimodel_feed(m, dc & 1, buf, len);
		n++;
	}
	fclose(f);
	return n;
}

static void spi_cli_case(const char *chip, const char *dev, const char *panel, int rot, int32_t pw, int32_t ph,
                         int32_t ox, int32_t oy, int mirror_x)
{
	static spimodel m;
	static char out[8192];
	char spec[256], what[300];
	unsigned char *ppm;
	unsigned unknown;
	int rc, w = 0, h = 0, fd;
	long nt;

	snprintf(spec, sizeof spec, "spi:%s,dev=%s,chip=%s,dc=0,reset=1,bl=2,size=%dx%d,offset=%d,%d,rotate=%d", panel,
	         dev, chip, (int)pw, (int)ph, (int)ox, (int)oy, rot);
	snprintf(what, sizeof what, "plrender --port %s", spec);
	fd = open(SPI_STREAM, O_WRONLY);   /* empty the record */
	if (!vm_check(fd >= 0 && write(fd, "0", 1) == 1, "%s: spi-plvm's stream emptied", what)) {
		if (fd >= 0)
			close(fd);
		return;
	}
	close(fd);
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--algo", "watkins", "--shade", "gouraud", "--port", spec,
		                    "--format", "rgb565be", "-o", "/tmp/cli-spi.ppm", "--no-progress", NULL };
		unlink("/tmp/cli-spi.ppm");
		rc = vm_run(a, NULL, 0, 180000, out, sizeof out);
		if (!vm_check(rc == 0, "%s: status %d %s", what, rc, out))
			return;
	}
	ppm = vm_ppm_load("/tmp/cli-spi.ppm", &w, &h);
	if (!vm_check(ppm && w == (rot % 180 ? ph : pw) && h == (rot % 180 ? pw : ph),
	              "%s: -o written too, at the panel's size turned (%dx%d)", what, w, h)) {
		free(ppm);
		return;
	}
	nt = feed_stream(&m, &unknown);
	vm_check(nt > 0 && unknown == 0 && m.errors == 0,
	         "%s: spidev passed %ld transfers to the controller, each with the D/C line's level; the model saw a "
	         "valid command stream (%s)", what, nt, m.errors ? m.err : "no violation");
	{
		size_t lb = pl_format_line_bytes(PL_FMT_RGB565BE, w);
		uint8_t *img = calloc((size_t)h, lb);
		int32_t x, y;
		long bad = -1;
		for (y = 0; img && y < h; y++)
			for (x = 0; x < w; x++) {
				int gx, gy;
				uint16_t px;
				switch (rot) {
				case 90: gx = h - 1 - y; gy = x; break;
				case 180: gx = w - 1 - x; gy = h - 1 - y; break;
				case 270: gx = y; gy = w - 1 - x; break;
				default: gx = x; gy = y; break;
				}
				px = spimodel_glass(&m, ox, oy, pw, ph, mirror_x, 0, gx, gy);
				img[(size_t)y * lb + 2 * (size_t)x] = (uint8_t)(px >> 8);
				img[(size_t)y * lb + 2 * (size_t)x + 1] = (uint8_t)px;
			}
		if (img)
			bad = vm_rows_differ(PL_FMT_RGB565BE, img, lb, 0, 1, h, ppm, w);
		vm_check(bad == 0, "%s: the panel model's glass shows plrender's -o picture (%ld of %d rows differ)", what,
		         bad, h);
		free(img);
	}
	free(ppm);
}

/* A port in front of another that runs `cmd` before line `at` is passed on: the
** device disappears in the middle of a frame. */
typedef struct cut_port { const pl_port *inner; int32_t at; const char *cmd; int done; } cut_port;

static int cut_begin(void *ctx, const pl_frame_info *fi)
{
	cut_port *c = ctx;
	return c->inner->ops->frame_begin ? c->inner->ops->frame_begin(c->inner->ctx, fi) : 0;
}

static int cut_line(void *ctx, int32_t y, const uint8_t *px, size_t n)
{
	cut_port *c = ctx;
	if (y == c->at && !c->done) {
		c->done = 1;
		if (system(c->cmd) != 0)
			vm_log("'%s' failed", c->cmd);
	}
	return c->inner->ops->line(c->inner->ctx, y, px, n);
}

static int cut_end(void *ctx)
{
	cut_port *c = ctx;
	return c->inner->ops->frame_end ? c->inner->ops->frame_end(c->inner->ctx) : 0;
}

/* spidev's controller removed (rmmod spi-plvm) in the middle of a frame: the
** frame fails with a clear error, close releases everything (the lines can be
** requested again), the process carries on. Last: the controller stays gone. */
static void spi_gone_case(const char *chip, const char *dev)
{
	static const pl_port_ops ops = { cut_begin, cut_line, NULL, NULL, cut_end };
	pl_spi_config c;
	pl_spi s;
	pl_port inner, port;
	pl_spi_gpiod g;
	cut_port cp;
	char msg[128];
	int err;

	pl_spi_config_default(&c, PL_SPI_ST7789);
	c.spidev = dev;
	c.gpiochip = chip;
	c.dc = 0;
	c.reset = 1;
	c.backlight = 2;
	c.width = 240;
	c.height = 240;
	err = pl_spi_open(&s, &c);
	if (!vm_check(err == 0, "gone: open %s: %s", dev, err ? s.msg : "ok"))
		return;
	pl_spi_port(&s, &inner);
	err = vm_frame_send("pattern:2", &inner, s.width, s.height, msg, sizeof msg);
	vm_check(err == 0, "gone: a frame through spidev: %s", err ? s.msg : "ok");
	cp.inner = &inner;
	cp.at = 100;
	cp.cmd = "rmmod spi_plvm";
	cp.done = 0;
	port = inner;
	port.ops = &ops;
	port.ctx = &cp;
	err = vm_frame_send("pattern:3", &port, s.width, s.height, msg, sizeof msg);
	vm_check(err == PL_ERR_DEVICE && access(dev, F_OK) != 0,
	         "gone: the SPI controller removed at line 100: a clear error (%d): %s", err, s.msg);
	err = pl_spi_close(&s);
	vm_log("gone: close returned %d", err);
	err = pl_spi_gpiod_open(&g, chip, 0, 1, 2, -1);
	vm_check(err == 0, "gone: the lines were released: %s", err ? g.msg : "ok");
	if (err == 0)
		pl_spi_gpiod_close(&g);
}

/*   plrender-spi CHIP SPIDEV
** plrender --port spi:... through the real spidev driver into spi-plvm (the VM's
** recording SPI controller, D/C sampled from gpio-mockup's line 0), the stream fed
** to the controller model; RESET and backlight are real lines too. */
int plvm_plrender_spi(int argc, char **argv)
{
	static char out[4096];
	if (argc < 3)
		return 2;
	snprintf(dbg, sizeof dbg, "/sys/kernel/debug/gpio-mockup/%s", argv[1]);
	spi_cli_case(argv[1], argv[2], "st7789", 90, 240, 240, 0, 80, 0);
	spi_cli_case(argv[1], argv[2], "ili9341", 0, 240, 320, 0, 0, 1);
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--port", "spi:st7789,dev=/dev/spidev0.0", "--no-progress", NULL };
		int rc = vm_run(a, NULL, 0, 60000, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "dc="), "--port spi without dc=: status %d, %s", rc, out);
	}
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--port", "spi:st7789,dev=/dev/spidev7.0,dc=0", "--no-progress",
		                    NULL };
		int rc = vm_run(a, NULL, 0, 60000, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "/dev/spidev7.0"), "--port spi on a missing spidev: status %d, %s", rc, out);
	}
	{
		char spec[160];
		snprintf(spec, sizeof spec, "spi:st7789,dev=%s,chip=%s,dc=0,reset=1", argv[2], argv[1]);
		vm_port_no_permission(spec);
		/* and nothing was left held: the same lines and spidev open again */
		spi_cli_case(argv[1], argv[2], "st7789", 180, 240, 320, 0, 0, 0);
	}
	spi_gone_case(argv[1], argv[2]);
	return 0;
}
