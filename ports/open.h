/* Opening any device port from one command-line word (plrender --port SPEC):
**
**   fbdev[:DEVICE][,rotate=DEG][,single][,vsync][,hold=S]
**       Linux frame buffer, default /dev/fb0.
**   v4l2:DEVICE[:FIELD][,format=F][,std=pal|ntsc][,output=N][,size=WxH][,hold=S]
**       V4L2 video output; FIELD none|interlaced|interlaced-tb|interlaced-bt|
**       seq-tb|seq-bt|alternate (default none), F yuyv (default), uyvy, rgb565,
**       xrgb8888, xbgr8888, rgb888, bgr888, rgb332, gray8.
**   gud[:VID:PID][,format=F][,nolz4][,size=WxH][,hold=S]
**       USB display (GUD protocol) through libusb; VID:PID in hex, default the IDs
**       the kernel's gud driver binds; F xrgb8888, rgb565, rgb332, mono1, gray8,
**       bgr888 (default: the richest the device offers).
**   spi:PANEL,dev=/dev/spidevB.C,dc=N[,chip=gpiochip0][,reset=N][,bl=N][,te=N]
**       [,size=WxH][,offset=X,Y][,rotate=DEG][,speed=HZ][,mode=M][,bgr=0|1]
**       [,invert=0|1][,mirror=none|x|y|xy][,te-timeout=MS][,hold=S]
**       ST7789 or ILI9341 (PANEL st7789|ili9341) on spidev; dc, reset, bl (backlight)
**       and te are line offsets on the GPIO chip; size is the panel unrotated
**       (default 240x320), offset its place in the controller's RAM.
** hold=S keeps the picture up S seconds before close (a console comes back in
** text mode when an fbdev port closes).
**
**   pl_port_dev d;
**   if (pl_port_open_spec(&d, "fbdev:/dev/fb1,rotate=90", PL_ORDER_RASTER, NULL)) {
**       fprintf(stderr, "%s\n", d.msg); exit(1); }
**   ... render d.width x d.height (or smaller for fbdev, gud, spi) in d.port.format
**       through &d.port ...
**   pl_port_close_spec(&d);
*/
#ifndef PL_PORTS_OPEN_H
#define PL_PORTS_OPEN_H

#include <signal.h>
#include "patchline.h"
#include "patchline/fbdev.h"
#include "patchline/v4l2.h"
#include "patchline/gud.h"
#include "patchline/spi.h"

typedef enum pl_port_kind {
	PL_PORTDEV_NONE = 0, PL_PORTDEV_FBDEV, PL_PORTDEV_V4L2, PL_PORTDEV_GUD, PL_PORTDEV_SPI
} pl_port_kind;

typedef struct pl_port_dev {
	pl_port_kind kind;
	pl_port port;                 /* ready to render into */
	int32_t width, height;        /* the frame size the device takes */
	int exact_size;               /* 1: frames must be exactly that size (v4l2) */
	unsigned hold_s;
	char msg[360];
	union {
		pl_fbdev fb;
		pl_v4l2 v4l2;
		pl_gud gud;
		pl_spi spi;
	} u;
} pl_port_dev;

/* Parses spec and opens the device; order is the emission order asked for where
** the device lets the caller choose (fbdev; the others choose their own). stop
** (may be NULL) is the caller's signal flag: lines fail with PL_ERR_INTR once it
** is set. Returns 0 or PL_ERR_ARG (bad spec: msg says which part) or the device's
** error (msg: the port's message). */
int pl_port_open_spec(pl_port_dev *d, const char *spec, pl_order order, volatile sig_atomic_t *stop);

/* Holds (hold=S), then closes; safe on a zeroed or closed struct. */
int pl_port_close_spec(pl_port_dev *d);

/* The syntax above as --help text (lines of at most 79 characters). */
const char *pl_port_spec_help(void);

#endif
