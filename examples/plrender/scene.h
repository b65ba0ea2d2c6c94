/* What plrender and fbdemo do with the parsed options (scene.c): load the scene,
** set up the camera, the lights, the render options and the surface analysis.
** Errors are printed (plr_error) before -1 or an error code is returned. */
#ifndef PLRENDER_SCENE_H
#define PLRENDER_SCENE_H

#include "plrender.h"

/* Loads the SCENE arguments (the built-in teapot for none or "teapot") and sets
** the default material (--material, --reflect, --ior). Returns 0 or the loader's
** error (printed); fs is freed on error. */
int plr_load_scene(const plr_opts *o, pl_file_scene *fs);

/* The render options, the view and the analysis of the command line, at
** o->width x o->height: method (--algo, else the scene's default), shading,
** dither, dice, aa, band, tol, blend order, curves, shadows, pcf, depth, the
** lights; pl_view_fit() then --eye/--at/--up/--fov; --analysis into *an
** (ro->analysis points at it when a mode is given). Returns 0, or -1 after a
** message (no method of this build draws the scene, a point too far away, a bad
** direction). */
int plr_setup(const plr_opts *o, const pl_file_scene *fs, pl_view *v, pl_render_opts *ro,
              pl_analysis *an);

#endif
