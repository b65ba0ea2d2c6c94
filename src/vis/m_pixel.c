/* The pixel-based method (Coviak 1981, 6.1): the Y scan yields each span's ends
** with their (s, t) (psurf.h); the X scan steps one pixel at a time with eq. 6.1,
**   dy = eps = dy/ds ds + dy/dt dt,   dx = delta = dx/ds ds + dx/dt dt,
** delta = one pixel, eps = 0, iterating with the landing point's errors in x and y
** as delta and eps until it is within 2^-10 pixels of the pixel centre (Newton on
** the screen-homogeneous residuals Xh - x W, Yh - y W, so no division), and
** shades each pixel from the exact surface normal at its own (s, t). This is the
** exact reference of the other methods. */
#include "psurf.h"

static const ps_xmethod pixel_x = { ps_pixels, 0, 0 };

static int pixel_render(pl_frame *fr)
{
	return ps_render(fr, &pixel_x, NULL);
}

const pl_method pl_method_pixel = {
	"pixel", PL_M_MESHES | PL_M_PATCHES | PL_M_STREAMS | PL_M_RESOLVE | PL_M_NORMALS, pixel_render, ps_arena_bytes
};
