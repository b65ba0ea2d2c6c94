/* Buffer methods' transparency layers and supersampling (see vis.h). */
#include "vis.h"

int pl_scene_transparent(const pl_scene *s)
{
	uint32_t k;
	for (k = 0; k < s->nmat; k++)
		if (s->mat[k].transmit > 0)
			return 1;
	return 0;
}

size_t pl_tlayers_bytes(const pl_frame *fr)
{
	return (size_t)fr->width * (size_t)fr->height * PL_TLAYERS * sizeof(pl_tlayer) + PL_ARENA_ALIGN;
}

int pl_tlayers_alloc(pl_frame *fr, pl_tlayers *tl)
{
	tl->width = fr->width;
	tl->height = fr->height;
	tl->px = pl_arena_array(fr->arena, (size_t)fr->width * (size_t)fr->height * PL_TLAYERS,
	                        sizeof *tl->px);
	if (!tl->px)
		return PL_ERR_NOMEM;
	pl_tlayers_clear(tl);
	if (fr->stats)
		fr->stats->framebuffer += pl_tlayers_bytes(fr) - PL_ARENA_ALIGN;
	return 0;
}

void pl_tlayers_clear(pl_tlayers *tl)
{
	size_t i, n = (size_t)tl->width * (size_t)tl->height * PL_TLAYERS;
	for (i = 0; i < n; i++) {
		tl->px[i].z = PL_DEPTH_FAR;
		tl->px[i].id = 0;
	}
}

void pl_tlayers_insert(pl_tlayers *tl, int32_t x, int32_t y, pl_depth z, uint16_t id,
                       const pl_c15 rgb[3])
{
	pl_tlayer *p = tl->px + ((size_t)y * (size_t)tl->width + (size_t)x) * PL_TLAYERS;
	int i, at;
	/* sorted nearest first; equal depths keep the earlier one first */
	for (at = 0; at < PL_TLAYERS && p[at].z <= z && p[at].id; at++)
		;
	if (at == PL_TLAYERS)
		return;                               /* farther than the ones kept */
	for (i = PL_TLAYERS - 1; i > at; i--)
		p[i] = p[i - 1];
	p[at].z = z;
	p[at].id = id;
	p[at].rgb[0] = rgb[0];
	p[at].rgb[1] = rgb[1];
	p[at].rgb[2] = rgb[2];
}

void pl_tlayers_emit_row(pl_frame *fr, const pl_tlayers *tl, int32_t y, const pl_fragline *opaque)
{
	const pl_tlayer *row = tl->px + (size_t)y * (size_t)tl->width * PL_TLAYERS;
	pl_span sp;
	int32_t x;
	int i;
	memset(&sp, 0, sizeof sp);
	sp.y = y;
	sp.interp = PL_SPAN_Z | PL_SPAN_RGB;
	for (x = 0; x < tl->width; x++) {
		const pl_tlayer *p = row + (size_t)x * PL_TLAYERS;
		for (i = PL_TLAYERS - 1; i >= 0; i--) {
			if (!p[i].id || p[i].z >= opaque->depth[x])
				continue;
			sp.x0 = x;
			sp.x1 = x + 1;
			sp.id = p[i].id;
			sp.mat = pl_scene_material(fr->scene, p[i].id);
			sp.z = (int64_t)p[i].z * 65536;
			sp.rgb[0] = p[i].rgb[0] * 32768;
			sp.rgb[1] = p[i].rgb[1] * 32768;
			sp.rgb[2] = p[i].rgb[2] * 32768;
			pl_line_put(fr, &sp, PL_PUT_OVER);
		}
	}
}

/* ---- supersampling ---- */

size_t pl_ss_bytes(const pl_frame *fr)
{
	size_t n = (size_t)fr->width * (size_t)fr->height;
	return n * (3 * sizeof(uint32_t) + sizeof(uint16_t)) + 3 * (size_t)fr->width * sizeof(pl_c15) +
	       3 * PL_ARENA_ALIGN;
}

static uint32_t gcd32(uint32_t a, uint32_t b)
{
	while (b) {
		uint32_t t = a % b;
		a = b;
		b = t;
	}
	return a;
}

/* Colour of pixel x of fragment row fl (row y) with its transparent layers, over
** the background. */
static void sample_colour(pl_frame *fr, pl_fragline *fl, const pl_tlayers *tl, int32_t x,
                          int32_t y, pl_c15 c[3])
{
	const pl_c15 *bg = fr->opts->background;
	int i, k;
	if (!fl->id[x]) {
		c[0] = bg[0];
		c[1] = bg[1];
		c[2] = bg[2];
	} else if (fl->lit[x]) {
		c[0] = fl->rgb[3 * x];
		c[1] = fl->rgb[3 * x + 1];
		c[2] = fl->rgb[3 * x + 2];
	} else {
		pl_shade_fragment(fr, pl_scene_material(fr->scene, fl->id[x]), fl->nrm + 3 * x, x, y,
		                  fl->depth[x], c);
	}
	if (!tl)
		return;
	for (i = PL_TLAYERS - 1; i >= 0; i--) {
		const pl_tlayer *p = tl->px + ((size_t)y * (size_t)tl->width + (size_t)x) * PL_TLAYERS + i;
		int64_t al;
		if (!p->id || p->z >= fl->depth[x])
			continue;
		al = PL_C_ONE - (pl_scene_material(fr->scene, p->id)->transmit >> 15);
		for (k = 0; k < 3; k++)
			c[k] = (pl_c15)(((int64_t)c[k] * (PL_C_ONE - al) + (int64_t)p->rgb[k] * al) >> 15);
	}
}

int pl_ss_render(pl_frame *fr, pl_fragframe *ff, pl_tlayers *tl, pl_ss_draw_fn draw, void *ctx)
{
	uint32_t N = fr->opts->aa, s, g;
	int32_t W = fr->width, H = fr->height, x, y, k;
	size_t n = (size_t)W * (size_t)H;
	uint32_t *sum = pl_arena_array(fr->arena, 3 * n, sizeof *sum);
	uint16_t *hit = pl_arena_array(fr->arena, n, sizeof *hit);
	pl_c15 *line = pl_arena_array(fr->arena, 3 * (size_t)W, sizeof *line);
	pl_q16 cx = fr->cam.cx, cy = fr->cam.cy;
	int err = 0;
	if (!sum || !hit || !line)
		return PL_ERR_NOMEM;
	memset(sum, 0, 3 * n * sizeof *sum);
	memset(hit, 0, n * sizeof *hit);
	/* N rooks: x offsets (s + 1/2) / N, y offsets ((g s mod N) + 1/2) / N */
	for (g = (N * 618 + 500) / 1000; g > 1 && gcd32(g, N) != 1; g--)
		;
	if (g < 1)
		g = 1;
	for (s = 0; s < N; s++) {
		int32_t ox = (int32_t)(((2 * (int64_t)s + 1) * (PL_Q16_ONE / 2)) / N) - PL_Q16_ONE / 2;
		int32_t oy = (int32_t)(((2 * (int64_t)((g * s) % N) + 1) * (PL_Q16_ONE / 2)) / N) - PL_Q16_ONE / 2;
		/* the sample at pixel centre + (ox, oy) lands on the centre of the shifted image */
		fr->cam.cx = cx - ox;
		fr->cam.cy = cy - oy;
		if ((err = draw(ctx)))
			break;
		for (y = 0; y < H; y++) {
			pl_fragline *fl = &ff->row[y];
			for (x = 0; x < W; x++) {
				pl_c15 c[3];
				size_t i = (size_t)y * (size_t)W + (size_t)x;
				sample_colour(fr, fl, tl, x, y, c);
				sum[3 * i] += c[0];
				sum[3 * i + 1] += c[1];
				sum[3 * i + 2] += c[2];
				if (!hit[i] && fl->id[x])
					hit[i] = fl->id[x];
			}
		}
	}
	fr->cam.cx = cx;
	fr->cam.cy = cy;
	if (err || (err = draw(ctx)))      /* the centre pass: ids and depths */
		return err;
	for (k = 0; k < H; k++) {
		pl_fragline *fl;
		pl_span sp;
		y = pl_frame_row(fr, k);
		fl = &ff->row[y];
		pl_line_begin(fr, y);
		for (x = 0; x < W; x++) {
			size_t i = (size_t)y * (size_t)W + (size_t)x;
			line[3 * x] = (pl_c15)((sum[3 * i] + N / 2) / N);
			line[3 * x + 1] = (pl_c15)((sum[3 * i + 1] + N / 2) / N);
			line[3 * x + 2] = (pl_c15)((sum[3 * i + 2] + N / 2) / N);
		}
		memset(&sp, 0, sizeof sp);
		sp.y = y;
		sp.array = PL_SPAN_RGB | PL_SPAN_Z;
		/* runs of one id: the centre sample's, else the first sample that hit */
		for (x = 0; x < W;) {
			size_t i = (size_t)y * (size_t)W + (size_t)x;
			uint32_t id = fl->id[x] ? fl->id[x] : hit[i];
			int32_t e = x + 1;
			while (e < W) {
				size_t j = (size_t)y * (size_t)W + (size_t)e;
				if ((fl->id[e] ? fl->id[e] : hit[j]) != id)
					break;
				e++;
			}
			if (id) {
				sp.x0 = x;
				sp.x1 = e;
				sp.id = id;
				sp.mat = pl_scene_material(fr->scene, id);
				sp.rgba = line + 3 * x;
				sp.za = fl->depth + x;
				pl_line_put(fr, &sp, PL_PUT_DIRECT);
			}
			x = e;
		}
		if ((err = pl_line_end(fr)))
			return err;
	}
	return 0;
}
