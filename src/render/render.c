/* pl_render(): sets up one frame (camera, lights, pipeline) and runs a method. */
#include "../core.h"

const char *pl_err_str(int err)
{
	switch (err) {
	case PL_OK: return "ok";
	case PL_ERR_ARG: return "invalid argument";
	case PL_ERR_NOMEM: return "arena too small";
	case PL_ERR_RANGE: return "value outside the fixed-point range";
	case PL_ERR_GEOM: return "degenerate geometry or camera";
	case PL_ERR_PARSE: return "malformed input";
	case PL_ERR_IO: return "input/output error";
	case PL_ERR_UNSUPPORTED: return "not supported";
	case PL_ERR_NODEV: return "no such device";
	case PL_ERR_PERM: return "permission denied";
	case PL_ERR_TIMEOUT: return "timed out";
	case PL_ERR_DEVICE: return "device error";
	case PL_ERR_INTR: return "interrupted";
	default: return "unknown error";
	}
}

void pl_render_opts_default(pl_render_opts *o)
{
	memset(o, 0, sizeof *o);
	pl_lighting_default(&o->lighting, pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16(2)));
	o->dice = 8;
	o->crease_cos = PL_Q30_ONE / 2;   /* 60 degrees */
	o->aa = 1;
}

/* Centre and radius of the sphere around the scene's bounding box. */
static void bounding_sphere(const pl_scene *s, pl_vec3 *c, pl_q16 *r)
{
	pl_vec3 d;
	uint64_t l2;
	c->x = (pl_q16)(((int64_t)s->lo.x + s->hi.x) / 2);
	c->y = (pl_q16)(((int64_t)s->lo.y + s->hi.y) / 2);
	c->z = (pl_q16)(((int64_t)s->lo.z + s->hi.z) / 2);
	d = pl_vec3_sub(s->hi, *c);
	l2 = (uint64_t)pl_vec3_dot64(d, d);
	*r = (pl_q16)pl_isqrt64(l2);
	if (*r < PL_Q16_ONE / 256)
		*r = PL_Q16_ONE / 256;
}

void pl_view_fit(pl_view *v, const pl_scene *s, int32_t width, int32_t height)
{
	pl_vec3 c;
	pl_q16 r, dist;
	pl_nvec3 dir;
	pl_q30 sy, cy, sn;
	int64_t ty, tx, sx;
	bounding_sphere(s, &c, &r);
	memset(v, 0, sizeof *v);
	v->fovy_deg = PL_Q16(35);
	v->width = width;
	v->height = height;
	v->up = pl_vec3_make(0, 0, PL_Q16_ONE);
	v->at = c;
	pl_vec3_unit(pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16_ONE + PL_Q16_ONE / 5), &dir);
	/* the sphere fits when dist * sin(half angle) = r for the narrower of the
	** vertical and horizontal fields of view */
	pl_sincos_deg(v->fovy_deg / 2, &sy, &cy);
	sn = sy;
	if (width < height && height > 0) {
		ty = ((int64_t)sy << 30) / cy;                     /* tan, Q30 */
		tx = ty * width / height;
		/* sin = tan / sqrt(1 + tan^2) */
		sx = (tx << 30) / (int64_t)pl_isqrt64((uint64_t)((1LL << 60) + tx * tx));
		sn = (pl_q30)sx;
	}
	dist = pl_sat32(((int64_t)r << 30) / (sn > 0 ? sn : 1), 0);
	v->eye = pl_vec3_add(c, pl_vec3_make(pl_mul_q30(dist, dir.x), pl_mul_q30(dist, dir.y),
	                                     pl_mul_q30(dist, dir.z)));
}

/* near/far from the bounding sphere when the view leaves them 0 */
static void auto_clip(const pl_scene *s, const pl_view *v, pl_q16 *n, pl_q16 *f)
{
	pl_vec3 c, d;
	pl_q16 r, dist;
	int64_t fa, ne;
	bounding_sphere(s, &c, &r);
	d = pl_vec3_sub(v->eye, c);
	dist = (pl_q16)pl_isqrt64((uint64_t)pl_vec3_dot64(d, d));
	fa = (int64_t)dist + r + r / 32 + PL_Q16_ONE / 64;
	ne = (int64_t)dist - r - r / 32;
	if (ne < fa / 4096)
		ne = fa / 4096;
	if (ne < 1)
		ne = 1;
	*n = pl_sat32(ne, 0);
	*f = pl_sat32(fa, 0);
}

static int frame_setup(pl_frame *fr, const pl_view *view)
{
	const pl_render_opts *o = fr->opts;
	pl_q16 zn = view->znear, zf = view->zfar;
	int err;
	if (!zn && !zf)
		auto_clip(fr->scene, view, &zn, &zf);
	err = pl_camera_init(&fr->cam, view->eye, view->at, view->up, view->fovy_deg,
	                     view->width, view->height, zn, zf);
	if (err)
		return err;
	if (o->lighting.n == 0) {
		pl_lighting l;
		pl_lighting_default(&l, pl_vec3_make(PL_Q16(1), PL_Q16(-2), PL_Q16(2)));
		l.ambient = o->lighting.ambient ? o->lighting.ambient : l.ambient;
		err = pl_shader_init(&fr->shader, &l, &fr->cam);
	} else {
		err = pl_shader_init(&fr->shader, &o->lighting, &fr->cam);
	}
	if (err)
		return err;
	fr->shade_mesh = o->shading == PL_SHADE_DEFAULT ? PL_SHADE_GOURAUD :
	                 o->shading == PL_SHADE_EXACT ? PL_SHADE_PHONG : o->shading;
	fr->shade_patch = o->shading == PL_SHADE_DEFAULT ? PL_SHADE_EXACT : o->shading;
	if (o->shadows && !(fr->method->flags & PL_M_SHADES)) {
		/* a shadow edge crosses faces: colours made at vertices cannot show it */
		if (fr->shade_mesh == PL_SHADE_FLAT || fr->shade_mesh == PL_SHADE_GOURAUD)
			fr->shade_mesh = PL_SHADE_PHONG;
		if (fr->shade_patch == PL_SHADE_FLAT || fr->shade_patch == PL_SHADE_GOURAUD)
			fr->shade_patch = PL_SHADE_PHONG;
	}
	fr->dither = pl_dither_resolve(fr->port->format, o->dither);
	fr->width = view->width;
	fr->height = view->height;
	fr->keep_st = o->need_st;
	if (o->analysis && o->analysis->mode != PL_ANALYSIS_OFF) {
		fr->keep_st = 1;
		fr->shade_patch = PL_SHADE_EXACT;   /* analysis wants (s, t) at every pixel */
	}
	return 0;
}

static int check_args(const pl_scene *scene, const pl_view *view, const pl_render_opts *o,
                      const pl_port *port)
{
	unsigned k;
	int err;
	if (!scene || !view || !o || !port || !port->ops || !port->ops->line || !o->method)
		return PL_ERR_ARG;
	if ((unsigned)port->format >= PL_FMT_COUNT || (unsigned)port->order > PL_ORDER_INTERLACED_BOTTOM ||
	    port->line_buffers > 2)
		return PL_ERR_ARG;
	/* left out of this build (config.h) */
	if (!((PL_WITH_FORMATS >> port->format) & 1u) || (!PL_WITH_DIFFUSION && o->dither == PL_DITHER_DIFFUSE))
		return PL_ERR_UNSUPPORTED;
	if (view->width < 1 || view->height < 1 || view->width > PL_MAX_WIDTH ||
	    view->height > PL_MAX_HEIGHT)
		return PL_ERR_ARG;
	if ((unsigned)o->shading > PL_SHADE_EXACT || (unsigned)o->dither > PL_DITHER_DIFFUSE ||
	    o->dice < 1 || o->dice > 256 || o->aa < 1 || o->aa > 64 || o->crease_cos < -PL_Q30_ONE ||
	    o->crease_cos > PL_Q30_ONE)
		return PL_ERR_ARG;
	for (k = 0; k < 3; k++)
		if (o->background[k] > PL_C_ONE)
			return PL_ERR_ARG;
	if ((o->shadows && (!o->shadows->init || !o->shadows->arena_bytes)) ||
	    o->shadow_w < 0 || o->shadow_h < 0 || o->shadow_w > PL_MAX_WIDTH ||
	    o->shadow_h > PL_MAX_HEIGHT || o->shadow_bias < 0 || o->pcf > 15 || o->depth > 16)
		return PL_ERR_ARG;
	if (o->analysis && o->analysis->mode != PL_ANALYSIS_OFF &&
	    (!o->analysis->impl || o->analysis->impl->check(o->analysis)))
		return PL_ERR_ARG;
	if ((err = pl_scene_check(scene)))
		return err;
	/* left out of this build (config.h), for every method: the pipeline then
	** has no composition (PL_PUT_OVER, PL_PUT_ADD) */
	if (!PL_WITH_AA && o->aa > 1)
		return PL_ERR_UNSUPPORTED;
	for (k = 0; !PL_WITH_TRANSPARENCY && k < scene->nmat; k++)
		if (scene->mat[k].transmit > 0)
			return PL_ERR_UNSUPPORTED;
	/* no (s, t) per pixel: neither aux (s, t) nor the analysis that needs it */
	if (!PL_WITH_ST && (o->need_st || (o->analysis && o->analysis->mode != PL_ANALYSIS_OFF)))
		return PL_ERR_UNSUPPORTED;
	/* directional lights only: nothing shades with a fragment's position */
	if (!PL_WITH_POINT_LIGHTS && o->shadows)
		return PL_ERR_UNSUPPORTED;
	for (k = 0; !PL_WITH_POINT_LIGHTS && k < o->lighting.n && k < PL_MAX_LIGHTS; k++)
		if (o->lighting.light[k].kind != PL_LIGHT_DIR)
			return PL_ERR_UNSUPPORTED;
	return 0;
}

static int frame_init(pl_frame *fr, const pl_scene *scene, const pl_view *view,
                      const pl_render_opts *opts, const pl_port *port, pl_arena *arena,
                      pl_stats *stats)
{
	int err = check_args(scene, view, opts, port);
	if (err)
		return err;
	memset(fr, 0, sizeof *fr);
	fr->scene = scene;
	fr->opts = opts;
	fr->port = port;
	fr->arena = arena;
	fr->stats = stats;
	fr->method = opts->method;
	return frame_setup(fr, view);
}

int pl_render_arena_bytes(const pl_scene *scene, const pl_view *view,
                          const pl_render_opts *opts, const pl_port *port, size_t *bytes)
{
	pl_frame fr;
	int err = frame_init(&fr, scene, view, opts, port, NULL, NULL);
	if (err)
		return err;
	*bytes = pl_pipe_arena_bytes(&fr, (fr.method->flags & PL_M_RESOLVE) != 0) +
	         fr.method->arena_bytes(&fr);
	if (opts->analysis && opts->analysis->mode != PL_ANALYSIS_OFF)
		*bytes += opts->analysis->impl->arena_bytes(&fr);
	if (opts->shadows && !(fr.method->flags & PL_M_SHADES))
		*bytes += opts->shadows->arena_bytes(&fr);
	return 0;
}

int pl_render(const pl_scene *scene, const pl_view *view, const pl_render_opts *opts,
              const pl_port *port, pl_arena *arena, pl_stats *stats)
{
	pl_frame fr;
	pl_stats local;
	pl_frame_info fi;
	size_t mark;
	int err;
	if (!stats)
		stats = &local;
	memset(stats, 0, sizeof *stats);
	if (!arena)
		return PL_ERR_ARG;
	err = frame_init(&fr, scene, view, opts, port, arena, stats);
	if (err)
		return err;
	stats->algo = fr.method->name;
	mark = pl_arena_mark(arena);
	pl_arena_reset_peak(arena);
	arena->short_by = 0;
	err = pl_pipe_init(&fr, (fr.method->flags & PL_M_RESOLVE) != 0);
	if (!err && opts->analysis && opts->analysis->mode != PL_ANALYSIS_OFF)
		err = opts->analysis->impl->init(&fr);
	if (!err && opts->shadows && !(fr.method->flags & PL_M_SHADES))
		err = opts->shadows->init(&fr);
	if (!err) {
		fi.width = fr.width;
		fi.height = fr.height;
		fi.format = port->format;
		fi.order = port->order;
		fi.line_bytes = fr.pipe.line_bytes;
		if (port->ops->frame_begin)
			err = port->ops->frame_begin(port->ctx, &fi);
	}
	if (!err)
		err = fr.method->render(&fr);
	if (!err && port->ops->frame_end)
		err = port->ops->frame_end(port->ctx);
	stats->arena_peak = arena->peak - mark;
	if (err == PL_ERR_NOMEM)
		stats->arena_short = arena->short_by;
	pl_arena_release(arena, mark);
	return err;
}
