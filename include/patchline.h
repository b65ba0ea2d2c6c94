/* patchline: shaded parametric surfaces and polygon scenes for framebuffer
** hardware, in fixed point, streamed scan line by scan line.
**
** Modules (one header each under patchline/): fixed (Q formats), arena (caller
** memory), geom (vectors, matrices, camera, clipping), patch (cubics, Bezier and
** Coons patches), scene (meshes, patch sets, materials), shade (lights, eq. 3.4),
** pixel (formats, dithering), port (where lines go), render (one frame),
** analysis (surface analysis modes).
*/
#ifndef PATCHLINE_H
#define PATCHLINE_H

#define PL_VERSION_MAJOR 0
#define PL_VERSION_MINOR 1
#define PL_VERSION_PATCH 0
#define PL_VERSION "0.1.0"

/* Error codes: every function returns 0 or one of these (negative). */
typedef enum pl_err {
	PL_OK = 0,
	PL_ERR_ARG = -1,          /* invalid argument or option */
	PL_ERR_NOMEM = -2,        /* arena (or caller buffer) too small */
	PL_ERR_RANGE = -3,        /* value outside the fixed-point range */
	PL_ERR_GEOM = -4,         /* degenerate geometry or camera */
	PL_ERR_PARSE = -5,        /* malformed input file */
	PL_ERR_IO = -6,           /* file or device I/O failed */
	PL_ERR_UNSUPPORTED = -7,  /* the device or build cannot do this */
	PL_ERR_NODEV = -8,        /* no such device */
	PL_ERR_PERM = -9,         /* permission denied */
	PL_ERR_TIMEOUT = -10,     /* a device did not answer in time */
	PL_ERR_DEVICE = -11,      /* a device reported an error or went away */
	PL_ERR_INTR = -12         /* interrupted by a signal */
} pl_err;

/* A short English description of an error code ("arena too small" ...). */
const char *pl_err_str(int err);

#include "patchline/config.h"
#include "patchline/fixed.h"
#include "patchline/arena.h"
#include "patchline/geom.h"
#include "patchline/patch.h"
#include "patchline/scene.h"
#include "patchline/shade.h"
#include "patchline/pixel.h"
#include "patchline/port.h"
#include "patchline/render.h"
#include "patchline/analysis.h"

#endif
