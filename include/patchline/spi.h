/* The SPI panel port: ST7789 and ILI9341 TFT controllers on spidev, with the D/C,
** RESET and backlight lines and the TE (tearing effect) input on GPIO (libgpiod 1.6,
** the v1 API of Debian 12; every GPIO call is in ports/spi/spi_gpiod.c).
**
**   pl_spi s; pl_spi_config c; pl_port port;
**   pl_spi_config_default(&c, PL_SPI_ST7789);
**   c.spidev = "/dev/spidev0.0"; c.gpiochip = "gpiochip0";
**   c.dc = 25; c.reset = 24; c.backlight = 18; c.te = -1;
**   c.width = 240; c.height = 240; c.rotate = 90;
**   if (pl_spi_open(&s, &c) != 0) { fprintf(stderr, "%s\n", s.msg); ... }
**   pl_spi_port(&s, &port);              // rgb565be (MSB first), raster order
**   ... pl_render(..., &port, ...) at s.width x s.height ...
**   pl_spi_close(&s);
**
** The controller is reset (RESET pulsed low, or SWRESET), initialised (SLPOUT,
** COLMOD 16-bit, MADCTL for rotation / mirroring / BGR, inversion, DISPON; the
** ILI9341 also gets its power and VCOM settings), then the backlight is switched
** on. Each frame: (optionally) wait for a TE rising edge, bounded by te_timeout_ms;
** CASET and RASET open the window of the frame (plus the panel's offset in the
** controller's RAM), RAMWR, and the lines stream as data, packed into transfers of
** at most the driver's buffer size (spidev's bufsiz). D/C is low for a command
** byte and high for its parameters and the pixel data.
**
** Seams: `bus` replaces spidev (the VM tests feed a command-level model of the
** controller), `gpio` replaces libgpiod, `delay_ms` replaces sleeping; a NULL
** leaves the real one.
*/
#ifndef PATCHLINE_SPI_H
#define PATCHLINE_SPI_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include "port.h"

typedef enum pl_spi_panel { PL_SPI_ST7789 = 0, PL_SPI_ILI9341 } pl_spi_panel;

/* Lines of the GPIO seam. */
enum { PL_SPI_DC = 0, PL_SPI_RESET, PL_SPI_BL, PL_SPI_TE, PL_SPI_NLINES };

/* The byte transport: one transfer with chip select held, n <= max_transfer. */
typedef struct pl_spi_bus {
	int (*write)(void *ctx, const uint8_t *buf, size_t n);
	void *ctx;
	size_t max_transfer;
} pl_spi_bus;

/* The GPIO lines: set an output (DC, RESET, BL); wait for a rising edge on TE
** (0, or PL_ERR_TIMEOUT after timeout_ms; stale edges are dropped first). */
typedef struct pl_spi_gpio {
	int (*set)(void *ctx, int line, int value);
	int (*wait_te)(void *ctx, int32_t timeout_ms);
	void *ctx;
} pl_spi_gpio;

/* libgpiod v1 lines (ports/spi/spi_gpiod.c); pointers are libgpiod objects. */
typedef struct pl_spi_gpiod {
	void *chip;
	void *line[PL_SPI_NLINES];
	char msg[200];
} pl_spi_gpiod;

/* Opens chip (a name "gpiochip0", a path, a label or a number) and requests the
** lines (offset -1: not connected; dc is required): DC, RESET, BL as outputs
** (RESET and BL start high and low), TE as a rising-edge input. Consumer name
** "patchline". Returns 0 or PL_ERR_NODEV (no chip or line), PL_ERR_PERM,
** PL_ERR_DEVICE (a line is busy: another consumer holds it); nothing held on error. */
int pl_spi_gpiod_open(pl_spi_gpiod *g, const char *chip, int dc, int reset, int bl, int te);
void pl_spi_gpiod_close(pl_spi_gpiod *g);
/* The seam over it. */
void pl_spi_gpiod_ops(pl_spi_gpiod *g, pl_spi_gpio *ops);

typedef struct pl_spi_config {
	pl_spi_panel panel;
	const char *spidev;           /* "/dev/spidevB.C" (unless bus is given) */
	uint32_t speed_hz;            /* default 32000000 */
	uint8_t spi_mode;             /* default 0 */
	const char *gpiochip;         /* default "gpiochip0" (unless gpio is given) */
	int dc, reset, backlight, te; /* line offsets on the chip, -1: not wired */
	int32_t width, height;        /* visible panel, unrotated; default 240 x 320 */
	int32_t x_offset, y_offset;   /* its position in the controller's RAM, unrotated */
	int rotate;                   /* 0, 90, 180, 270 clockwise */
	int mirror_x, mirror_y;       /* module wiring; ILI9341 modules default mirror_x */
	int bgr;                      /* colour order of the glass (ILI9341 default 1) */
	int invert;                   /* INVON (ST7789 IPS modules default 1) */
	int32_t te_timeout_ms;        /* > 0 with te wired: wait for TE before each frame */
	const pl_spi_bus *bus;        /* seams, NULL: spidev / libgpiod / nanosleep */
	const pl_spi_gpio *gpio;
	void (*delay_ms)(void *ctx, unsigned ms);
	void *delay_ctx;
	volatile sig_atomic_t *stop;  /* when set, line() fails with PL_ERR_INTR */
} pl_spi_config;

#define PL_SPI_BUF_MAX 65536

typedef struct pl_spi {
	/* Read-only for the caller after a successful open. */
	int32_t width, height;        /* the image, after rotation */
	pl_format format;             /* rgb565be */
	pl_spi_panel panel;
	uint8_t madctl;
	size_t max_transfer;
	uint32_t frames, transfers, te_waits, te_timeouts;
	char msg[256];
	/* Private. */
	int open_, fd_;
	pl_spi_bus bus_;
	pl_spi_gpio gpio_;
	pl_spi_gpiod gpiod_;
	int own_gpiod_, has_gpio_, lines_[PL_SPI_NLINES];
	void (*delay_)(void *ctx, unsigned ms);
	void *delay_ctx_;
	int32_t te_timeout_ms_, fw_, fh_, next_y_;
	uint16_t x0_, x1_, y0_, y1_;  /* the controller window of a full frame */
	int32_t gram_w_, gram_h_;
	uint8_t *tx_;
	size_t txn_;
	int dc_;                      /* D/C level set last, -1 unknown */
	volatile sig_atomic_t *stop_;
} pl_spi;

/* Defaults for a panel: 240 x 320, rotation 0, 32 MHz mode 0, gpiochip0, lines
** not wired (dc -1: must be set), no TE wait; ST7789 invert 1; ILI9341 bgr 1 and
** mirror_x 1. */
void pl_spi_config_default(pl_spi_config *c, pl_spi_panel panel);

/* Opens spidev and the lines, resets and initialises the controller, switches the
** backlight on. Returns 0 or PL_ERR_NODEV, PL_ERR_PERM, PL_ERR_ARG (bad size,
** offset, rotation, no D/C line), PL_ERR_DEVICE (a transfer failed), PL_ERR_INTR.
** Nothing stays open on error. */
int pl_spi_open(pl_spi *s, const pl_spi_config *c);

/* The port: rgb565be, raster order; a frame up to s->width x s->height, drawn at
** the top left. */
void pl_spi_port(pl_spi *s, pl_port *port);

/* Releases the lines (the picture stays) and closes spidev; safe on a zeroed or
** closed struct. */
int pl_spi_close(pl_spi *s);

/* The MADCTL byte the port uses for a rotation and wiring. */
uint8_t pl_spi_madctl(int rotate, int mirror_x, int mirror_y, int bgr);

/* "st7789" / "ili9341" <-> panel; parse returns 0 or PL_ERR_ARG. */
const char *pl_spi_panel_name(pl_spi_panel p);
int pl_spi_panel_parse(const char *name, pl_spi_panel *p);

#endif
