/* plrender: parse the command line, load the scene and set up the view and the
** render options (scene.c), render into the memory port and/or a device port,
** write the outputs; see plrender.h for the files. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "plrender.h"
#include "scene.h"
#include "patchline/mem.h"
#include "open.h"

/* ---- progress bar ---- */

typedef struct progress {
	int shown;
	int last;
} progress;

static void on_progress(void *ctx, int32_t done, int32_t height)
{
	static const char bar[] = "########################################";
	progress *p = ctx;
	int pct = height > 0 ? (int)((int64_t)done * 100 / height) : 100, n = pct * 40 / 100;
	if (pct == p->last)
		return;
	p->last = pct;
	fprintf(stderr, "\rplrender: [%-40.*s] %3d%%", n, bar, pct);
	p->shown = 1;
	if (done >= height) {
		fprintf(stderr, "\r%60s\r", "");
		p->shown = 0;
		p->last = -1;
	}
	fflush(stderr);
}

/* ---- rendering ---- */

static double now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

static void render_error(const plr_opts *o, int err, const pl_stats *st)
{
	if (err == PL_ERR_NOMEM && st && st->arena_short)
		plr_error("render: %s (short by %zu bytes)", pl_err_str(err), st->arena_short);
	else if (err == PL_ERR_GEOM && (o->have_eye || o->have_at || o->have_up || o->have_fov))
		plr_error("render: %s (check --eye, --at, --up and --fov: eye == at, or up parallel to the view direction?)",
		          pl_err_str(err));
	else if (err == PL_ERR_RANGE && (o->have_eye || o->have_at))
		plr_error("render: %s (the eye may be too far from or too close to the scene)", pl_err_str(err));
	else
		plr_error("render: %s", pl_err_str(err));
}

/* Renders o->repeat frames through port. Returns 0 or an error (printed). */
static int render(const plr_opts *o, const pl_file_scene *fs, const pl_view *v,
                  pl_render_opts *ro, const pl_port *port_in)
{
	pl_port port = *port_in;
	pl_arena arena;
	pl_stats st;
	progress pg;
	size_t bytes = 0;
	void *abuf;
	unsigned i;
	double t0, ms;
	int err;

	pg.shown = 0;
	pg.last = -1;
	if (o->progress > 0 || (o->progress < 0 && isatty(STDERR_FILENO))) {
		ro->progress = on_progress;
		ro->progress_ctx = &pg;
	}
	memset(&st, 0, sizeof st);
	err = pl_render_arena_bytes(&fs->scene, v, ro, &port, &bytes);
	if (err) {
		render_error(o, err, NULL);
		return err;
	}
	abuf = malloc(bytes ? bytes : 1);
	if (!abuf) {
		plr_error("cannot allocate an arena of %zu bytes", bytes);
		return PL_ERR_NOMEM;
	}
	t0 = now_ms();
	for (i = 0; i < o->repeat && !err; i++) {
		pl_arena_init(&arena, abuf, bytes);
		err = pl_render(&fs->scene, v, ro, &port, &arena, &st);
	}
	ms = (now_ms() - t0) / (i ? i : 1);
	free(abuf);
	if (pg.shown)
		fprintf(stderr, "\r%60s\r", "");
	if (err) {
		render_error(o, err, &st);
		return err;
	}
	if (o->stats) {
		fprintf(stderr, "algo=%s covered=%lu arena_peak=%zu framebuffer=%zu lines=%lu",
		        st.algo ? st.algo : pl_method_name(ro->method), (unsigned long)st.covered,
		        st.arena_peak, st.framebuffer, (unsigned long)st.lines);
		if (st.coherent_lines)
			fprintf(stderr, " coherent_lines=%lu", (unsigned long)st.coherent_lines);
		if (st.fragments)
			fprintf(stderr, " fragments=%lu", (unsigned long)st.fragments);
		fprintf(stderr, " arena=%zu size=%ldx%ld prims=%lu frames=%u ms=%.3f\n", bytes,
		        (long)o->width, (long)o->height, (unsigned long)fs->nprims, o->repeat, ms);
	}
	return 0;
}

int main(int argc, char **argv)
{
	plr_opts o;
	pl_file_scene fs;
	pl_view view;
	pl_render_opts ro;
	plr_aux aux;
	pl_analysis an;
	plr_ana_cap acap;
	uint8_t *frame = NULL;
	pl_port_dev dev;
	size_t stride = 0;
	int rc;

	plr_port_help = pl_port_spec_help();
	rc = plr_parse_args(argc, argv, &o);

	if (rc != PLR_GO) {
		plr_opts_free(&o);
		return rc;
	}
	memset(&dev, 0, sizeof dev);
	if (plr_load_scene(&o, &fs)) {
		plr_opts_free(&o);
		return PLR_EXIT_FAIL;
	}
	memset(&aux, 0, sizeof aux);
	memset(&acap, 0, sizeof acap);
	rc = PLR_EXIT_USAGE;
	if (o.port) {
		/* the device first: without --size the picture takes its size */
		if (pl_port_open_spec(&dev, o.port, o.order, NULL)) {
			plr_error("--port %s: %s", o.port, dev.msg);
			rc = PLR_EXIT_FAIL;
			goto out;
		}
		if (!o.have_size) {
			o.width = dev.width;
			o.height = dev.height;
		} else if (dev.exact_size && (o.width != dev.width || o.height != dev.height)) {
			plr_error("--port %s: the device takes %ldx%ld frames, not --size %ldx%ld", o.port,
			          (long)dev.width, (long)dev.height, (long)o.width, (long)o.height);
			rc = PLR_EXIT_FAIL;
			goto out;
		}
	}
	if (plr_setup(&o, &fs, &view, &ro, &an))
		goto out;
	rc = PLR_EXIT_FAIL;
	if (plr_aux_init(&aux, &o)) {
		plr_error("out of memory");
		goto out;
	}
	if (aux.id || aux.nrm) {
		ro.aux = plr_aux_line;
		ro.aux_ctx = &aux;
	}
	if (plr_ana_cap_init(&acap, &o, &ro)) {
		plr_error("out of memory");
		goto out;
	}
	if (o.port && render(&o, &fs, &view, &ro, &dev.port))
		goto out;
	if (!o.port || o.out || aux.id || aux.nrm || o.ana.out) {
		pl_mem mem;
		pl_port port;
		int err;
		stride = pl_format_line_bytes(o.format, o.width);
		frame = calloc((size_t)o.height, stride ? stride : 1);
		if (!frame) {
			plr_error("out of memory");
			goto out;
		}
		err = pl_mem_init(&mem, frame, stride, o.width, o.height, o.format, o.order, &port);
		if (err) {
			plr_error("memory port: %s", pl_err_str(err));
			goto out;
		}
		if (render(&o, &fs, &view, &ro, &port))
			goto out;
	}
	if (plr_write_outputs(&o, &aux, frame, stride) || plr_ana_cap_write(&acap, &o))
		goto out;
	rc = PLR_EXIT_OK;
out:
	if (o.port && pl_port_close_spec(&dev) && rc == PLR_EXIT_OK) {
		plr_error("--port %s: %s", o.port, dev.msg);
		rc = PLR_EXIT_FAIL;
	}
	free(frame);
	plr_aux_free(&aux);
	plr_ana_cap_free(&acap);
	pl_file_scene_free(&fs);
	plr_opts_free(&o);
	return rc;
}
