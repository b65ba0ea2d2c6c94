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
**
** Quantisation of a channel value v (Q15, values above PL_C_ONE count as 1.0) to
** n bits, M = 2^n - 1 levels above 0:
**   NONE      q = floor((v * M + 16384) / 32768)        round to nearest (half up)
**   ORDERED   q = floor((v * M + 256 + 512 * b) / 32768)  b = Bayer8[y & 7][x & 7]
**             in 0..63: the threshold (b + 1/2) / 64 averages 1/2 over the matrix,
**             so a flat v averages v * M / 32768 over any 8x8 block (within 1/64).
**   DIFFUSE   Floyd-Steinberg, left to right: 7/16 of a pixel's error to its right
**             neighbour, 3/16, 5/16, 1/16 to the pixels below-left, below, below-
**             right in the next emitted line (through `err`, see below).
** The gray formats (mono1, gray4, gray8) quantise the BT.601 luma
** Y = 0.299 R + 0.587 G + 0.114 B (Q15 weights 9798, 19235, 3735, summing to 1.0).
** Formats of 24 and 32 bits per pixel and yuyv/uyvy are never dithered: they
** always round to nearest (8 bits a channel need no dither on these targets, and
** dithering Y, Cb, Cr to 8 bits buys nothing).
**
** YUV (BT.601, limited range), from R, G, B in [0, 1]:
**   Y  = 16  + 219 * (0.299 R + 0.587 G + 0.114 B)
**   Cb = 128 + 224 * (-0.168736 R - 0.331264 G + 0.5 B)
**   Cr = 128 + 224 * (0.5 R - 0.418688 G - 0.081312 B)
** rounded to nearest; Cb and Cr of a pixel pair come from the pair's mean colour.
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

/* Bytes of one packed line of `width` pixels: mono1 (width + 7) / 8, gray4
** (width + 1) / 2, yuyv/uyvy 2 bytes a pixel for an even number of pixels (width
** rounded up), else width * bpp / 8. 0 for width <= 0 or an unknown format. */
size_t pl_format_line_bytes(pl_format f, int32_t width);
/* Bits per pixel (yuyv/uyvy: 16); 0 for an unknown format. */
unsigned pl_format_bpp(pl_format f);
/* "rgb565" etc.; NULL for an unknown format. */
const char *pl_format_name(pl_format f);
/* The format named `name` (exactly as pl_format_name() spells it, case
** sensitive); returns 0, or PL_ERR_ARG for NULL or an unknown name (*f untouched). */
int pl_format_parse(const char *name, pl_format *f);
/* The dither a render uses for format f when asked for `d`, i.e. what
** pl_pixel_pack_line() actually does: DEFAULT -> ORDERED under 24 bits per pixel;
** formats of 24/32 bits and yuyv/uyvy always give NONE (they are never dithered);
** a value outside the enum gives NONE. */
pl_dither pl_dither_resolve(pl_format f, pl_dither d);

/* int16_t entries of error-diffusion state a line of `width` pixels needs.
**
** Layout: err[3 * (x + 1) + c] for x in [-1, width] (one margin entry each side)
** and channel c = 0, 1, 2 (R, G, B; the gray formats use c = 0 for the luma and
** leave c = 1, 2 alone). Entry (x, c) is the error the next emitted line receives
** at pixel x: the sum of 1/16, 5/16, 3/16 of the errors of pixels x-1, x, x+1 of
** the line just packed, in units of 1/32768 of one quantisation step of that
** channel of the format (so |entry| <= 9216). pl_pixel_pack_line() reads entries
** x in [0, width) as this line's incoming error and overwrites every entry,
** margins included, with the error for the next line; margin entries receive the
** error that flows off the edges and are never read (it is dropped, as in
** classic Floyd-Steinberg). Zero the whole array at the start of each field. */
#define PL_DIFFUSE_ERR_LEN(width) (3 * ((size_t)(width) + 2))

/* Packs one line: rgb holds 3 Q15 channels per pixel (0..PL_C_ONE; larger values
** count as PL_C_ONE); y is the line's row (ordered dither; any int32_t). out
** receives exactly pl_format_line_bytes(f, width) bytes. err is
** PL_DIFFUSE_ERR_LEN(width) int16_t of carried error for DIFFUSE (layout above;
** zero it at the start of each field), else unused (may be NULL). d should be
** resolved; DEFAULT is resolved here in the same way, DIFFUSE with err == NULL
** falls back to ORDERED, and a dither a format does not take is ignored (see
** pl_dither_resolve()). width <= 0 writes nothing. */
void pl_pixel_pack_line(pl_format f, pl_dither d, int32_t y, int32_t width,
                        const pl_c15 *rgb, int16_t *err, uint8_t *out);

/* Spans packed straight into the packed line, for a scan-line renderer that
** keeps no colour line. Whether format f with dither d packs each pixel on its
** own (not yuyv / uyvy, not error diffusion), so spans can be packed as they come: */
int pl_pixel_span_ok(pl_format f, pl_dither d);
/* Packs pixels [x0, x0 + n) of row y into `line` (the whole packed row) from
** colour c (Q30 per channel at x0) stepped by dc per pixel: exactly the bytes
** pl_pixel_pack_line() writes for the colour line clamp(c >> 15, 0, PL_C_ONE)
** (a format's neighbouring pixels in the same byte are kept). Needs
** pl_pixel_span_ok(f, d) and x0 >= 0. */
void pl_pixel_pack_span(pl_format f, pl_dither d, int32_t y, int32_t x0, int32_t n,
                        const int64_t c[3], const int32_t dc[3], uint8_t *line);
/* Packs row y of `width` pixels of colour c: the bytes of pl_pixel_pack_line()
** for that colour everywhere (DIFFUSE packs as ORDERED, as there with no err). */
void pl_pixel_fill_line(pl_format f, pl_dither d, int32_t y, int32_t width, const pl_c15 c[3],
                        uint8_t *out);

/* Unpacks a packed line (pl_format_line_bytes(f, width) bytes) back to bytes
** R, G, B per pixel (3 * width bytes). Channels of fewer than 8 bits expand by
** bit replication: 1-bit 0/255, 2-bit v * 85, 3-bit (v << 5) | (v << 2) | (v >> 1),
** 4-bit v * 17, 5-bit (v << 3) | (v >> 2), 6-bit (v << 2) | (v >> 4); the gray
** formats give R = G = B. YUV goes back by the BT.601 inverse (limited range),
** rounded and clamped to 0..255:
**   R = 1.164384 (Y - 16) + 1.596027 (Cr - 128)
**   G = 1.164384 (Y - 16) - 0.391762 (Cb - 128) - 0.812968 (Cr - 128)
**   B = 1.164384 (Y - 16) + 2.017232 (Cb - 128)
** An unknown format or width <= 0 writes nothing. */
void pl_pixel_unpack_line(pl_format f, int32_t width, const uint8_t *in, uint8_t *rgb888);

#endif
