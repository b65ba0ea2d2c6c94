/* Host tests of ports/spi against the command-level controller model
** (tests/vm/spimodel.c): the image the model rebuilds from the byte stream must
** equal the memory port's render, turned as asked, for both controllers, every
** rotation, panels smaller than the controller's RAM, small transfer sizes; plus
** the reset pulse, the backlight after DISPON, TE waits and the error paths.
** The same model runs in the VM behind real GPIO lines (tests/vm/t_spi.c). */
#include <stdlib.h>
#include <string.h>
#include "pltest.h"
#include "patchline.h"
#include "patchline/spi.h"
#include "vm/frames.h"
#include "vm/spimodel.h"

typedef struct fake {
	spimodel m;
	int dc, reset, bl;
	int bl_on_before_dispon;
	int te_result, te_calls;
	int fail_after;          /* bus fails at this transfer (-1 never) */
	unsigned transfers;
	char delays[256];        /* "R1:5 R0:20 ..." RESET level during each delay */
	size_t dl;
} fake;

static int f_write(void *ctx, const uint8_t *buf, size_t n)
{
	fake *f = ctx;
	if (f->fail_after >= 0 && (int)f->transfers >= f->fail_after)
		return PL_ERR_DEVICE;
	f->transfers++;
	spimodel_feed(&f->m, f->dc, buf, n);
	return 0;
}

static int f_set(void *ctx, int line, int v)
{
	fake *f = ctx;
	if (line == PL_SPI_DC) f->dc = v;
	if (line == PL_SPI_RESET) {
		if (f->reset == 0 && v == 1)
			spimodel_reset(&f->m);
		f->reset = v;
	}
	if (line == PL_SPI_BL) {
		if (v && !f->m.display_on)
			f->bl_on_before_dispon = 1;
		f->bl = v;
	}
	return 0;
}

static int f_te(void *ctx, int32_t t)
{
	fake *f = ctx;
	(void)t;
	f->te_calls++;
	return f->te_result;
}

static void f_delay(void *ctx, unsigned ms)
{
	fake *f = ctx;
	if (f->dl + 16 < sizeof f->delays)
		f->dl += (size_t)snprintf(f->delays + f->dl, sizeof f->delays - f->dl, "R%d:%u ", f->reset, ms);
}

static void setup(fake *f, pl_spi_config *c, pl_spi_bus *bus, pl_spi_gpio *gp, pl_spi_panel panel, size_t maxt)
{
	memset(f, 0, sizeof *f);
	spimodel_init(&f->m);
	f->reset = 1;
	f->dc = -1;
	f->fail_after = -1;
	pl_spi_config_default(c, panel);
	bus->write = f_write;
	bus->ctx = f;
	bus->max_transfer = maxt;
	gp->set = f_set;
	gp->wait_te = f_te;
	gp->ctx = f;
	c->bus = bus;
	c->gpio = gp;
	c->delay_ms = f_delay;
	c->delay_ctx = f;
}

/* The glass shows the render turned `rot` degrees clockwise? */
static int glass_equals(const fake *f, const pl_spi_config *c, const pl_spi *s, const char *spec)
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
			int gx, gy, wl = s->width, hl = s->height;
			const uint8_t *p = ref + (size_t)y * lb + 2 * (size_t)x;
			uint16_t want = (uint16_t)(p[0] << 8 | p[1]);
			switch (c->rotate) {
			case 90: gx = hl - 1 - y; gy = x; break;
			case 180: gx = wl - 1 - x; gy = hl - 1 - y; break;
			case 270: gx = y; gy = wl - 1 - x; break;
			default: gx = x; gy = y; break;
			}
			if (spimodel_glass(&f->m, c->x_offset, c->y_offset, c->width, c->height, c->mirror_x,
			                   c->mirror_y, gx, gy) != want)
				bad++;
		}
	free(ref);
	if (bad)
		printf("  %d pixels differ\n", (int)bad);
	return bad == 0;
}

static void test_images(void)
{
	static const struct { int32_t w, h, ox, oy; } sizes[] = {
		{ 240, 320, 0, 0 }, { 240, 240, 0, 80 }, { 135, 240, 52, 40 }
	};
	pl_spi_panel panels[2] = { PL_SPI_ST7789, PL_SPI_ILI9341 };
	int rots[4] = { 0, 90, 180, 270 };
	unsigned p, r, z;
	for (p = 0; p < 2; p++)
		for (r = 0; r < 4; r++)
			for (z = 0; z < 3; z++) {
				fake f;
				pl_spi_config c;
				pl_spi_bus bus;
				pl_spi_gpio gp;
				pl_spi s;
				pl_port port;
				char msg[128], spec[16];
				int err;
				setup(&f, &c, &bus, &gp, panels[p], z == 2 ? 64 : 4096);
				c.rotate = rots[r];
				c.width = sizes[z].w; c.height = sizes[z].h;
				c.x_offset = sizes[z].ox; c.y_offset = sizes[z].oy;
				err = pl_spi_open(&s, &c);
				CHECK_MSG(err == 0, "%s rot %d: %s", pl_spi_panel_name(panels[p]), rots[r], s.msg);
				if (err)
					continue;
				CHECK_EQ(s.width, rots[r] % 180 ? sizes[z].h : sizes[z].w);
				pl_spi_port(&s, &port);
				CHECK_EQ(port.format, PL_FMT_RGB565BE);
				snprintf(spec, sizeof spec, "pattern:%u", r + 4 * z);
				err = vm_frame_send(spec, &port, s.width, s.height, msg, sizeof msg);
				CHECK_MSG(err == 0, "frame: %s", s.msg);
				CHECK_MSG(f.m.errors == 0, "%s rot %d %dx%d: model: %s", pl_spi_panel_name(panels[p]), rots[r],
				          (int)sizes[z].w, (int)sizes[z].h, f.m.err);
				CHECK(f.m.display_on && !f.m.sleeping && f.m.colmod == 0x55);
				CHECK_EQ(f.m.madctl, s.madctl);
				CHECK_EQ(f.m.inverted, panels[p] == PL_SPI_ST7789);
				CHECK_EQ(f.m.pixels, (unsigned long)sizes[z].w * (unsigned long)sizes[z].h);
				CHECK_MSG(glass_equals(&f, &c, &s, spec), "%s rot %d %dx%d at %d,%d: the glass shows the render",
				          pl_spi_panel_name(panels[p]), rots[r], (int)sizes[z].w, (int)sizes[z].h,
				          (int)sizes[z].ox, (int)sizes[z].oy);
				if (z == 2)
					CHECK(f.transfers > (unsigned)(135 * 240 * 2 / 64));   /* chunked to bufsiz */
				pl_spi_close(&s);
			}
}

static void test_lines(void)
{
	fake f;
	pl_spi_config c;
	pl_spi_bus bus;
	pl_spi_gpio gp;
	pl_spi s;
	setup(&f, &c, &bus, &gp, PL_SPI_ST7789, 4096);
	CHECK_EQ(pl_spi_open(&s, &c), 0);
	/* RESET high, pulsed low, high again with the wait before SLPOUT. */
	CHECK_MSG(strncmp(f.delays, "R1:5 R0:20 R1:150 ", 18) == 0, "%s", f.delays);
	CHECK_EQ(f.m.resets, 1);
	CHECK_EQ(f.bl, 1);
	CHECK_EQ(f.bl_on_before_dispon, 0);
	CHECK_MSG(strstr(f.m.log, "01 11 3a 13 36 21 29") != NULL, "%s", f.m.log);
	pl_spi_close(&s);

	setup(&f, &c, &bus, &gp, PL_SPI_ILI9341, 4096);
	CHECK_EQ(pl_spi_open(&s, &c), 0);
	CHECK_MSG(strstr(f.m.log, "01 c0 c1 c5 c7 b1 b6 3a 11 13 36 20 29") != NULL, "%s", f.m.log);
	CHECK_EQ(s.madctl, 0x48);   /* MX (module mirrored) | BGR */
	pl_spi_close(&s);
}

static void test_te_and_errors(void)
{
	static volatile sig_atomic_t stop;
	fake f;
	pl_spi_config c;
	pl_spi_bus bus;
	pl_spi_gpio gp;
	pl_spi s;
	pl_port port;
	char msg[128];
	int err;

	/* TE: one wait per frame; a missing edge costs tearing, not the frame. */
	setup(&f, &c, &bus, &gp, PL_SPI_ST7789, 4096);
	c.te = 3;
	c.te_timeout_ms = 50;
	CHECK_EQ(pl_spi_open(&s, &c), 0);
	pl_spi_port(&s, &port);
	CHECK_EQ(vm_frame_send("pattern:1", &port, s.width, s.height, msg, sizeof msg), 0);
	CHECK_EQ(f.te_calls, 1);
	f.te_result = PL_ERR_TIMEOUT;
	CHECK_EQ(vm_frame_send("pattern:2", &port, s.width, s.height, msg, sizeof msg), 0);
	CHECK_EQ(s.te_timeouts, 1);
	CHECK(glass_equals(&f, &c, &s, "pattern:2"));
	/* Lines out of order, a frame too large, the stop flag. */
	err = port.ops->frame_begin(port.ctx, &(pl_frame_info){ s.width, s.height, PL_FMT_RGB565BE, PL_ORDER_RASTER,
	                                                       (size_t)s.width * 2 });
	CHECK_EQ(err, 0);
	{
		uint8_t line[480];
		memset(line, 0, sizeof line);
		CHECK_EQ(port.ops->line(port.ctx, 5, line, sizeof line), PL_ERR_ARG);
	}
	CHECK_EQ(vm_frame_send("pattern:2", &port, s.width + 1, s.height, msg, sizeof msg), PL_ERR_ARG);
	c.stop = &stop;
	pl_spi_close(&s);
	stop = 1;
	CHECK_EQ(pl_spi_open(&s, &c), 0);
	pl_spi_port(&s, &port);
	CHECK_EQ(vm_frame_send("pattern:2", &port, s.width, s.height, msg, sizeof msg), PL_ERR_INTR);
	pl_spi_close(&s);
	CHECK_EQ(pl_spi_close(&s), 0);   /* twice is fine */

	/* The bus fails in the middle of a frame: the error comes back, close is safe. */
	setup(&f, &c, &bus, &gp, PL_SPI_ST7789, 256);
	CHECK_EQ(pl_spi_open(&s, &c), 0);
	f.fail_after = (int)f.transfers + 40;
	pl_spi_port(&s, &port);
	CHECK_EQ(vm_frame_send("pattern:3", &port, s.width, s.height, msg, sizeof msg), PL_ERR_DEVICE);
	CHECK_EQ(pl_spi_close(&s), 0);

	/* Configuration errors. */
	setup(&f, &c, &bus, &gp, PL_SPI_ST7789, 4096);
	c.rotate = 45;
	CHECK_EQ(pl_spi_open(&s, &c), PL_ERR_ARG);
	c.rotate = 0;
	c.y_offset = 100;
	CHECK_EQ(pl_spi_open(&s, &c), PL_ERR_ARG);
	CHECK(strstr(s.msg, "does not fit") != NULL);
	c.y_offset = 0;
	c.gpio = NULL;           /* real GPIO without a D/C line */
	CHECK_EQ(pl_spi_open(&s, &c), PL_ERR_ARG);
	CHECK(strstr(s.msg, "D/C") != NULL);
	c.gpio = &gp;
	c.bus = NULL;
	c.spidev = "/dev/spidev9.9";
	CHECK_EQ(pl_spi_open(&s, &c), PL_ERR_NODEV);
	CHECK(strstr(s.msg, "spidev9.9") != NULL);
	{
		pl_spi_panel p;
		CHECK_EQ(pl_spi_panel_parse("ili9341", &p), 0);
		CHECK_EQ(p, PL_SPI_ILI9341);
		CHECK_EQ(pl_spi_panel_parse("ssd1306", &p), PL_ERR_ARG);
	}
	CHECK_EQ(pl_spi_madctl(90, 0, 0, 0), 0x60);
	CHECK_EQ(pl_spi_madctl(270, 0, 0, 1), 0xA8);
}

int main(void)
{
	RUN(test_images);
	RUN(test_lines);
	RUN(test_te_and_errors);
	return pl_test_report();
}
