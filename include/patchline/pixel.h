/* Pixel formats and dithering: the last stage of the pipeline, all in the core.
**
** | name      | bits | layout of one line                                              |
** |-----------|------|-----------------------------------------------------------------|
** | mono1     | 1    | 8 pixels a byte, MSB = leftmost, 1 = white                       |
** | gray4     | 4    | 2 pixels a byte, high nibble = left pixel                        |
** | gray8     | 8    | 1 byte a pixel (BT.601 luma, full range)                         |
** | rgb332    | 8    | R in bits 7-5, G 4-2, B 1-0                                      |
** | rgb565    | 16   | little-endian word R 15-11, G 10-5, B 4-0 (DRM RGB565)           |
** | bgr565    | 16   | little-endian word B 15-11, G 10-5, R 4-0 (DRM BGR565)           |
** | rgb565be  | 16   | rgb565 word, most significant byte first (SPI panels)            |
** | rgb888    | 24   | bytes R, G, B (PPM, V4L2 RGB24)                                  |
** | bgr888    | 24   | bytes B, G, R (DRM RGB888, fbdev 24 bpp)                         |
** | xrgb8888  | 32   | little-endian word X 31-24, R 23-16, G 15-8, B 7-0 (DRM XRGB8888)|
** | xbgr8888  | 32   | little-endian word X 31-24, B 23-16, G 15-8, R 7-0 (DRM XBGR8888)|
** | yuyv      | 16   | Y0 U Y1 V per pixel pair, BT.601 limited range (V4L2 YUYV)       |
** | uyvy      | 16   | U Y0 V Y1 per pixel pair, BT.601 limited range (V4L2 UYVY)       |
** X bytes are written as 0xFF. An odd width in yuyv/uyvy repeats the last pixel's
** chroma; in mono1/gray4 the unused low bits of the last byte are 0.
**
** Dithering (formats under 24 bits per pixel): ordered (8x8 Bayer on the pixel's
** absolute (x, y), so every emission order gives the same bytes) or error
** diffusion (Floyd-Steinberg, one line of error that flows along the emission
** order: to the next line of the same field when interlaced).
*/
#ifndef PATCHLINE_PIXEL_H
#define PATCHLINE_PIXEL_H

#include <stddef.h>
#include <stdint.h>
#include "shade.h"

typedef enum pl_format {
	PL_FMT_MONO1, PL_FMT_GRAY4, PL_FMT_GRAY8, PL_FMT_RGB332,
	PL_FMT_RGB565, PL_FMT_BGR565, PL_FMT_RGB565BE,
	PL_FMT_RGB888, PL_FMT_BGR888, PL_FMT_XRGB8888, PL_FMT_XBGR8888,
	PL_FMT_YUYV, PL_FMT_UYVY,
	PL_FMT_COUNT
} pl_format;

typedef enum pl_dither {
	PL_DITHER_DEFAULT = 0,  /* ordered below 24 bits per pixel, none otherwise */
	PL_DITHER_NONE,         /* round to nearest */
	PL_DITHER_ORDERED,
	PL_DITHER_DIFFUSE
} pl_dither;

/* Bytes of one packed line of `width` pixels. */
size_t pl_format_line_bytes(pl_format f, int32_t width);
/* Bits per pixel (yuyv/uyvy: 16). */
unsigned pl_format_bpp(pl_format f);
/* "rgb565" etc.; NULL for an unknown format. */
const char *pl_format_name(pl_format f);
/* The format named `name`; returns 0 or PL_ERR_ARG. */
int pl_format_parse(const char *name, pl_format *f);
/* The dither a render uses for format f when asked for `d` (resolves DEFAULT). */
pl_dither pl_dither_resolve(pl_format f, pl_dither d);

/* int16_t entries of error-diffusion state a line of `width` pixels needs. */
#define PL_DIFFUSE_ERR_LEN(width) (3 * ((size_t)(width) + 2))

/* Packs one line: rgb holds 3 Q15 channels per pixel (0..PL_C_ONE); y is the
** line's row (ordered dither). err is PL_DIFFUSE_ERR_LEN(width) int16_t of
** carried error for DIFFUSE (zero it at the start of each field), else unused
** (may be NULL). d must be resolved (not DEFAULT). */
void pl_pixel_pack_line(pl_format f, pl_dither d, int32_t y, int32_t width,
                        const pl_c15 *rgb, int16_t *err, uint8_t *out);

/* Unpacks a packed line back to bytes R, G, B per pixel; channels of fewer than
** 8 bits expand by bit replication (5-bit v -> v * 8 + v / 4), YUV by BT.601. */
void pl_pixel_unpack_line(pl_format f, int32_t width, const uint8_t *in, uint8_t *rgb888);

#endif
