/* The SPI panel port: ST7789 / ILI9341 command streams over spidev (the GPIO lines
** are in spi_gpiod.c). See include/patchline/spi.h.
**
** Addressing (both datasheets, MADCTL 0x36): the MCU writes pixels at (x, y) in
** the CASET x RASET window; the controller stores them at RAM column / row
**   MV = 0: col = MX ? 239 - x : x,  row = MY ? 319 - y : y
**   MV = 1: col = MX ? 239 - y : y,  row = MY ? 319 - x : x
** so a rotation is a MADCTL value, and the port always writes the frame as the
** viewer sees it, row by row. Invariants while open: tx_ holds txn_ bytes of
** pixel data not yet sent (D/C high); dc_ is the level D/C was set to last.
*/
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <linux/spi/spidev.h>

#include "patchline.h"
#include "patchline/spi.h"

/* Controller commands (both panels). */
enum {
	CMD_SWRESET = 0x01, CMD_SLPOUT = 0x11, CMD_NORON = 0x13, CMD_INVOFF = 0x20, CMD_INVON = 0x21,
	CMD_DISPON = 0x29, CMD_CASET = 0x2A, CMD_RASET = 0x2B, CMD_RAMWR = 0x2C, CMD_MADCTL = 0x36,
	CMD_COLMOD = 0x3A
};
#define MADCTL_MY 0x80u
#define MADCTL_MX 0x40u
#define MADCTL_MV 0x20u
#define MADCTL_BGR 0x08u
#define GRAM_W 240
#define GRAM_H 320

/* An init step: command, parameters, wait afterwards (ms). */
typedef struct step { uint8_t cmd, n, p[15]; uint16_t wait; } step;

/* ST7789: out of sleep, 16-bit colour (COLMOD 0x55: 65K, 16 bits per pixel),
** normal mode; MADCTL and inversion are added by the port. */
static const step st7789_init[] = {
	{ CMD_SLPOUT, 0, { 0 }, 120 },
	{ CMD_COLMOD, 1, { 0x55 }, 10 },
	{ CMD_NORON, 0, { 0 }, 10 },
};

/* ILI9341: power control 1 and 2, VCOM control 1 and 2, frame rate (70 Hz),
** display function control, then out of sleep and 16-bit colour. */
static const step ili9341_init[] = {
	{ 0xC0, 1, { 0x23 }, 0 },
	{ 0xC1, 1, { 0x10 }, 0 },
	{ 0xC5, 2, { 0x3E, 0x28 }, 0 },
	{ 0xC7, 1, { 0x86 }, 0 },
	{ 0xB1, 2, { 0x00, 0x1B }, 0 },
	{ 0xB6, 3, { 0x08, 0x82, 0x27 }, 0 },
	{ CMD_COLMOD, 1, { 0x55 }, 0 },
	{ CMD_SLPOUT, 0, { 0 }, 120 },
	{ CMD_NORON, 0, { 0 }, 10 },
};

#if defined(__GNUC__)
static int fail(pl_spi *s, int err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
#endif
static int fail(pl_spi *s, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(s->msg, sizeof s->msg, fmt, ap);
	va_end(ap);
	return err;
}

const char *pl_spi_panel_name(pl_spi_panel p)
{
	return p == PL_SPI_ST7789 ? "st7789" : p == PL_SPI_ILI9341 ? "ili9341" : NULL;
}

int pl_spi_panel_parse(const char *name, pl_spi_panel *p)
{
	if (strcmp(name, "st7789") == 0) { *p = PL_SPI_ST7789; return 0; }
	if (strcmp(name, "ili9341") == 0) { *p = PL_SPI_ILI9341; return 0; }
	return PL_ERR_ARG;
}

uint8_t pl_spi_madctl(int rotate, int mirror_x, int mirror_y, int bgr)
{
	unsigned m;
	switch (rotate) {
	case 90: m = MADCTL_MX | MADCTL_MV; break;
	case 180: m = MADCTL_MX | MADCTL_MY; break;
	case 270: m = MADCTL_MY | MADCTL_MV; break;
	default: m = 0; break;
	}
	if (mirror_x) m ^= MADCTL_MX;
	if (mirror_y) m ^= MADCTL_MY;
	if (bgr) m |= MADCTL_BGR;
	return (uint8_t)m;
}

void pl_spi_config_default(pl_spi_config *c, pl_spi_panel panel)
{
	memset(c, 0, sizeof *c);
	c->panel = panel;
	c->speed_hz = 32000000u;
	c->gpiochip = "gpiochip0";
	c->dc = c->reset = c->backlight = c->te = -1;
	c->width = GRAM_W;
	c->height = GRAM_H;
	if (panel == PL_SPI_ST7789) {
		c->invert = 1;
	} else {
		c->bgr = 1;
		c->mirror_x = 1;
	}
}

/* ---- spidev transport ---------------------------------------------------------------- */

static int spidev_write(void *ctx, const uint8_t *buf, size_t n)
{
	pl_spi *s = ctx;
	struct spi_ioc_transfer t;
	memset(&t, 0, sizeof t);
	t.tx_buf = (uint64_t)(uintptr_t)buf;
	t.len = (uint32_t)n;
	t.bits_per_word = 8;
	if (ioctl(s->fd_, SPI_IOC_MESSAGE(1), &t) < 0) {
		int e = errno;
		return fail(s, e == ENODEV || e == ESHUTDOWN ? PL_ERR_DEVICE : e == EINTR ? PL_ERR_INTR : PL_ERR_DEVICE,
		            "spi: transfer of %zu bytes: %s", n, strerror(e));
	}
	return 0;
}

static size_t spidev_bufsiz(void)
{
	FILE *f = fopen("/sys/module/spidev/parameters/bufsiz", "r");
	unsigned long v = 0;
	if (f) {
		if (fscanf(f, "%lu", &v) != 1)
			v = 0;
		fclose(f);
	}
	return v >= 64 && v <= PL_SPI_BUF_MAX ? (size_t)v : 4096;
}

static int spidev_open(pl_spi *s, const pl_spi_config *c)
{
	uint8_t mode = c->spi_mode, bits = 8;
	uint32_t speed = c->speed_hz ? c->speed_hz : 32000000u;
	const char *dev = c->spidev;
	if (!dev)
		return fail(s, PL_ERR_ARG, "spi: no spidev device given");
	s->fd_ = open(dev, O_RDWR | O_CLOEXEC);
	if (s->fd_ < 0) {
		int e = errno;
		return fail(s, e == EACCES || e == EPERM ? PL_ERR_PERM : e == ENOENT || e == ENXIO || e == ENODEV ?
		            PL_ERR_NODEV : PL_ERR_DEVICE, "spi: %s: %s", dev, strerror(e));
	}
	if (ioctl(s->fd_, SPI_IOC_WR_MODE, &mode) < 0 || ioctl(s->fd_, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
	    ioctl(s->fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed) < 0) {
		int e = errno;
		close(s->fd_);
		s->fd_ = -1;
		return fail(s, e == ENOTTY ? PL_ERR_UNSUPPORTED : PL_ERR_DEVICE, "spi: %s: setting mode %u, %u Hz: %s",
		            dev, (unsigned)mode, (unsigned)speed, strerror(e));
	}
	s->bus_.write = spidev_write;
	s->bus_.ctx = s;
	s->bus_.max_transfer = spidev_bufsiz();
	return 0;
}

/* ---- command stream -------------------------------------------------------------------- */

static void default_delay(void *ctx, unsigned ms)
{
	struct timespec t;
	(void)ctx;
	t.tv_sec = (time_t)(ms / 1000);
	t.tv_nsec = (long)(ms % 1000) * 1000000L;
	while (nanosleep(&t, &t) != 0 && errno == EINTR)
		;
}

static int set_dc(pl_spi *s, int v)
{
	int err;
	if (s->dc_ == v)
		return 0;
	if ((err = s->gpio_.set(s->gpio_.ctx, PL_SPI_DC, v)) != 0)
		return fail(s, err, "spi: %s", s->own_gpiod_ ? s->gpiod_.msg : "setting D/C failed");
	s->dc_ = v;
	return 0;
}

static int xfer(pl_spi *s, const uint8_t *p, size_t n)
{
	while (n > 0) {
		size_t k = n < s->max_transfer ? n : s->max_transfer;
		int err = s->bus_.write(s->bus_.ctx, p, k);
		if (err)
			return s->msg[0] ? err : fail(s, err, "spi: transfer failed");
		s->transfers++;
		p += k;
		n -= k;
	}
	return 0;
}

static int flush_data(pl_spi *s)
{
	int err;
	if (s->txn_ == 0)
		return 0;
	if ((err = set_dc(s, 1)) != 0 || (err = xfer(s, s->tx_, s->txn_)) != 0)
		return err;
	s->txn_ = 0;
	return 0;
}

static int command(pl_spi *s, uint8_t cmd, const uint8_t *p, size_t n)
{
	int err;
	if ((err = flush_data(s)) != 0 || (err = set_dc(s, 0)) != 0 || (err = xfer(s, &cmd, 1)) != 0)
		return err;
	if (n && ((err = set_dc(s, 1)) != 0 || (err = xfer(s, p, n)) != 0))
		return err;
	return 0;
}

static int window(pl_spi *s, uint16_t x0, uint16_t x1, uint16_t y0, uint16_t y1)
{
	uint8_t p[4];
	int err;
	p[0] = (uint8_t)(x0 >> 8); p[1] = (uint8_t)x0; p[2] = (uint8_t)(x1 >> 8); p[3] = (uint8_t)x1;
	if ((err = command(s, CMD_CASET, p, 4)) != 0)
		return err;
	p[0] = (uint8_t)(y0 >> 8); p[1] = (uint8_t)y0; p[2] = (uint8_t)(y1 >> 8); p[3] = (uint8_t)y1;
	return command(s, CMD_RASET, p, 4);
}

/* ---- open / close ---------------------------------------------------------------------------- */

static int no_gpio_set(void *ctx, int line, int value) { (void)ctx; (void)line; (void)value; return 0; }
static int no_gpio_te(void *ctx, int32_t t) { (void)ctx; (void)t; return 0; }

int pl_spi_open(pl_spi *s, const pl_spi_config *c)
{
	const step *init;
	size_t ninit, i;
	uint8_t m;
	int32_t w, h, ox, oy;
	unsigned mx, my;
	int err;

	memset(s, 0, sizeof *s);
	s->fd_ = -1;
	s->dc_ = -1;
	if (!c)
		return fail(s, PL_ERR_ARG, "spi: no configuration");
	w = c->width > 0 ? c->width : GRAM_W;
	h = c->height > 0 ? c->height : GRAM_H;
	ox = c->x_offset;
	oy = c->y_offset;
	if (c->panel != PL_SPI_ST7789 && c->panel != PL_SPI_ILI9341)
		return fail(s, PL_ERR_ARG, "spi: unknown panel %d", (int)c->panel);
	if (c->rotate != 0 && c->rotate != 90 && c->rotate != 180 && c->rotate != 270)
		return fail(s, PL_ERR_ARG, "spi: rotation %d is not 0, 90, 180 or 270", c->rotate);
	if (ox < 0 || oy < 0 || ox + w > GRAM_W || oy + h > GRAM_H)
		return fail(s, PL_ERR_ARG, "spi: %dx%d at %d,%d does not fit the controller's %dx%d RAM",
		            (int)w, (int)h, (int)ox, (int)oy, GRAM_W, GRAM_H);
	if (!c->gpio && c->dc < 0)
		return fail(s, PL_ERR_ARG, "spi: the D/C line is required (dc=OFFSET)");
	s->panel = c->panel;
	s->format = PL_FMT_RGB565BE;
	s->stop_ = c->stop;
	s->te_timeout_ms_ = c->te >= 0 || c->gpio ? c->te_timeout_ms : 0;
	s->delay_ = c->delay_ms ? c->delay_ms : default_delay;
	s->delay_ctx_ = c->delay_ctx;
	s->gram_w_ = GRAM_W;
	s->gram_h_ = GRAM_H;
	s->open_ = 1;

	if (c->bus) {
		s->bus_ = *c->bus;
		if (!s->bus_.write || s->bus_.max_transfer == 0) {
			err = fail(s, PL_ERR_ARG, "spi: bus without write or max_transfer");
			goto out;
		}
	} else if ((err = spidev_open(s, c)) != 0) {
		goto out;
	}
	s->max_transfer = s->bus_.max_transfer < PL_SPI_BUF_MAX ? s->bus_.max_transfer : PL_SPI_BUF_MAX;
	s->tx_ = malloc(s->max_transfer);
	if (!s->tx_) {
		err = fail(s, PL_ERR_NOMEM, "spi: no memory for a %zu-byte transfer buffer", s->max_transfer);
		goto out;
	}
	if (c->gpio) {
		s->gpio_ = *c->gpio;
		if (!s->gpio_.set) s->gpio_.set = no_gpio_set;
		if (!s->gpio_.wait_te) s->gpio_.wait_te = no_gpio_te;
		s->has_gpio_ = 1;
	} else {
		err = pl_spi_gpiod_open(&s->gpiod_, c->gpiochip, c->dc, c->reset, c->backlight, c->te);
		if (err) {
			fail(s, err, "spi: %s", s->gpiod_.msg);
			goto out;
		}
		s->own_gpiod_ = 1;
		s->has_gpio_ = 1;
		pl_spi_gpiod_ops(&s->gpiod_, &s->gpio_);
	}
	s->lines_[PL_SPI_DC] = c->dc;
	s->lines_[PL_SPI_RESET] = c->reset;
	s->lines_[PL_SPI_BL] = c->backlight;
	s->lines_[PL_SPI_TE] = c->te;

	/* Reset: a low pulse on RESET (>= 10 us; then 120 ms before SLPOUT), or SWRESET. */
	if (c->reset >= 0 || c->gpio) {
		if ((err = s->gpio_.set(s->gpio_.ctx, PL_SPI_RESET, 1)) != 0) goto gpio_out;
		s->delay_(s->delay_ctx_, 5);
		if ((err = s->gpio_.set(s->gpio_.ctx, PL_SPI_RESET, 0)) != 0) goto gpio_out;
		s->delay_(s->delay_ctx_, 20);
		if ((err = s->gpio_.set(s->gpio_.ctx, PL_SPI_RESET, 1)) != 0) goto gpio_out;
		s->delay_(s->delay_ctx_, 150);
	}
	if ((err = command(s, CMD_SWRESET, NULL, 0)) != 0)
		goto out;
	s->delay_(s->delay_ctx_, 150);
	init = c->panel == PL_SPI_ST7789 ? st7789_init : ili9341_init;
	ninit = c->panel == PL_SPI_ST7789 ? sizeof st7789_init / sizeof st7789_init[0]
	                                  : sizeof ili9341_init / sizeof ili9341_init[0];
	for (i = 0; i < ninit; i++) {
		if ((err = command(s, init[i].cmd, init[i].p, init[i].n)) != 0)
			goto out;
		if (init[i].wait)
			s->delay_(s->delay_ctx_, init[i].wait);
	}
	m = pl_spi_madctl(c->rotate, c->mirror_x, c->mirror_y, c->bgr);
	s->madctl = m;
	if ((err = command(s, CMD_MADCTL, &m, 1)) != 0 ||
	    (err = command(s, c->invert ? CMD_INVON : CMD_INVOFF, NULL, 0)) != 0 ||
	    (err = command(s, CMD_DISPON, NULL, 0)) != 0)
		goto out;
	s->delay_(s->delay_ctx_, 20);
	if ((err = s->gpio_.set(s->gpio_.ctx, PL_SPI_BL, 1)) != 0)
		goto gpio_out;

	/* The controller window of the visible area, in MCU coordinates (see top). */
	mx = (m & MADCTL_MX) != 0;
	my = (m & MADCTL_MY) != 0;
	if (m & MADCTL_MV) {
		s->width = h; s->height = w;
		s->y0_ = (uint16_t)(mx ? GRAM_W - ox - w : ox);
		s->x0_ = (uint16_t)(my ? GRAM_H - oy - h : oy);
	} else {
		s->width = w; s->height = h;
		s->x0_ = (uint16_t)(mx ? GRAM_W - ox - w : ox);
		s->y0_ = (uint16_t)(my ? GRAM_H - oy - h : oy);
	}
	s->x1_ = (uint16_t)(s->x0_ + s->width - 1);
	s->y1_ = (uint16_t)(s->y0_ + s->height - 1);
	return 0;
gpio_out:
	fail(s, err, "spi: %s", s->own_gpiod_ ? s->gpiod_.msg : "a GPIO line failed");
out:
	{
		char keep[sizeof s->msg];
		memcpy(keep, s->msg, sizeof keep);
		pl_spi_close(s);
		memcpy(s->msg, keep, sizeof keep);
	}
	return err;
}

int pl_spi_close(pl_spi *s)
{
	if (!s->open_)
		return 0;
	if (s->own_gpiod_)
		pl_spi_gpiod_close(&s->gpiod_);
	s->own_gpiod_ = 0;
	if (s->fd_ >= 0)
		close(s->fd_);
	s->fd_ = -1;
	free(s->tx_);
	s->tx_ = NULL;
	s->open_ = 0;
	return 0;
}

/* ---- the port ------------------------------------------------------------------------------------ */

static int s_frame_begin(void *ctx, const pl_frame_info *fi)
{
	pl_spi *s = ctx;
	int err;
	if (!s->open_)
		return fail(s, PL_ERR_ARG, "spi: the panel is not open");
	if (fi->format != s->format || fi->width <= 0 || fi->height <= 0 || fi->width > s->width ||
	    fi->height > s->height)
		return fail(s, PL_ERR_ARG, "spi: frame %dx%d %s, the panel takes up to %dx%d rgb565be",
		            (int)fi->width, (int)fi->height, pl_format_name(fi->format), (int)s->width, (int)s->height);
	if (s->te_timeout_ms_ > 0) {
		s->te_waits++;
		err = s->gpio_.wait_te(s->gpio_.ctx, s->te_timeout_ms_);
		if (err == PL_ERR_TIMEOUT) {
			/* A missing TE edge costs a torn frame, not the picture. */
			s->te_timeouts++;
			fail(s, 0, "spi: no TE edge within %d ms; frame drawn without it", (int)s->te_timeout_ms_);
		} else if (err) {
			return fail(s, err, "spi: %s", s->own_gpiod_ ? s->gpiod_.msg : "waiting for TE failed");
		}
	}
	s->fw_ = fi->width;
	s->fh_ = fi->height;
	s->next_y_ = 0;
	s->txn_ = 0;
	if ((err = window(s, s->x0_, (uint16_t)(s->x0_ + fi->width - 1), s->y0_,
	                  (uint16_t)(s->y0_ + fi->height - 1))) != 0)
		return err;
	return command(s, CMD_RAMWR, NULL, 0);
}

static int s_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	pl_spi *s = ctx;
	size_t n = (size_t)s->fw_ * 2;
	if (s->stop_ && *s->stop_)
		return fail(s, PL_ERR_INTR, "spi: interrupted");
	if (y != s->next_y_ || y >= s->fh_ || nbytes < n)
		return fail(s, PL_ERR_ARG, "spi: line %d out of order (RAMWR streams rows %d, %d, ...)",
		            (int)y, 0, 1);
	while (n > 0) {
		size_t k = s->max_transfer - s->txn_;
		int err;
		if (k > n)
			k = n;
		memcpy(s->tx_ + s->txn_, px, k);
		s->txn_ += k;
		px += k;
		n -= k;
		if (s->txn_ == s->max_transfer && (err = flush_data(s)) != 0)
			return err;
	}
	s->next_y_++;
	return 0;
}

static int s_frame_end(void *ctx)
{
	pl_spi *s = ctx;
	int err = flush_data(s);
	if (err)
		return err;
	if (s->next_y_ != s->fh_)
		return fail(s, PL_ERR_ARG, "spi: frame ended after %d of %d rows", (int)s->next_y_, (int)s->fh_);
	s->frames++;
	return 0;
}

static const pl_port_ops spi_ops = {
	s_frame_begin, s_line, NULL, NULL, s_frame_end
};

void pl_spi_port(pl_spi *s, pl_port *port)
{
	memset(port, 0, sizeof *port);
	port->ops = &spi_ops;
	port->ctx = s;
	port->format = PL_FMT_RGB565BE;
	port->order = PL_ORDER_RASTER;
	port->line_buffers = 1;
}
