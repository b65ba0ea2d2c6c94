/* The Linux fbdev port (include/patchline/fbdev.h).
**
** Invariants while open: fd_ >= 0 and map_ maps map_len_ bytes of the device; the
** pixels of the visible area (page p) start at map_ + map_off_ + (yoffset + p * yres)
** * stride; every byte the port writes lies inside [map_off_, map_off_ + smem_len_)
** (checked at open for all pages it uses). The console, when switched, is in the
** process-wide registry below so that exit() and fatal signals restore it.
*/
#include <errno.h>
#include <stdarg.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <linux/fb.h>
#include <linux/kd.h>

#include "patchline.h"
#include "patchline/fbdev.h"
#include "fbdev_layout.h"

typedef char var_fits[sizeof(struct fb_var_screeninfo) <= sizeof(((pl_fbdev *)0)->saved_var_) ? 1 : -1];

/* ---- messages and errno mapping ---------------------------------------------- */

#if defined(__GNUC__)
static int fail(pl_fbdev *fb, int err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
#endif
static int fail(pl_fbdev *fb, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(fb->msg, sizeof fb->msg, fmt, ap);
	va_end(ap);
	return err;
}

static int errno_err(int e)
{
	switch (e) {
	case ENOENT: case ENODEV: case ENXIO: return PL_ERR_NODEV;
	case EACCES: case EPERM: case EROFS: return PL_ERR_PERM;
	case EINTR: return PL_ERR_INTR;
	case ETIMEDOUT: return PL_ERR_TIMEOUT;
	default: return PL_ERR_DEVICE;
	}
}

/* ---- layout (pure) ---------------------------------------------------------------- */

uint16_t pl_fbdev_rgb332_entry(unsigned i, int c)
{
	unsigned v8;
	if (c == 0) { unsigned v = (i >> 5) & 7u; v8 = v << 5 | v << 2 | v >> 1; }
	else if (c == 1) { unsigned v = (i >> 2) & 7u; v8 = v << 5 | v << 2 | v >> 1; }
	else v8 = (i & 3u) * 85u;
	return (uint16_t)(v8 * 257u);
}

int pl_fbdev_layout_derive(const pl_fbdev_layout_in *in, pl_fbdev_layout *out,
                           char *msg, size_t msglen)
{
#define CH(ro, rl, go, gl, bo, bl) (in->r_off == (ro) && in->r_len == (rl) && \
	in->g_off == (go) && in->g_len == (gl) && in->b_off == (bo) && in->b_len == (bl))
	out->invert = 0;
	out->palette = 0;
	if (in->type != FB_TYPE_PACKED_PIXELS) {
		snprintf(msg, msglen, "frame buffer type %u is not packed pixels (planar or text)",
		         (unsigned)in->type);
		return PL_ERR_UNSUPPORTED;
	}
	if (in->nonstd != 0) {
		snprintf(msg, msglen, "non-standard pixel format %u (nonstd) is not supported",
		         (unsigned)in->nonstd);
		return PL_ERR_UNSUPPORTED;
	}
	switch (in->bpp) {
	case 1:
		if (in->visual == FB_VISUAL_MONO10) { out->format = PL_FMT_MONO1; return 0; }
		if (in->visual == FB_VISUAL_MONO01) { out->format = PL_FMT_MONO1; out->invert = 1; return 0; }
		break;
	case 8:
		if (in->visual == FB_VISUAL_PSEUDOCOLOR) {
			out->format = in->grayscale ? PL_FMT_GRAY8 : PL_FMT_RGB332;
			out->palette = 1;
			return 0;
		}
		if (in->visual == FB_VISUAL_TRUECOLOR && CH(5, 3, 2, 3, 0, 2)) {
			out->format = PL_FMT_RGB332; return 0;
		}
		if ((in->visual == FB_VISUAL_TRUECOLOR || in->visual == FB_VISUAL_STATIC_PSEUDOCOLOR) &&
		    in->grayscale == 1 && CH(0, 8, 0, 8, 0, 8)) {
			out->format = PL_FMT_GRAY8; return 0;
		}
		break;
	case 16:
		if (in->visual != FB_VISUAL_TRUECOLOR) break;
		if (CH(11, 5, 5, 6, 0, 5)) { out->format = PL_FMT_RGB565; return 0; }
		if (CH(0, 5, 5, 6, 11, 5)) { out->format = PL_FMT_BGR565; return 0; }
		break;
	case 24:
		if (in->visual != FB_VISUAL_TRUECOLOR) break;
		if (CH(16, 8, 8, 8, 0, 8)) { out->format = PL_FMT_BGR888; return 0; }
		if (CH(0, 8, 8, 8, 16, 8)) { out->format = PL_FMT_RGB888; return 0; }
		break;
	case 32:
		if (in->visual != FB_VISUAL_TRUECOLOR) break;
		if (CH(16, 8, 8, 8, 0, 8)) { out->format = PL_FMT_XRGB8888; return 0; }
		if (CH(0, 8, 8, 8, 16, 8)) { out->format = PL_FMT_XBGR8888; return 0; }
		break;
	default:
		break;
	}
	snprintf(msg, msglen, "%u bpp, visual %u, red %u/%u green %u/%u blue %u/%u "
	         "(offset/length) is not a layout this port can drive",
	         (unsigned)in->bpp, (unsigned)in->visual, (unsigned)in->r_off,
	         (unsigned)in->r_len, (unsigned)in->g_off, (unsigned)in->g_len,
	         (unsigned)in->b_off, (unsigned)in->b_len);
	return PL_ERR_UNSUPPORTED;
#undef CH
}

/* ---- the console registry: KD_GRAPHICS while any port is open --------------------- */

static int con_fd = -1;          /* tty switched to KD_GRAPHICS, or -1 */
static int con_mode = KD_TEXT;   /* the mode it had */
static int con_users;
static int con_atexit;
static const int fatal_sigs[4] = { SIGINT, SIGTERM, SIGHUP, SIGQUIT };
static struct sigaction con_old_sa[4];
static int con_sig_installed[4];

void pl_fbdev_console_restore(void)
{
	if (con_fd >= 0)
		(void)ioctl(con_fd, KDSETMODE, con_mode);
}

static void con_on_signal(int sig)
{
	unsigned i;
	pl_fbdev_console_restore();
	for (i = 0; i < 4; i++)
		if (fatal_sigs[i] == sig && con_sig_installed[i])
			(void)sigaction(sig, &con_old_sa[i], NULL);
	(void)raise(sig);
}

static void con_at_exit(void)
{
	pl_fbdev_console_restore();
}

static void con_uninstall_signals(void)
{
	unsigned i;
	for (i = 0; i < 4; i++) {
		if (con_sig_installed[i]) {
			struct sigaction cur;
			/* Put back the old disposition only if ours is still in place. */
			if (sigaction(fatal_sigs[i], NULL, &cur) == 0 && cur.sa_handler == con_on_signal)
				(void)sigaction(fatal_sigs[i], &con_old_sa[i], NULL);
			con_sig_installed[i] = 0;
		}
	}
}

static void con_install_signals(void)
{
	unsigned i;
	for (i = 0; i < 4; i++) {
		struct sigaction sa;
		if (con_sig_installed[i] || sigaction(fatal_sigs[i], NULL, &con_old_sa[i]) != 0)
			continue;
		/* A caller that handles (or ignores) the signal itself keeps it. */
		if (con_old_sa[i].sa_handler != SIG_DFL)
			continue;
		memset(&sa, 0, sizeof sa);
		sa.sa_handler = con_on_signal;
		sigemptyset(&sa.sa_mask);
		if (sigaction(fatal_sigs[i], &sa, NULL) == 0)
			con_sig_installed[i] = 1;
	}
}

/* Switches the console to graphics; returns 0 or an error (with msg). */
static int con_acquire(pl_fbdev *fb, const pl_fbdev_config *c)
{
	const char *tty = c->tty ? c->tty : "/dev/tty0";
	int fd, mode = KD_TEXT;

	if (con_users > 0) { con_users++; fb->console = 1; return 0; }
	fd = open(tty, O_RDWR | O_CLOEXEC | O_NOCTTY);
	if (fd < 0)
		fd = open(tty, O_WRONLY | O_CLOEXEC | O_NOCTTY);
	if (fd < 0) {
		int e = errno;
		return fail(fb, errno_err(e), "fbdev: console %s: %s", tty, strerror(e));
	}
	if (ioctl(fd, KDGETMODE, &mode) != 0 || ioctl(fd, KDSETMODE, KD_GRAPHICS) != 0) {
		int e = errno;
		close(fd);
		return fail(fb, errno_err(e), "fbdev: console %s: KDSETMODE: %s", tty, strerror(e));
	}
	con_fd = fd;
	con_mode = mode == KD_GRAPHICS ? KD_TEXT : mode;
	con_users = 1;
	fb->console = 1;
	if (!con_atexit && atexit(con_at_exit) == 0)
		con_atexit = 1;
	if (c->signals)
		con_install_signals();
	return 0;
}

static int con_release(pl_fbdev *fb)
{
	int err = 0;
	if (!fb->console)
		return 0;
	fb->console = 0;
	if (--con_users > 0)
		return 0;
	if (con_fd >= 0) {
		if (ioctl(con_fd, KDSETMODE, con_mode) != 0)
			err = fail(fb, PL_ERR_DEVICE, "fbdev: restoring the console: %s", strerror(errno));
		close(con_fd);
		con_fd = -1;
	}
	con_uninstall_signals();
	return err;
}

/* ---- bounded FBIO_WAITFORVSYNC ------------------------------------------------------ */

/* A helper thread makes the ioctl; the caller waits at most the timeout. If the
** ioctl never returns the thread is abandoned (detached, with its own dup of the
** fd and this state, which it frees itself if it ever gets out). */
typedef struct vsync_state {
	pthread_mutex_t m;
	pthread_cond_t c;
	pthread_t th;
	int fd;
	int req, done, quit, result, errnum;
	int abandoned;
} vsync_state;

static void *vsync_main(void *arg)
{
	vsync_state *vs = arg;
	int free_it = 0;
	pthread_mutex_lock(&vs->m);
	for (;;) {
		while (!vs->req && !vs->quit)
			pthread_cond_wait(&vs->c, &vs->m);
		if (vs->quit)
			break;
		vs->req = 0;
		pthread_mutex_unlock(&vs->m);
		{
			uint32_t crtc = 0;
			int r = ioctl(vs->fd, FBIO_WAITFORVSYNC, &crtc);
			int e = errno;
			pthread_mutex_lock(&vs->m);
			vs->result = r;
			vs->errnum = e;
			vs->done = 1;
			pthread_cond_broadcast(&vs->c);
		}
		if (vs->abandoned)
			break;
	}
	free_it = vs->abandoned;
	pthread_mutex_unlock(&vs->m);
	if (free_it) {
		close(vs->fd);
		pthread_mutex_destroy(&vs->m);
		pthread_cond_destroy(&vs->c);
		free(vs);
	}
	return NULL;
}

static void vsync_stop(pl_fbdev *fb)
{
	vsync_state *vs = fb->vs_;
	int busy;
	if (!vs)
		return;
	fb->vs_ = NULL;
	pthread_mutex_lock(&vs->m);
	busy = !vs->done && !vs->quit && vs->result == 1;   /* an ioctl still in flight */
	if (busy) {
		vs->abandoned = 1;                              /* the thread frees vs */
		pthread_mutex_unlock(&vs->m);
		pthread_detach(vs->th);
		return;
	}
	vs->quit = 1;
	pthread_cond_broadcast(&vs->c);
	pthread_mutex_unlock(&vs->m);
	pthread_join(vs->th, NULL);
	close(vs->fd);
	pthread_mutex_destroy(&vs->m);
	pthread_cond_destroy(&vs->c);
	free(vs);
}

/* Waits for vertical sync; on refusal or timeout vsync goes off for good. */
static void vsync_wait(pl_fbdev *fb)
{
	vsync_state *vs = fb->vs_;
	struct timespec t;
	int rc = 0;

	if (!fb->vsync)
		return;
	if (!vs) {
		vs = calloc(1, sizeof *vs);
		if (!vs) { fb->vsync = 0; snprintf(fb->msg, sizeof fb->msg, "fbdev: vsync off: out of memory"); return; }
		vs->fd = fcntl(fb->fd_, F_DUPFD_CLOEXEC, 0);
		if (vs->fd < 0 || pthread_mutex_init(&vs->m, NULL) != 0) {
			if (vs->fd >= 0) close(vs->fd);
			free(vs);
			fb->vsync = 0;
			snprintf(fb->msg, sizeof fb->msg, "fbdev: vsync off: %s", strerror(errno));
			return;
		}
		pthread_cond_init(&vs->c, NULL);
		if (pthread_create(&vs->th, NULL, vsync_main, vs) != 0) {
			close(vs->fd);
			pthread_mutex_destroy(&vs->m);
			pthread_cond_destroy(&vs->c);
			free(vs);
			fb->vsync = 0;
			snprintf(fb->msg, sizeof fb->msg, "fbdev: vsync off: no thread");
			return;
		}
		fb->vs_ = vs;
	}
	clock_gettime(CLOCK_REALTIME, &t);
	t.tv_sec += fb->vsync_timeout_ms_ / 1000;
	t.tv_nsec += (long)(fb->vsync_timeout_ms_ % 1000) * 1000000L;
	if (t.tv_nsec >= 1000000000L) { t.tv_sec++; t.tv_nsec -= 1000000000L; }
	pthread_mutex_lock(&vs->m);
	vs->done = 0;
	vs->result = 1;        /* in flight */
	vs->req = 1;
	pthread_cond_broadcast(&vs->c);
	while (!vs->done && rc == 0)
		rc = pthread_cond_timedwait(&vs->c, &vs->m, &t);
	if (!vs->done) {
		pthread_mutex_unlock(&vs->m);
		fb->vsync = 0;
		snprintf(fb->msg, sizeof fb->msg,
		         "fbdev: FBIO_WAITFORVSYNC did not return within %ld ms: vsync off",
		         (long)fb->vsync_timeout_ms_);
		return;
	}
	if (vs->result != 0) {
		int e = vs->errnum;
		pthread_mutex_unlock(&vs->m);
		fb->vsync = 0;
		snprintf(fb->msg, sizeof fb->msg, "fbdev: the driver refuses FBIO_WAITFORVSYNC (%s): vsync off",
		         strerror(e));
		return;
	}
	pthread_mutex_unlock(&vs->m);
}

/* ---- open / close ------------------------------------------------------------------------ */

void pl_fbdev_config_default(pl_fbdev_config *c)
{
	memset(c, 0, sizeof *c);
	c->device = "/dev/fb0";
	c->double_buffer = PL_FBDEV_AUTO;
	c->console = PL_FBDEV_AUTO;
	c->vsync_timeout_ms = 100;
	c->clear = 1;
	c->signals = 1;
}

static struct fb_var_screeninfo *saved_var(pl_fbdev *fb)
{
	return (struct fb_var_screeninfo *)(void *)fb->saved_var_;
}

static int read_info(pl_fbdev *fb, struct fb_var_screeninfo *v, struct fb_fix_screeninfo *f)
{
	if (ioctl(fb->fd_, FBIOGET_VSCREENINFO, v) != 0)
		return fail(fb, errno_err(errno), "fbdev: FBIOGET_VSCREENINFO: %s", strerror(errno));
	if (ioctl(fb->fd_, FBIOGET_FSCREENINFO, f) != 0)
		return fail(fb, errno_err(errno), "fbdev: FBIOGET_FSCREENINFO: %s", strerror(errno));
	return 0;
}

/* Bytes a page needs from its first byte: yres rows of line_length. */
static int pages_fit(const pl_fbdev *fb, uint32_t pages)
{
	uint64_t need = ((uint64_t)fb->yoffset + (uint64_t)pages * fb->yres) * fb->stride;
	uint64_t xbytes = ((uint64_t)fb->xoffset + fb->xres) * fb->bpp;   /* bits */
	return need <= fb->smem_len_ && (xbytes + 7) / 8 <= fb->stride;
}

static void clear_page(pl_fbdev *fb, uint32_t page)
{
	uint8_t fill = fb->invert_ ? 0xFF : 0x00;
	uint8_t *p = fb->map_ + fb->map_off_ + ((size_t)fb->yoffset + (size_t)page * fb->yres) * fb->stride;
	size_t row0 = (size_t)fb->xoffset * fb->bpp / 8;
	size_t rowlen = ((size_t)fb->xres * fb->bpp + 7) / 8;
	uint32_t y;
	if (row0 + rowlen > fb->stride)
		rowlen = fb->stride - row0;
	for (y = 0; y < fb->yres; y++)
		memset(p + (size_t)y * fb->stride + row0, fill, rowlen);
}

static int load_palette(pl_fbdev *fb, pl_format format)
{
	uint16_t r[256], g[256], b[256];
	struct fb_cmap cm;
	unsigned i;

	memset(&cm, 0, sizeof cm);
	cm.start = 0;
	cm.len = 256;
	cm.red = fb->saved_cmap_[0];
	cm.green = fb->saved_cmap_[1];
	cm.blue = fb->saved_cmap_[2];
	fb->cmap_saved_ = ioctl(fb->fd_, FBIOGETCMAP, &cm) == 0;
	for (i = 0; i < 256; i++) {
		if (format == PL_FMT_GRAY8) {
			r[i] = g[i] = b[i] = (uint16_t)(i * 257u);
		} else {
			r[i] = pl_fbdev_rgb332_entry(i, 0);
			g[i] = pl_fbdev_rgb332_entry(i, 1);
			b[i] = pl_fbdev_rgb332_entry(i, 2);
		}
	}
	cm.red = r;
	cm.green = g;
	cm.blue = b;
	if (ioctl(fb->fd_, FBIOPUTCMAP, &cm) != 0) {
		fb->cmap_saved_ = 0;
		return fail(fb, PL_ERR_UNSUPPORTED, "fbdev: pseudocolour needs a palette, FBIOPUTCMAP: %s",
		            strerror(errno));
	}
	return 0;
}

/* Tries to get two pages and a working pan; fills fb->double_buffered. */
static int setup_double(pl_fbdev *fb, const pl_fbdev_config *c, struct fb_var_screeninfo *v,
                        struct fb_fix_screeninfo *f)
{
	struct fb_var_screeninfo t;

	fb->double_buffered = 0;
	if (c->double_buffer == PL_FBDEV_OFF)
		return 0;
	if (v->yres_virtual < 2 * v->yres) {
		t = *v;
		t.yres_virtual = 2 * v->yres;
		t.yoffset = 0;
		t.activate = FB_ACTIVATE_NOW;
		if ((uint64_t)f->line_length * t.yres_virtual <= f->smem_len &&
		    ioctl(fb->fd_, FBIOPUT_VSCREENINFO, &t) == 0) {
			fb->var_changed_ = 1;
			if (read_info(fb, v, f) != 0)
				return PL_ERR_DEVICE;
		}
	}
	if (v->yres_virtual >= 2 * v->yres && (f->ypanstep != 0 || f->ywrapstep != 0) &&
	    v->yoffset == 0) {
		t = *v;
		t.yoffset = v->yres;
		t.vmode &= ~(uint32_t)FB_VMODE_YWRAP;
		if (ioctl(fb->fd_, FBIOPAN_DISPLAY, &t) == 0) {
			fb->pan_changed_ = 1;
			t.yoffset = 0;
			if (ioctl(fb->fd_, FBIOPAN_DISPLAY, &t) == 0)
				fb->double_buffered = 1;
		}
	}
	if (!fb->double_buffered && c->double_buffer == PL_FBDEV_ON)
		return fail(fb, PL_ERR_UNSUPPORTED,
		            "fbdev: double buffering needs yres_virtual >= 2 * yres and a working "
		            "FBIOPAN_DISPLAY; the driver gives yres %u, yres_virtual %u, ypanstep %u",
		            (unsigned)v->yres, (unsigned)v->yres_virtual, (unsigned)f->ypanstep);
	return 0;
}

int pl_fbdev_open(pl_fbdev *fb, const pl_fbdev_config *cin)
{
	pl_fbdev_config c;
	struct fb_var_screeninfo v;
	struct fb_fix_screeninfo f;
	pl_fbdev_layout_in li;
	pl_fbdev_layout lo;
	const char *dev;
	long pg;
	int err;

	memset(fb, 0, sizeof *fb);
	fb->fd_ = -1;
	if (cin) c = *cin; else pl_fbdev_config_default(&c);
	dev = c.device ? c.device : "/dev/fb0";
	if (c.rotate != 0 && c.rotate != 90 && c.rotate != 180 && c.rotate != 270)
		return fail(fb, PL_ERR_ARG, "fbdev: rotation %d is not 0, 90, 180 or 270", c.rotate);
	fb->rotate = c.rotate;
	fb->stop_ = c.stop;
	fb->vsync_timeout_ms_ = c.vsync_timeout_ms > 0 ? c.vsync_timeout_ms : 100;

	fb->fd_ = open(dev, O_RDWR | O_CLOEXEC);
	if (fb->fd_ < 0) {
		int e = errno;
		return fail(fb, errno_err(e), "fbdev: %s: %s", dev, strerror(e));
	}
	fb->open_ = 1;
	if ((err = read_info(fb, &v, &f)) != 0)
		goto out;
	memcpy(fb->saved_var_, &v, sizeof v);
	fb->open_yoffset_ = v.yoffset;

	if (c.bpp != 0 && c.bpp != v.bits_per_pixel) {
		struct fb_var_screeninfo t = v;
		t.bits_per_pixel = c.bpp;
		t.activate = FB_ACTIVATE_NOW;
		if (ioctl(fb->fd_, FBIOPUT_VSCREENINFO, &t) != 0) {
			err = fail(fb, PL_ERR_UNSUPPORTED, "fbdev: %s: the driver refuses %u bpp (%s)",
			           dev, c.bpp, strerror(errno));
			goto out;
		}
		fb->var_changed_ = 1;
		if ((err = read_info(fb, &v, &f)) != 0)
			goto out;
		if (v.bits_per_pixel != c.bpp)
			snprintf(fb->msg, sizeof fb->msg, "fbdev: %s: asked for %u bpp, the driver kept %u",
			         dev, c.bpp, (unsigned)v.bits_per_pixel);
	}

	memset(&li, 0, sizeof li);
	li.type = f.type; li.visual = f.visual; li.bpp = v.bits_per_pixel;
	li.grayscale = v.grayscale; li.nonstd = v.nonstd;
	li.r_off = v.red.offset; li.r_len = v.red.length;
	li.g_off = v.green.offset; li.g_len = v.green.length;
	li.b_off = v.blue.offset; li.b_len = v.blue.length;
	{
		char why[200];
		if ((err = pl_fbdev_layout_derive(&li, &lo, why, sizeof why)) != 0) {
			fail(fb, err, "fbdev: %s (%.16s): %s", dev, f.id, why);
			goto out;
		}
	}
	fb->format = lo.format;
	fb->invert_ = lo.invert;
	memcpy(fb->id, f.id, 16);
	fb->id[16] = '\0';

	if (lo.palette && (err = load_palette(fb, lo.format)) != 0)
		goto out;
	if ((err = setup_double(fb, &c, &v, &f)) != 0)
		goto out;

	fb->bpp = v.bits_per_pixel;
	fb->xres = v.xres; fb->yres = v.yres;
	fb->xres_virtual = v.xres_virtual; fb->yres_virtual = v.yres_virtual;
	fb->xoffset = v.xoffset; fb->yoffset = fb->double_buffered ? 0 : v.yoffset;
	fb->stride = f.line_length;
	fb->smem_len_ = f.smem_len;
	if (fb->xres == 0 || fb->yres == 0 || fb->stride == 0 || fb->xres > 16384 || fb->yres > 16384) {
		err = fail(fb, PL_ERR_UNSUPPORTED, "fbdev: %s: unusable geometry %ux%u, line_length %u",
		           dev, (unsigned)fb->xres, (unsigned)fb->yres, (unsigned)fb->stride);
		goto out;
	}
	if (!pages_fit(fb, fb->double_buffered ? 2u : 1u)) {
		if (fb->double_buffered && pages_fit(fb, 1u)) {
			fb->double_buffered = 0;
		} else {
			err = fail(fb, PL_ERR_UNSUPPORTED,
			           "fbdev: %s: visible area (%u+%u rows of %zu bytes) beyond smem_len %zu",
			           dev, (unsigned)fb->yoffset, (unsigned)fb->yres, fb->stride, fb->smem_len_);
			goto out;
		}
	}
	pg = sysconf(_SC_PAGESIZE);
	if (pg <= 0)
		pg = 4096;
	fb->map_off_ = (size_t)(f.smem_start & (unsigned long)(pg - 1));
	fb->map_len_ = (fb->map_off_ + fb->smem_len_ + (size_t)pg - 1) & ~((size_t)pg - 1);
	fb->map_ = mmap(NULL, fb->map_len_, PROT_READ | PROT_WRITE, MAP_SHARED, fb->fd_, 0);
	if (fb->map_ == MAP_FAILED) {
		int e = errno;
		fb->map_ = NULL;
		err = fail(fb, errno_err(e), "fbdev: %s: mmap of %zu bytes: %s", dev, fb->map_len_, strerror(e));
		goto out;
	}
	fb->width = (int32_t)(fb->rotate % 180 ? fb->yres : fb->xres);
	fb->height = (int32_t)(fb->rotate % 180 ? fb->xres : fb->yres);
	fb->vsync = c.vsync != 0;

	if (c.console != PL_FBDEV_OFF) {
		char keep[sizeof fb->msg];
		memcpy(keep, fb->msg, sizeof keep);
		err = con_acquire(fb, &c);
		if (err != 0 && c.console == PL_FBDEV_ON)
			goto out;
		if (err != 0) {   /* AUTO: go on without, but say so */
			char why[sizeof fb->msg];
			memcpy(why, fb->msg, sizeof why);
			snprintf(fb->msg, sizeof fb->msg, "%.200s (console left in text mode)", why);
			err = 0;
		} else {
			memcpy(fb->msg, keep, sizeof keep);
		}
	}
	if (c.clear) {
		clear_page(fb, 0);
		if (fb->double_buffered)
			clear_page(fb, 1);
	}
	fb->page_ = 0;
	return 0;
out:
	{
		char keep[sizeof fb->msg];
		memcpy(keep, fb->msg, sizeof keep);
		pl_fbdev_close(fb);
		memcpy(fb->msg, keep, sizeof keep);
	}
	return err;
}

int pl_fbdev_close(pl_fbdev *fb)
{
	int err = 0;

	vsync_stop(fb);
	if (fb->map_) {
		munmap(fb->map_, fb->map_len_);
		fb->map_ = NULL;
	}
	if (fb->open_) {
		struct fb_var_screeninfo *sv = saved_var(fb);
		if (fb->var_changed_) {
			struct fb_var_screeninfo t = *sv;
			t.activate = FB_ACTIVATE_NOW;
			if (ioctl(fb->fd_, FBIOPUT_VSCREENINFO, &t) != 0 && !err)
				err = fail(fb, PL_ERR_DEVICE, "fbdev: restoring the mode: %s", strerror(errno));
		} else if (fb->pan_changed_) {
			struct fb_var_screeninfo t = *sv;
			t.yoffset = fb->open_yoffset_;
			(void)ioctl(fb->fd_, FBIOPAN_DISPLAY, &t);
		}
		if (fb->cmap_saved_) {
			struct fb_cmap cm;
			memset(&cm, 0, sizeof cm);
			cm.len = 256;
			cm.red = fb->saved_cmap_[0];
			cm.green = fb->saved_cmap_[1];
			cm.blue = fb->saved_cmap_[2];
			(void)ioctl(fb->fd_, FBIOPUTCMAP, &cm);
		}
		close(fb->fd_);
	}
	fb->open_ = 0;
	fb->fd_ = -1;
	fb->var_changed_ = fb->pan_changed_ = fb->cmap_saved_ = 0;
	{
		int e = con_release(fb);
		if (!err)
			err = e;
	}
	return err;
}

/* ---- the port ------------------------------------------------------------------------------ */

static int fb_frame_begin(void *ctx, const pl_frame_info *fi)
{
	pl_fbdev *fb = ctx;
	if (!fb->map_)
		return fail(fb, PL_ERR_ARG, "fbdev: the device is not open");
	if (fi->format != fb->format)
		return fail(fb, PL_ERR_ARG, "fbdev: frame in %s, the frame buffer takes %s",
		            pl_format_name(fi->format) ? pl_format_name(fi->format) : "?",
		            pl_format_name(fb->format));
	if (fi->width <= 0 || fi->height <= 0 || fi->width > fb->width || fi->height > fb->height)
		return fail(fb, PL_ERR_ARG, "fbdev: frame %dx%d does not fit the screen %dx%d",
		            (int)fi->width, (int)fi->height, (int)fb->width, (int)fb->height);
	fb->fw_ = fi->width;
	fb->fh_ = fi->height;
	return 0;
}

static inline uint8_t *page_base(pl_fbdev *fb)
{
	uint32_t page = fb->double_buffered ? (uint32_t)(1 - fb->page_) : 0u;
	return fb->map_ + fb->map_off_ + ((size_t)fb->yoffset + (size_t)page * fb->yres) * fb->stride;
}

static int fb_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	pl_fbdev *fb = ctx;
	uint8_t *base;
	uint32_t w, x;

	if (fb->stop_ && *fb->stop_)
		return fail(fb, PL_ERR_INTR, "fbdev: interrupted");
	if (!fb->map_ || y < 0 || y >= fb->fh_)
		return fail(fb, PL_ERR_ARG, "fbdev: line %d outside the frame", (int)y);
	w = (uint32_t)fb->fw_;
	if (nbytes < pl_format_line_bytes(fb->format, fb->fw_))
		return fail(fb, PL_ERR_ARG, "fbdev: short line (%zu bytes)", nbytes);
	base = page_base(fb);

	if (fb->bpp >= 8) {
		size_t bpp = fb->bpp / 8;
		if (fb->rotate == 0) {
			memcpy(base + (size_t)y * fb->stride + (size_t)fb->xoffset * bpp, px, (size_t)w * bpp);
			return 0;
		}
		for (x = 0; x < w; x++) {
			uint32_t qx, qy;
			pl_fbdev_rotate_xy(fb->rotate, fb->xres, fb->yres, x, (uint32_t)y, &qx, &qy);
			memcpy(base + (size_t)qy * fb->stride + (size_t)(fb->xoffset + qx) * bpp,
			       px + (size_t)x * bpp, bpp);
		}
		return 0;
	}
	/* 1 bpp: MSB is the leftmost pixel, both in the line and on the screen. */
	for (x = 0; x < w; x++) {
		uint32_t qx, qy, bit;
		unsigned v = ((unsigned)px[x >> 3] >> (7u - (x & 7u))) & 1u;
		uint8_t *b;
		pl_fbdev_rotate_xy(fb->rotate, fb->xres, fb->yres, x, (uint32_t)y, &qx, &qy);
		bit = fb->xoffset + qx;
		b = base + (size_t)qy * fb->stride + bit / 8u;
		if (fb->invert_)
			v ^= 1u;
		if (v)
			*b = (uint8_t)(*b | (0x80u >> (bit & 7u)));
		else
			*b = (uint8_t)(*b & ~(0x80u >> (bit & 7u)));
	}
	return 0;
}

static int fb_frame_end(void *ctx)
{
	pl_fbdev *fb = ctx;
	if (!fb->map_)
		return fail(fb, PL_ERR_ARG, "fbdev: the device is not open");
	vsync_wait(fb);
	if (fb->double_buffered) {
		struct fb_var_screeninfo t;
		int next = 1 - fb->page_;
		memcpy(&t, fb->saved_var_, sizeof t);
		if (ioctl(fb->fd_, FBIOGET_VSCREENINFO, &t) != 0)
			return fail(fb, errno_err(errno), "fbdev: FBIOGET_VSCREENINFO: %s", strerror(errno));
		t.xoffset = fb->xoffset;
		t.yoffset = (uint32_t)next * fb->yres;
		t.vmode &= ~(uint32_t)FB_VMODE_YWRAP;
		if (ioctl(fb->fd_, FBIOPAN_DISPLAY, &t) != 0) {
			int e = errno;
			/* Show this frame on the visible page from now on. */
			fb->double_buffered = 0;
			return fail(fb, errno_err(e), "fbdev: FBIOPAN_DISPLAY: %s (double buffering off)",
			            strerror(e));
		}
		fb->pan_changed_ = 1;
		fb->page_ = next;
	}
	/* Deferred-I/O drivers flush now; others say EINVAL, which is fine. */
	if (fsync(fb->fd_) != 0 && errno != EINVAL && errno != EROFS && errno != ENOTSUP)
		return fail(fb, errno_err(errno), "fbdev: fsync: %s", strerror(errno));
	fb->frames++;
	return 0;
}

static const pl_port_ops fbdev_ops = {
	fb_frame_begin, fb_line, NULL, NULL, fb_frame_end
};

void pl_fbdev_port(pl_fbdev *fb, pl_order order, pl_port *port)
{
	memset(port, 0, sizeof *port);
	port->ops = &fbdev_ops;
	port->ctx = fb;
	port->format = fb->format;
	port->order = order;
	port->line_buffers = 1;
}
