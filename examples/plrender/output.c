/* plrender's outputs: the aux capture behind --id-out / --normal-out and the
** image files. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "plrender.h"

int plr_aux_init(plr_aux *a, const plr_opts *o)
{
	size_t n = (size_t)o->width * (size_t)o->height;
	memset(a, 0, sizeof *a);
	a->width = o->width;
	a->height = o->height;
	if (o->id_out && !(a->id = calloc(n, sizeof *a->id)))
		return PL_ERR_NOMEM;
	if (o->normal_out && !(a->nrm = calloc(3 * n, sizeof *a->nrm)))
		return PL_ERR_NOMEM;
	return 0;
}

void plr_aux_free(plr_aux *a)
{
	free(a->id);
	free(a->nrm);
	memset(a, 0, sizeof *a);
}

/* A Q1.15 normal component n / 32768 in [-1, 1) as round((n + 1) / 2 * 65535). */
static uint16_t encode_normal(int16_t q)
{
	long v = lround((q / 32768.0 + 1.0) / 2.0 * 65535.0);
	return (uint16_t)(v < 0 ? 0 : v > 65535 ? 65535 : v);
}

void plr_aux_line(void *ctx, int32_t y, const pl_aux_line *line)
{
	plr_aux *a = ctx;
	int32_t x, w;
	if (y < 0 || y >= a->height || !line)
		return;
	w = line->width < a->width ? line->width : a->width;
	for (x = 0; x < w; x++) {
		size_t i = (size_t)y * (size_t)a->width + (size_t)x;
		uint16_t id = line->id ? line->id[x] : 0;
		if (a->id)
			a->id[i] = id;
		if (a->nrm) {
			int c;
			for (c = 0; c < 3; c++)
				a->nrm[3 * i + (size_t)c] = id && line->nrm ? encode_normal(line->nrm[3 * x + c]) : 0;
		}
	}
}

int plr_write_outputs(const plr_opts *o, const plr_aux *a, const uint8_t *frame, size_t stride)
{
	pl_file_msg msg;
	int err;
	if (o->out) {
		err = pl_file_write_image(o->out, o->format, o->width, o->height, frame, stride, &msg);
		if (err) {
			plr_error("%s", msg.text);
			return err;
		}
	}
	if (o->id_out) {
		err = pl_file_write_pgm16(o->id_out, a->width, a->height, a->id, &msg);
		if (err) {
			plr_error("%s", msg.text);
			return err;
		}
	}
	if (o->normal_out) {
		err = pl_file_write_ppm16(o->normal_out, a->width, a->height, a->nrm, &msg);
		if (err) {
			plr_error("%s", msg.text);
			return err;
		}
	}
	return 0;
}
