/* fbdemo: renders plrender's scenes straight into a Linux frame buffer, frame after
** frame, turning the camera about the vertical (a turntable), and prints the
** frame rate on stderr.
**
**   fbdemo [SCENE...] [plrender options] [--fb DEVICE] [--frames N] [--spin DEG]
**          [--rotate DEG] [--vsync] [--single]
**
** Every plrender option about the picture (scene, camera, lights, material, --algo,
** --dice, --shade, --order, --dither, --aa, --analysis, --shadows ..., --size) is
** plrender's: its parser and its scene setup are linked in
** (examples/plrender/options.c, scene.c), so with --spin 0 every frame is the
** frame `plrender ... --size WxH --format F -o` writes, F being the frame buffer's
** format. Without --size the frame buffer's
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
#include "../plrender/scene.h"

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
	       "and every plrender option about the picture: scene, camera, lights, material,\n"
	       "--algo, --dice, --shade, --order, --dither, --aa, --analysis, --shadows ...\n"
	       "(plrender --help); not -o, --format, --id-out, --normal-out, --analysis-out,\n"
	       "--repeat, --port.\n");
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
	pl_analysis an;
	pl_port port;
	size_t bytes = 0;
	void *abuf = NULL;
	struct sigaction sa;

	if (!pargv)
		return 1;
	plr_progname = "fbdemo";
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
		         strncmp(a, "--repeat", 8) == 0 || strncmp(a, "--analysis-out", 14) == 0 ||
		         strncmp(a, "--port", 6) == 0) {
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
	if (plr_load_scene(&o, &fs))
		goto out_opts;
	if (plr_setup(&o, &fs, &view0, &ro, &an)) {
		rc = 2;
		goto out_scene;
	}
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
