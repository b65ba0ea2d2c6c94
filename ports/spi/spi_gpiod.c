/* Every GPIO call of the SPI port, on libgpiod 1.6 (the v1 API in Debian 12). A
** libgpiod v2 build replaces this one file (chip / line-request / edge-event
** objects instead of lines); nothing else in the port knows libgpiod. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <gpiod.h>

#include "patchline.h"
#include "patchline/spi.h"

#define CONSUMER "patchline"

static int gpio_err(int e)
{
	switch (e) {
	case ENOENT: case ENODEV: case ENXIO: case EINVAL: return PL_ERR_NODEV;
	case EACCES: case EPERM: return PL_ERR_PERM;
	case EINTR: return PL_ERR_INTR;
	default: return PL_ERR_DEVICE;
	}
}

void pl_spi_gpiod_close(pl_spi_gpiod *g)
{
	unsigned i;
	for (i = 0; i < PL_SPI_NLINES; i++)
		if (g->line[i]) {
			gpiod_line_release(g->line[i]);
			g->line[i] = NULL;
		}
	if (g->chip) {
		gpiod_chip_close(g->chip);
		g->chip = NULL;
	}
}

int pl_spi_gpiod_open(pl_spi_gpiod *g, const char *chipname, int dc, int reset, int bl, int te)
{
	static const char *const names[PL_SPI_NLINES] = { "D/C", "RESET", "backlight", "TE" };
	const int offs[PL_SPI_NLINES] = { dc, reset, bl, te };
	struct gpiod_chip *chip;
	unsigned i;

	memset(g, 0, sizeof *g);
	chip = gpiod_chip_open_lookup(chipname ? chipname : "gpiochip0");
	if (!chip) {
		int e = errno;
		snprintf(g->msg, sizeof g->msg, "gpio: chip %s: %s", chipname ? chipname : "gpiochip0", strerror(e));
		return gpio_err(e == 0 ? ENOENT : e);
	}
	g->chip = chip;
	for (i = 0; i < PL_SPI_NLINES; i++) {
		struct gpiod_line *l;
		int r;
		if (offs[i] < 0)
			continue;
		if ((unsigned)offs[i] >= gpiod_chip_num_lines(chip)) {
			snprintf(g->msg, sizeof g->msg, "gpio: %s line %d: the chip %s has %u lines", names[i], offs[i],
			         gpiod_chip_name(chip), gpiod_chip_num_lines(chip));
			pl_spi_gpiod_close(g);
			return PL_ERR_NODEV;
		}
		l = gpiod_chip_get_line(chip, (unsigned)offs[i]);
		if (!l) {
			int e = errno;
			snprintf(g->msg, sizeof g->msg, "gpio: %s line %d: %s", names[i], offs[i], strerror(e));
			pl_spi_gpiod_close(g);
			return gpio_err(e);
		}
		if (i == PL_SPI_TE)
			r = gpiod_line_request_rising_edge_events(l, CONSUMER);
		else
			r = gpiod_line_request_output(l, CONSUMER, i == PL_SPI_RESET ? 1 : 0);
		if (r != 0) {
			int e = errno;
			snprintf(g->msg, sizeof g->msg, "gpio: %s line %d of %s: %s%s", names[i], offs[i],
			         gpiod_chip_name(chip), strerror(e), e == EBUSY ? " (another program holds it)" : "");
			pl_spi_gpiod_close(g);
			return e == EBUSY ? PL_ERR_DEVICE : gpio_err(e);
		}
		g->line[i] = l;
	}
	return 0;
}

static int gs_set(void *ctx, int line, int value)
{
	pl_spi_gpiod *g = ctx;
	if (line < 0 || line >= PL_SPI_NLINES || !g->line[line])
		return 0;   /* not wired */
	if (gpiod_line_set_value(g->line[line], value) != 0) {
		snprintf(g->msg, sizeof g->msg, "gpio: setting line %u: %s",
		         gpiod_line_offset(g->line[line]), strerror(errno));
		return PL_ERR_DEVICE;
	}
	return 0;
}

static int gs_wait_te(void *ctx, int32_t timeout_ms)
{
	pl_spi_gpiod *g = ctx;
	struct gpiod_line *l = g->line[PL_SPI_TE];
	struct gpiod_line_event ev;
	struct timespec zero = { 0, 0 }, t;
	int r;

	if (!l)
		return 0;
	/* Drop edges that came before this frame: sync on a fresh one. */
	while ((r = gpiod_line_event_wait(l, &zero)) == 1)
		if (gpiod_line_event_read(l, &ev) != 0)
			break;
	t.tv_sec = timeout_ms / 1000;
	t.tv_nsec = (long)(timeout_ms % 1000) * 1000000L;
	r = gpiod_line_event_wait(l, &t);
	if (r == 0) {
		snprintf(g->msg, sizeof g->msg, "gpio: no TE edge within %d ms", (int)timeout_ms);
		return PL_ERR_TIMEOUT;
	}
	if (r < 0 || gpiod_line_event_read(l, &ev) != 0) {
		int e = errno;
		snprintf(g->msg, sizeof g->msg, "gpio: waiting for TE: %s", strerror(e));
		return e == EINTR ? PL_ERR_INTR : PL_ERR_DEVICE;
	}
	return 0;
}

void pl_spi_gpiod_ops(pl_spi_gpiod *g, pl_spi_gpio *ops)
{
	ops->set = gs_set;
	ops->wait_te = gs_wait_te;
	ops->ctx = g;
}
