/* Internal to ports/fbdev (and its host test): the pixel layout rules, free of
** ioctls so they can be tested without a device. */
#ifndef PL_FBDEV_LAYOUT_H
#define PL_FBDEV_LAYOUT_H

#include <stddef.h>
#include <stdint.h>
#include "patchline.h"

/* What fb_var_screeninfo / fb_fix_screeninfo say about the pixels. */
typedef struct pl_fbdev_layout_in {
	uint32_t type, visual;        /* FB_TYPE_*, FB_VISUAL_* */
	uint32_t bpp, grayscale, nonstd;
	uint32_t r_off, r_len, g_off, g_len, b_off, b_len;
} pl_fbdev_layout_in;

typedef struct pl_fbdev_layout {
	pl_format format;
	int invert;                   /* mono01: bits are inverted on the way out */
	int palette;                  /* an RGB332 palette must be loaded */
} pl_fbdev_layout;

/* Derives the core format that matches the layout exactly. Returns 0, or
** PL_ERR_UNSUPPORTED with a one-line reason in msg (what the driver offered). */
int pl_fbdev_layout_derive(const pl_fbdev_layout_in *in, pl_fbdev_layout *out,
                           char *msg, size_t msglen);

/* Maps a logical pixel (x, y) of the turned image to the panel's (px, py):
** rotate is 0/90/180/270 clockwise, xres/yres the panel size. */
static inline void pl_fbdev_rotate_xy(int rotate, uint32_t xres, uint32_t yres,
                                      uint32_t x, uint32_t y, uint32_t *px, uint32_t *py)
{
	switch (rotate) {
	case 90:  *px = xres - 1u - y; *py = x; break;
	case 180: *px = xres - 1u - x; *py = yres - 1u - y; break;
	case 270: *px = y; *py = yres - 1u - x; break;
	default:  *px = x; *py = y; break;
	}
}

/* The 16-bit palette entry of RGB332 index i, channel c (0 = r, 1 = g, 2 = b):
** the same bit replication pl_pixel_unpack_line() uses, widened to 16 bits. */
uint16_t pl_fbdev_rgb332_entry(unsigned i, int c);

#endif
