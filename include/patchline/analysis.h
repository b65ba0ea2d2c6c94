/* Surface analysis: colour as engineering information (Coviak 1981, ch. 1).
**
**   pl_analysis an;
**   pl_analysis_default(&an, PL_ANALYSIS_GAUSS);
**   an.unit_log2 = k;              // working = world * 2^k (file port: fs.scale = 2^k)
**   opts.analysis = &an;           // pl_render_opts; opts.aux receives the raw values
**   err = pl_render(&scene, &view, &opts, &port, &arena, &stats);
**
** Every patch pixel is computed from the exact surface at the pixel's (s, t) (the
** methods keep (s, t) per pixel when analysis is on): the derivatives up to order
** 2 (the Q16.16 values pl_patch_eval() gives), the unit normal (Qs x Qt, or
** pl_patch_point_normal()'s limit where that vanishes) turned towards the viewer,
** the first fundamental form E = Qs.Qs, F = Qs.Qt, G = Qt.Qt and the second
** L = n.Qss, M = n.Qst, N = n.Qtt. Within 2^-9 in parameter of an edge collapsed
** to a point the curvature modes take the value 2^-9 out (the Q16 tangent across
** the edge is rounding noise closer in). Polygons keep their ordinary shading
** (their value is PL_ANALYSIS_NONE).
**
** | mode        | raw value (world units)                           | picture              |
** |-------------|---------------------------------------------------|----------------------|
** | gauss       | K = (LN - M^2) / (EG - F^2)            [1/length^2] | diverging map, 0 white |
** | mean        | H = (EN - 2FM + GL) / (2 (EG - F^2))   [1/length]   | diverging              |
** | kmin, kmax  | H -+ sqrt(H^2 - K)                     [1/length]   | diverging              |
** | radius      | 1 / max(|kmin|, |kmax|)                [length]     | sequential             |
** | zebra       | angle of the reflected view ray about the light lines [degrees] | stripes |
** | highlight   | signed distance of the normal line's hit on the light plane
** |             | across the light lines (Beier & Chen), view independent [length] | stripes |
** | isophote    | n . L for the first light                 [1]     | stepped sequential   |
** | draft       | asin(n . pull): 90 = facing the pull, 0 = vertical wall, < 0 = undercut
** |             |                                        [degrees]    | three bands          |
** | continuity  | class of the nearest shared border within the line width: 0 none /
** |             | interior, 1 G2, 2 G1 only, 3 G0 with a kink, 4 gap  | shading + lines      |
** Signs: n faces the viewer, so H, kmin, kmax < 0 where the surface bulges towards
** the viewer (a sphere seen from outside has H = -1/R), > 0 where it is hollow.
** Zebra: light lines at infinity along `lines` (eye space by default: horizontal
** in the picture), stripes of `stripe` degrees in the angle of the reflected view
** vector about them: the stripes jump where the normal jumps (a G0-only border),
** kink where only the curvature jumps (G1), and stay smooth across G2 borders (a
** pure position gap with equal normals does not show; continuity does).
** Highlight: linear lights along `lines`, `stripe` apart, in the plane facing the
** first light at twice the scene's radius from its centre.
**
** Raw values go to the aux callback (pl_aux_line.value) as int64 Q32.32 in world
** units (value * 2^32, saturated to +-(2^63 - 1)), PL_ANALYSIS_NONE where no patch
** was analysed. The formulas are integer arithmetic: the products and quotients
** of the fundamental forms span far more than any fixed Q format (K from 1e-8 to
** 1e6 on one teapot), so they are formed as 30-bit integer mantissas with a
** binary exponent (src/shade/analysis.c); see docs/analysis.md for the accuracy.
**
** Colour: sequential (viridis) and diverging (ColorBrewer RdBu, blue < 0 < red,
** white at 0, symmetric in |value|) maps; range [lo, hi] given, or automatic: the
** pct-th and (100 - pct)-th percentiles of the values at a grid of (s, t) samples
** on every patch, weighted by their projected area in the image (occlusion is not
** known before the first line is emitted; see docs/analysis.md). The legend (a bar
** with tick labels, or colour swatches) is drawn into the bottom rows of the
** picture by the core, line by line, so a device shows it too.
*/
#ifndef PATCHLINE_ANALYSIS_H
#define PATCHLINE_ANALYSIS_H

#include <stdint.h>
#include "geom.h"

typedef enum pl_analysis_mode {
	PL_ANALYSIS_OFF = 0,
	PL_ANALYSIS_GAUSS,
	PL_ANALYSIS_MEAN,
	PL_ANALYSIS_KMIN,
	PL_ANALYSIS_KMAX,
	PL_ANALYSIS_RADIUS,
	PL_ANALYSIS_ZEBRA,
	PL_ANALYSIS_HIGHLIGHT,
	PL_ANALYSIS_ISOPHOTE,
	PL_ANALYSIS_DRAFT,
	PL_ANALYSIS_CONTINUITY,
	PL_ANALYSIS_COUNT
} pl_analysis_mode;

/* The raw value where nothing was analysed (background, polygons). */
#define PL_ANALYSIS_NONE INT64_MIN
/* One world unit (or degree, or 1.0) in the Q32.32 of raw values and ranges. */
#define PL_ANALYSIS_ONE ((int64_t)1 << 32)

/* Parameters. Zero fields take the default named; lengths are world units. */
typedef struct pl_analysis {
	pl_analysis_mode mode;
	int32_t unit_log2;     /* working units per world unit = 2^unit_log2, in [-60, 60] */
	int64_t lo, hi;        /* colour range, Q32.32 in the mode's unit; lo >= hi: automatic
	                          (curvature modes), the mode's natural range (isophote -1..1,
	                          draft -90..90) */
	uint32_t pct;          /* automatic range: percentiles pct, 100 - pct (default 5; <= 40) */
	pl_vec3 lines;         /* zebra, highlight: direction of the light lines, working
	                          space (any length); 0: zebra horizontal in the picture,
	                          highlight the working z axis (made perpendicular to the
	                          light plane's normal) */
	int64_t stripe;        /* zebra: stripe period in degrees (default 15); highlight:
	                          distance between light lines (default: the scene's
	                          bounding radius / 3); Q32.32 */
	uint32_t bands;        /* isophote: bands over the range (default 20, <= 256) */
	pl_vec3 pull;          /* draft: pull direction, working space; 0: up in the picture */
	pl_q16 draft_deg;      /* draft: the bands split at +-draft_deg (default 3; (0, 90)) */
	int64_t g0;            /* continuity: position gap tolerance, Q32.32 world
	                          (default: bounding radius / 4096) */
	pl_q16 g1_deg;         /* continuity: normal jump tolerance, degrees (default 0.5) */
	pl_q16 g2;             /* continuity: tolerance on the jump of the normal curvature
	                          across the border and of the twist term, relative to the
	                          larger curvature (or to 1 / bounding radius), Q16 (default 0.05) */
	int64_t match;         /* continuity: two borders are shared when their end points are
	                          this close, Q32.32 world (default: bounding radius / 64) */
	pl_q16 line_px;        /* continuity: half width of the border lines, pixels (default 1.25) */
	int legend;            /* 1: draw the legend (pl_analysis_default sets it) */
	const struct pl_analysis_impl *impl; /* the implementation, set by
	                          pl_analysis_default(): only programs that call it link
	                          the analysis code (NULL with a mode: PL_ERR_ARG) */
} pl_analysis;

/* Defaults for mode m (every optional field 0, legend 1, unit_log2 0, impl set). */
void pl_analysis_default(pl_analysis *a, pl_analysis_mode m);

/* Checks the parameters; returns 0 or PL_ERR_ARG. pl_render() calls it. */
int pl_analysis_check(const pl_analysis *a);

/* "gauss", "mean", ... ("off" for PL_ANALYSIS_OFF, NULL beyond the last). */
const char *pl_analysis_name(pl_analysis_mode m);
/* The mode called `name`, or -1. */
int pl_analysis_find(const char *name);

#endif
