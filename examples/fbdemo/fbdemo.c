/* fbdemo: renders plrender's scenes straight into a Linux frame buffer, frame after
** frame, turning the camera about the vertical (a turntable), and prints the
** frame rate on stderr.
**
**   fbdemo [SCENE...] [plrender options] [--fb DEVICE] [--frames N] [--spin DEG]
**          [--rotate DEG] [--vsync] [--single]
**
** Scene, camera, lights, material, --algo, --dice, --shade, --order, --dither and
** --size are plrender's (its parser is linked in, examples/plrender/options.c), so
** with --spin 0 every frame is the frame `plrender ... --size WxH --format F -o`
** writes, F being the frame buffer's format. Without --size the frame buffer's
** size is used; the picture sits at the top left. Ctrl-C (SIGINT) or SIGTERM stop
** it at the next line: the console comes back in text mode. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "patchline.h"
#include "patchline/fbdev.h"
#include "patchline/file.h"
#include "../plrender/plrender.h"

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	if (stop) {
		/* Second signal: the main loop is stuck somewhere; restore and go. */
		pl_fbdev_console_restore();
		signal(sig, SIG_DFL);
		raise(sig);
	}
	stop = 1;
}

static void usage(void)
{
	printf("usage: fbdemo [SCENE...] [options]\n"
	       "Renders into a Linux frame buffer, frame after frame, and prints frames per\n"
	       "second on stderr. Ctrl-C ends it (the console is restored).\n\n"
	       "fbdemo options:\n"
	       "  --fb DEVICE                frame buffer (default /dev/fb0)\n"
	       "  --frames N                 frames to draw, 0 = until interrupted (default 0)\n"
	       "  --spin DEG                 turntable degrees per frame (default 3; 0 = the same frame)\n"
	       "  --rotate DEG               0|90|180|270: the panel is mounted turned (default 0)\n"
	       "  --vsync                    wait for vertical sync at each frame (bounded)\n"
	       "  --single                   never double-buffer (draw where it is seen)\n"
	       "  --size WxH                 image size (default: the frame buffer's)\n\n"
	       "and plrender's scene, camera, light, material, --algo, --dice, --shade, --order\n"
	       "and --dither options (plrender --help); not -o, --format, --id-out, --normal-out.\n");
}

/* ---- what plrender does with its options (examples/plrender/main.c) ---- */

static int add_teapot(pl_file_scene *fs, pl_file_msg *msg)
{
	size_t len = 0, k = 0;
	unsigned i;
	char *buf;
	int err;
	for (i = 0; i < plr_teapot_bpt_lines; i++)
		len += strlen(plr_teapot_bpt[i]) + 1;
	buf = malloc(len + 1);
	if (!buf)
		return PL_ERR_NOMEM;
	for (i = 0; i < plr_teapot_bpt_lines; i++) {
		size_t n = strlen(plr_teapot_bpt[i]);
		memcpy(buf + k, plr_teapot_bpt[i], n);
		k += n;
		buf[k++] = '\n';
	}
	err = pl_file_scene_add_text(fs, "teapot", buf, len, PL_FILE_BPT, msg);
	free(buf);
	return err;
}

static int load_scene(const plr_opts *o, pl_file_scene *fs)
{
	pl_file_msg msg;
	unsigned i;
	int err = 0;
	pl_file_scene_init(fs);
	if (o->nscenes == 0)
		err = add_teapot(fs, &msg);
	for (i = 0; i < o->nscenes && !err; i++)
		err = strcmp(o->scenes[i], "teapot") == 0 ? add_teapot(fs, &msg)
		                                          : pl_file_scene_add(fs, o->scenes[i], &msg);
	if (!err)
		err = pl_file_scene_finish(fs, &msg);
	if (err) {
		fprintf(stderr, "fbdemo: %s\n", msg.text);
		pl_file_scene_free(fs);
		return err;
	}
	pl_file_material(&fs->mat[0], o->material[0], o->material[1], o->material[2],
	                 o->material[3], o->material[4], o->material[5]);
	return 0;
}

static int setup_view(const plr_opts *o, const pl_file_scene *fs, pl_view *v)
{
	pl_view_fit(v, &fs->scene, o->width, o->height);
	if ((o->have_eye && pl_file_point_to_working(fs, o->eye, &v->eye)) ||
	    (o->have_at && pl_file_point_to_working(fs, o->at, &v->at)) ||
	    (o->have_up && pl_file_dir_to_working(fs, o->up, &v->up))) {
		fprintf(stderr, "fbdemo: --eye, --at or --up is out of range\n");
		return -1;
	}
	if (o->have_fov)
		v->fovy_deg = (pl_q16)lround(o->fov * 65536.0);
	v->znear = v->zfar = 0;
	return 0;
}

static int setup_lighting(const plr_opts *o, const pl_file_scene *fs, pl_lighting *l)
{
	unsigned i;
	memset(l, 0, sizeof *l);
	if (o->nlights == 0) {
		static const double def[3] = { 1, -2, 2 };
		pl_vec3 d;
		pl_file_dir_to_working(fs, def, &d);
		pl_lighting_default(l, d);
	} else {
		for (i = 0; i < o->nlights; i++) {
			pl_light *li = &l->light[i];
			li->kind = o->light_kind[i];
			if (li->kind == PL_LIGHT_POINT ? pl_file_point_to_working(fs, o->light[i], &li->v)
			                               : pl_file_dir_to_working(fs, o->light[i], &li->v)) {
				fprintf(stderr, "fbdemo: a light is out of range\n");
				return -1;
			}
			li->rgb[0] = li->rgb[1] = li->rgb[2] = PL_Q30_ONE;
			li->s = PL_Q16_ONE;
		}
		l->n = o->nlights;
	}
	l->ambient = (pl_q30)lround(o->ambient * PL_Q30_ONE);
	return 0;
}

/* The eye turned `deg` degrees about the up axis through the point looked at. */
static pl_vec3 turn(pl_vec3 eye, pl_vec3 at, pl_vec3 up, double deg)
{
	double e[3], a[3], u[3], d[3], n, c, s, k, r[3];
	pl_vec3 out;
	int i;
	e[0] = eye.x / 65536.0; e[1] = eye.y / 65536.0; e[2] = eye.z / 65536.0;
	a[0] = at.x / 65536.0; a[1] = at.y / 65536.0; a[2] = at.z / 65536.0;
	u[0] = up.x / 65536.0; u[1] = up.y / 65536.0; u[2] = up.z / 65536.0;
	n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
	if (n == 0 || deg == 0)
		return eye;
	for (i = 0; i < 3; i++) { u[i] /= n; d[i] = e[i] - a[i]; }
	c = cos(deg * 3.14159265358979323846 / 180);
	s = sin(deg * 3.14159265358979323846 / 180);
	k = (u[0] * d[0] + u[1] * d[1] + u[2] * d[2]) * (1 - c);
	/* Rodrigues: d c + (u x d) s + u (u . d)(1 - c) */
	r[0] = d[0] * c + (u[1] * d[2] - u[2] * d[1]) * s + u[0] * k;
	r[1] = d[1] * c + (u[2] * d[0] - u[0] * d[2]) * s + u[1] * k;
	r[2] = d[2] * c + (u[0] * d[1] - u[1] * d[0]) * s + u[2] * k;
	out.x = (pl_q16)lround((a[0] + r[0]) * 65536.0);
	out.y = (pl_q16)lround((a[1] + r[1]) * 65536.0);
	out.z = (pl_q16)lround((a[2] + r[2]) * 65536.0);
	return out;
}

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char **argv)
{
	const char *fbdev = "/dev/fb0";
	unsigned long frames = 0;
	double spin = 3;
	int rotate = 0, vsync = 0, single = 0, have_size = 0, rc = 1, i, n = 0;
	char **pargv = calloc((size_t)argc + 8, sizeof *pargv), sizebuf[32], fmtbuf[32];
	static char opt_size[] = "--size", opt_format[] = "--format", opt_noprog[] = "--no-progress";
	pl_fbdev fb;
	pl_fbdev_config fc;
	plr_opts o;
	pl_file_scene fs;
	pl_render_opts ro;
	pl_view view0, view;
	pl_port port;
	size_t bytes = 0;
	void *abuf = NULL;
	struct sigaction sa;

	if (!pargv)
		return 1;
	pargv[n++] = argv[0];
	for (i = 1; i < argc; i++) {
		const char *a = argv[i];
		int more = i + 1 < argc;
		if (strcmp(a, "--fb") == 0 && more) fbdev = argv[++i];
		else if (strcmp(a, "--frames") == 0 && more) frames = strtoul(argv[++i], NULL, 10);
		else if (strcmp(a, "--spin") == 0 && more) spin = atof(argv[++i]);
		else if (strcmp(a, "--rotate") == 0 && more) rotate = atoi(argv[++i]);
		else if (strcmp(a, "--vsync") == 0) vsync = 1;
		else if (strcmp(a, "--single") == 0) single = 1;
		else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) { usage(); free(pargv); return 0; }
		else if (strcmp(a, "-o") == 0 || strncmp(a, "--output", 8) == 0 || strncmp(a, "--format", 8) == 0 ||
		         strncmp(a, "--id-out", 8) == 0 || strncmp(a, "--normal-out", 12) == 0 ||
		         strncmp(a, "--repeat", 8) == 0) {
			fprintf(stderr, "fbdemo: %s is a plrender option fbdemo does not take\n", a);
			free(pargv);
			return 2;
		} else {
			if (strncmp(a, "--size", 6) == 0)
				have_size = 1;
			pargv[n++] = argv[i];
		}
	}
	if (rotate != 0 && rotate != 90 && rotate != 180 && rotate != 270) {
		fprintf(stderr, "fbdemo: --rotate %d: 0, 90, 180 or 270\n", rotate);
		free(pargv);
		return 2;
	}

	/* Stop cleanly on SIGINT / SIGTERM: the port sees the flag at the next line. */
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);

	pl_fbdev_config_default(&fc);
	fc.device = fbdev;
	fc.rotate = rotate;
	fc.vsync = vsync;
	fc.double_buffer = single ? PL_FBDEV_OFF : PL_FBDEV_AUTO;
	fc.stop = &stop;
	if (pl_fbdev_open(&fb, &fc) != 0) {
		fprintf(stderr, "fbdemo: %s\n", fb.msg);
		free(pargv);
		return 1;
	}
	if (fb.msg[0])
		fprintf(stderr, "fbdemo: note: %s\n", fb.msg);
	fprintf(stderr, "fbdemo: %s %s, %ux%u, %u bpp %s, %s buffer%s\n", fbdev, fb.id, (unsigned)fb.xres,
	        (unsigned)fb.yres, fb.bpp, pl_format_name(fb.format), fb.double_buffered ? "double" : "single",
	        rotate ? ", turned" : "");
	if (!have_size) {
		snprintf(sizebuf, sizeof sizebuf, "%dx%d", (int)fb.width, (int)fb.height);
		pargv[n++] = opt_size;
		pargv[n++] = sizebuf;
	}
	snprintf(fmtbuf, sizeof fmtbuf, "%s", pl_format_name(fb.format));
	pargv[n++] = opt_format;
	pargv[n++] = fmtbuf;
	pargv[n++] = opt_noprog;
	if ((i = plr_parse_args(n, pargv, &o)) != PLR_GO) {
		pl_fbdev_close(&fb);
		plr_opts_free(&o);
		free(pargv);
		return i;
	}
	if (o.width > fb.width || o.height > fb.height) {
		fprintf(stderr, "fbdemo: --size %dx%d is larger than the screen (%dx%d)\n", (int)o.width,
		        (int)o.height, (int)fb.width, (int)fb.height);
		goto out_opts;
	}
	if (load_scene(&o, &fs))
		goto out_opts;
	pl_render_opts_default(&ro);
	ro.method = o.method ? o.method : pl_method_for_scene(&fs.scene);
	ro.shading = o.shading;
	ro.dither = o.dither;
	ro.dice = o.dice;
	if (!ro.method || setup_view(&o, &fs, &view0) || setup_lighting(&o, &fs, &ro.lighting))
		goto out_scene;
	pl_fbdev_port(&fb, o.order, &port);
	{
		int e = pl_render_arena_bytes(&fs.scene, &view0, &ro, &port, &bytes);
		if (e || !(abuf = malloc(bytes ? bytes : 1))) {
			fprintf(stderr, "fbdemo: arena: %s\n", e ? pl_err_str(e) : "out of memory");
			goto out_scene;
		}
	}
	{
		double t0 = now_s(), tlast = t0;
		unsigned long k, done = 0, last = 0;
		rc = 0;
		for (k = 0; frames == 0 || k < frames; k++) {
			pl_arena arena;
			int err;
			view = view0;
			view.eye = turn(view0.eye, view0.at, view0.up, spin * (double)k);
			pl_arena_init(&arena, abuf, bytes);
			err = pl_render(&fs.scene, &view, &ro, &port, &arena, NULL);
			if (err == PL_ERR_INTR || stop) {
				fprintf(stderr, "\nfbdemo: interrupted\n");
				break;
			}
			if (err) {
				fprintf(stderr, "\nfbdemo: frame %lu: %s%s%s\n", k, pl_err_str(err), fb.msg[0] ? ": " : "", fb.msg);
				rc = 1;
				break;
			}
			done++;
			if (now_s() - tlast >= 1.0 || (frames && k + 1 == frames)) {
				double t = now_s();
				fprintf(stderr, "\rfbdemo: %.2f fps (%lu frames)   ", (double)(done - last) / (t - tlast), done);
				tlast = t;
				last = done;
			}
		}
		if (done)
			fprintf(stderr, "\nfbdemo: %lu frames, %.2f fps on average\n", done, (double)done / (now_s() - t0));
	}
	free(abuf);
out_scene:
	pl_file_scene_free(&fs);
out_opts:
	plr_opts_free(&o);
	if (pl_fbdev_close(&fb) != 0) {
		fprintf(stderr, "fbdemo: %s\n", fb.msg);
		rc = 1;
	}
	free(pargv);
	return rc;
}
