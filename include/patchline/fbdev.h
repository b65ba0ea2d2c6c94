/* The Linux frame-buffer port (/dev/fbN), for boards and PCs with fbdev.
**
**   pl_fbdev fb; pl_fbdev_config c; pl_port port;
**   pl_fbdev_config_default(&c);
**   c.device = "/dev/fb0"; c.rotate = 90;
**   if (pl_fbdev_open(&fb, &c) != 0) { fprintf(stderr, "%s\n", fb.msg); ... }
**   pl_fbdev_port(&fb, PL_ORDER_RASTER, &port);   // port.format = fb.format
**   pl_view_fit(&view, &scene, fb.width, fb.height);
**   err = pl_render(&scene, &view, &opts, &port, &arena, NULL);
**   pl_fbdev_close(&fb);                          // always; restores the console
**
** What it drives: packed-pixel frame buffers whose layout it derives from the red,
** green and blue offsets and lengths (not from the depth alone):
**   16 bpp  r 11/5 g 5/6 b 0/5 -> rgb565,   r 0/5 g 5/6 b 11/5 -> bgr565
**   24 bpp  r 16 g 8 b 0 -> bgr888 (bytes B,G,R), r 0 g 8 b 16 -> rgb888
**   32 bpp  r 16 g 8 b 0 -> xrgb8888,       r 0 g 8 b 16 -> xbgr8888
**   8 bpp   pseudocolour: an RGB332 palette is loaded (FBIOPUTCMAP) -> rgb332;
**           truecolour r 5/3 g 2/3 b 0/2 -> rgb332; grayscale -> gray8
**   1 bpp   mono10 (1 = white) and mono01 (1 = black, inverted here) -> mono1
** Anything else (planar, non-standard, direct colour, other channel layouts) is
** refused with PL_ERR_UNSUPPORTED and a message naming what the driver offered.
** The stride is the driver's line_length; smem_len is mapped with the page offset
** of smem_start; the image goes to the visible area at (xoffset, yoffset).
**
** Double buffering: with yres_virtual >= 2 * yres (asked for with
** FBIOPUT_VSCREENINFO when the memory allows) and an FBIOPAN_DISPLAY that the
** driver accepts (tried at open), frames are drawn into the hidden page and shown
** by panning. Otherwise (AUTO) one buffer: the frame is drawn where it is seen.
** Some drivers accept a pan and keep showing the first page (DRM's fbdev
** emulation with drm_fbdev_overalloc on bochs); the port cannot see that, so a
** caller who knows can say OFF.
** Vertical sync: FBIO_WAITFORVSYNC before each flip (or at frame end), waited for
** in a helper thread at most vsync_timeout_ms, because the ioctl never returns on
** some drivers; a driver that refuses it or times out has vsync turned off (noted
** in msg) and frames go on.
** Console: while open the text console (tty) is in KD_GRAPHICS so it does not draw
** over the picture; KD_TEXT (or the mode found) comes back on close, at exit(),
** on SIGINT/SIGTERM/SIGHUP/SIGQUIT (handlers installed while open unless
** c.signals is 0) and after errors in open. Rotation (0/90/180/270, clockwise) is
** done in software, per line; the render then has the turned size.
** Frame end calls fsync() so deferred-I/O drivers (DRM fbdev emulation, USB
** displays) flush at once.
*/
#ifndef PATCHLINE_FBDEV_H
#define PATCHLINE_FBDEV_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include "port.h"

typedef enum pl_fbdev_mode {
	PL_FBDEV_AUTO = 0,   /* use it when the device allows, else go without */
	PL_FBDEV_OFF,        /* never */
	PL_FBDEV_ON          /* required: open fails when it cannot be had */
} pl_fbdev_mode;

typedef struct pl_fbdev_config {
	const char *device;           /* NULL: "/dev/fb0" */
	int rotate;                   /* 0, 90, 180 or 270 degrees clockwise */
	pl_fbdev_mode double_buffer;  /* default AUTO */
	pl_fbdev_mode console;        /* KD_GRAPHICS while open; default AUTO */
	const char *tty;              /* NULL: "/dev/tty0" (the foreground console) */
	int vsync;                    /* 1: wait for vertical sync at frame end (default 0) */
	int32_t vsync_timeout_ms;     /* bound of that wait; 0: 100 ms */
	unsigned bpp;                 /* 0: keep; else ask for this depth (restored on close) */
	int clear;                    /* 1 (default): clear the visible pages at open */
	int signals;                  /* 1 (default): restore the console on fatal signals */
	volatile sig_atomic_t *stop;  /* when set non-zero (e.g. by the caller's signal
	                                 handler), line() fails with PL_ERR_INTR */
} pl_fbdev_config;

typedef struct pl_fbdev {
	/* Read-only for the caller after a successful open. */
	int32_t width, height;        /* image size the screen takes (after rotation) */
	pl_format format;
	unsigned bpp;
	uint32_t xres, yres;          /* visible panel size */
	uint32_t xres_virtual, yres_virtual, xoffset, yoffset;
	size_t stride;                /* bytes per frame-buffer row (line_length) */
	int rotate;
	int double_buffered;          /* frames flip by FBIOPAN_DISPLAY */
	int vsync;                    /* vsync waits are on */
	int console;                  /* the console was switched to KD_GRAPHICS */
	uint32_t frames;              /* frames completed */
	char id[17];                  /* the driver's fix.id */
	char msg[256];                /* last error or note ("" when none) */
	/* Private. */
	int open_, fd_, page_, var_changed_, cmap_saved_, pan_changed_;
	uint8_t *map_;                /* mmap of smem_len (+ page offset) */
	size_t map_len_, map_off_, smem_len_;
	int32_t fw_, fh_;             /* size of the frame being drawn */
	int invert_;                  /* mono01: the port inverts mono1 bits */
	volatile sig_atomic_t *stop_;
	int32_t vsync_timeout_ms_;
	void *vs_;                    /* vsync helper thread state */
	uint64_t saved_var_[20];      /* struct fb_var_screeninfo found at open */
	uint16_t saved_cmap_[3][256];
	uint32_t open_yoffset_;
} pl_fbdev;

/* Defaults: /dev/fb0, rotate 0, double buffer AUTO, console AUTO on /dev/tty0,
** no vsync (100 ms bound when on), keep depth, clear, signals on, no stop flag. */
void pl_fbdev_config_default(pl_fbdev_config *c);

/* Opens and maps the device, derives the pixel format, sets up double buffering
** and the console. Returns 0, or PL_ERR_NODEV (no such device), PL_ERR_PERM,
** PL_ERR_UNSUPPORTED (a layout or request it cannot drive), PL_ERR_DEVICE (an
** ioctl or mmap failed), PL_ERR_ARG (bad rotate); fb->msg says what happened.
** On error nothing stays open and the console is as it was. */
int pl_fbdev_open(pl_fbdev *fb, const pl_fbdev_config *c);

/* Fills *port for this frame buffer: format fb->format, emission order `order`.
** A frame may be smaller than fb->width x fb->height (drawn at the top left) but
** not larger (frame_begin fails with PL_ERR_ARG), and must be in fb->format. */
void pl_fbdev_port(pl_fbdev *fb, pl_order order, pl_port *port);

/* Unmaps, restores depth, palette, pan offset and console, closes. Safe on a
** closed or never-opened (zeroed) struct; returns 0 or the first error met. */
int pl_fbdev_close(pl_fbdev *fb);

/* Restores every console this process switched to graphics: async-signal-safe,
** for a caller's own fatal-signal handler. */
void pl_fbdev_console_restore(void);

#endif
