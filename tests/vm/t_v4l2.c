/* Guest tests of ports/v4l2 against vivid: what the port writes to vivid's output
** comes back on vivid's capture node ("Loop Video"), where this test reads it
** with its own capture code and compares it with the memory render; then the
** same through plrender --port v4l2:... (compared with plrender's own -o).
**   v4l2   (no arguments: finds the vivid nodes itself)
*/
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/time.h>
#include <signal.h>
#include <sys/wait.h>
#include <linux/videodev2.h>
#include "patchline.h"
#include "patchline/v4l2.h"
#include "frames.h"
#include "vmlink.h"
#include "plvm.h"

/* ---- the test's own capture side ------------------------------------------------- */

typedef struct cap {
	int fd, mplane;
	uint32_t type, nbuf, bpl, w, h;
	uint8_t *map[4];
	size_t len[4];
} cap;

static int find_ctrl_set(const char *dev, const char *name, int value)
{
	struct v4l2_queryctrl q;
	int fd = open(dev, O_RDWR), ok = 0;
	if (fd < 0)
		return 0;
	memset(&q, 0, sizeof q);
	q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
	while (ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
		if (strcmp((const char *)q.name, name) == 0) {
			struct v4l2_control c;
			c.id = q.id;
			c.value = value;
			ok = ioctl(fd, VIDIOC_S_CTRL, &c) == 0;
			break;
		}
		q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
	}
	close(fd);
	return ok;
}

static void cap_close(cap *c)
{
	uint32_t i, t = c->type;
	if (c->fd < 0)
		return;
	ioctl(c->fd, VIDIOC_STREAMOFF, &t);
	for (i = 0; i < c->nbuf; i++)
		if (c->map[i])
			munmap(c->map[i], c->len[i]);
	close(c->fd);
	c->fd = -1;
}

static void cap_buf(const cap *c, struct v4l2_buffer *b, struct v4l2_plane *p, uint32_t i)
{
	memset(b, 0, sizeof *b);
	b->type = c->type;
	b->memory = V4L2_MEMORY_MMAP;
	b->index = i;
	if (c->mplane) {
		memset(p, 0, sizeof *p);
		b->m.planes = p;
		b->length = 1;
	}
}

/* The capture's crop and compose outlive file handles too (see ports/v4l2's
** reset_selection()): after an ALTERNATE capture (720x240 per field) vivid kept
** a field-sized rectangle for a 720x480 INTERLACED format and scaled what it
** looped. Back to the defaults, read back and logged on a mismatch. */
static void cap_reset_selection(int fd, const char *dev)
{
	static const uint32_t tgt[2][2] = {
		{ V4L2_SEL_TGT_CROP_DEFAULT, V4L2_SEL_TGT_CROP },
		{ V4L2_SEL_TGT_COMPOSE_DEFAULT, V4L2_SEL_TGT_COMPOSE },
	};
	struct v4l2_selection s, d;
	unsigned i;
	for (i = 0; i < 2; i++) {
		memset(&d, 0, sizeof d);
		d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;   /* single-planar type, also for MPLANE */
		d.target = tgt[i][0];
		if (ioctl(fd, VIDIOC_G_SELECTION, &d) != 0)
			continue;
		s = d;
		s.target = tgt[i][1];
		if (ioctl(fd, VIDIOC_G_SELECTION, &s) == 0 && (s.r.width != d.r.width || s.r.height != d.r.height))
			vm_log("capture %s: %s was %ux%u, the default %ux%u: reset", dev, i ? "compose" : "crop",
			       s.r.width, s.r.height, d.r.width, d.r.height);
		s = d;
		s.target = tgt[i][1];
		ioctl(fd, VIDIOC_S_SELECTION, &s);
		s.r.width = 0;
		if (ioctl(fd, VIDIOC_G_SELECTION, &s) == 0 && (s.r.width != d.r.width || s.r.height != d.r.height ||
		                                              s.r.left != d.r.left || s.r.top != d.r.top))
			vm_log("capture %s: %s %ux%u, not the default %ux%u", dev, i ? "compose" : "crop",
			       s.r.width, s.r.height, d.r.width, d.r.height);
	}
}

/* Capture node `dev`, input, standard (0 = none), format like the output's. */
static int cap_open(cap *c, const char *dev, int input, v4l2_std_id std, uint32_t fourcc,
                    uint32_t w, uint32_t h, uint32_t field)
{
	struct v4l2_capability vc;
	struct v4l2_format f;
	struct v4l2_requestbuffers rb;
	uint32_t i, caps;

	memset(c, 0, sizeof *c);
	c->fd = open(dev, O_RDWR | O_NONBLOCK);
	if (c->fd < 0 || ioctl(c->fd, VIDIOC_QUERYCAP, &vc) != 0)
		return vm_check(0, "capture %s: %s", dev, strerror(errno)), -1;
	caps = (vc.capabilities & V4L2_CAP_DEVICE_CAPS) ? vc.device_caps : vc.capabilities;
	c->mplane = !(caps & V4L2_CAP_VIDEO_CAPTURE);
	c->type = c->mplane ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (ioctl(c->fd, VIDIOC_S_INPUT, &input) != 0)
		return vm_check(0, "capture S_INPUT %d: %s", input, strerror(errno)), -1;
	if (std && ioctl(c->fd, VIDIOC_S_STD, &std) != 0)
		return vm_check(0, "capture S_STD: %s", strerror(errno)), -1;
	memset(&f, 0, sizeof f);
	f.type = c->type;
	if (c->mplane) {
		f.fmt.pix_mp.width = w; f.fmt.pix_mp.height = h;
		f.fmt.pix_mp.pixelformat = fourcc; f.fmt.pix_mp.field = field;
		f.fmt.pix_mp.num_planes = 1;
	} else {
		f.fmt.pix.width = w; f.fmt.pix.height = h;
		f.fmt.pix.pixelformat = fourcc; f.fmt.pix.field = field;
	}
	if (ioctl(c->fd, VIDIOC_S_FMT, &f) != 0)
		return vm_check(0, "capture S_FMT: %s", strerror(errno)), -1;
	cap_reset_selection(c->fd, dev);
	c->w = c->mplane ? f.fmt.pix_mp.width : f.fmt.pix.width;
	c->h = c->mplane ? f.fmt.pix_mp.height : f.fmt.pix.height;
	c->bpl = c->mplane ? f.fmt.pix_mp.plane_fmt[0].bytesperline : f.fmt.pix.bytesperline;
	if (c->w != w || c->h != h || (c->mplane ? f.fmt.pix_mp.field : f.fmt.pix.field) != field ||
	    (c->mplane ? f.fmt.pix_mp.pixelformat : f.fmt.pix.pixelformat) != fourcc)
		return vm_check(0, "capture format %ux%u field %u not taken as asked (%ux%u)",
		                (unsigned)w, (unsigned)h, (unsigned)field, (unsigned)c->w, (unsigned)c->h), -1;
	memset(&rb, 0, sizeof rb);
	rb.count = 4;
	rb.type = c->type;
	rb.memory = V4L2_MEMORY_MMAP;
	if (ioctl(c->fd, VIDIOC_REQBUFS, &rb) != 0 || rb.count < 2 || rb.count > 4)
		return vm_check(0, "capture REQBUFS: %s", strerror(errno)), -1;
	c->nbuf = rb.count;
	for (i = 0; i < c->nbuf; i++) {
		struct v4l2_buffer b;
		struct v4l2_plane p;
		cap_buf(c, &b, &p, i);
		if (ioctl(c->fd, VIDIOC_QUERYBUF, &b) != 0)
			return vm_check(0, "capture QUERYBUF: %s", strerror(errno)), -1;
		c->len[i] = c->mplane ? p.length : b.length;
		c->map[i] = mmap(NULL, c->len[i], PROT_READ | PROT_WRITE, MAP_SHARED, c->fd,
		                 (off_t)(c->mplane ? p.m.mem_offset : b.m.offset));
		if (c->map[i] == MAP_FAILED) {
			c->map[i] = NULL;
			return vm_check(0, "capture mmap: %s", strerror(errno)), -1;
		}
		if (ioctl(c->fd, VIDIOC_QBUF, &b) != 0)
			return vm_check(0, "capture QBUF: %s", strerror(errno)), -1;
	}
	{
		uint32_t t = c->type;
		if (ioctl(c->fd, VIDIOC_STREAMON, &t) != 0)
			return vm_check(0, "capture STREAMON: %s", strerror(errno)), -1;
	}
	return 0;
}

/* Next captured buffer within timeout_ms: its index and field, or -1. */
static int cap_next(cap *c, int timeout_ms, uint32_t *field)
{
	struct v4l2_buffer b;
	struct v4l2_plane p;
	struct pollfd pf;
	cap_buf(c, &b, &p, 0);
	if (ioctl(c->fd, VIDIOC_DQBUF, &b) != 0) {
		pf.fd = c->fd;
		pf.events = POLLIN;
		pf.revents = 0;
		if (poll(&pf, 1, timeout_ms) <= 0)
			return -1;
		cap_buf(c, &b, &p, 0);
		if (ioctl(c->fd, VIDIOC_DQBUF, &b) != 0)
			return -1;
	}
	*field = b.field;
	return (int)b.index;
}

static void cap_requeue(cap *c, int i)
{
	struct v4l2_buffer b;
	struct v4l2_plane p;
	cap_buf(c, &b, &p, (uint32_t)i);
	ioctl(c->fd, VIDIOC_QBUF, &b);
}

/* Rows first, first + step, ... of the reference equal the buffer's rows? */
static int rows_equal(const uint8_t *buf, size_t bpl, const uint8_t *ref, size_t lb,
                      int32_t first, int32_t step, int32_t n)
{
	int32_t r;
	for (r = 0; r < n; r++)
		if (memcmp(buf + (size_t)r * bpl, ref + (size_t)(first + r * step) * lb, lb) != 0)
			return 0;
	return 1;
}

/* ---- the cases ------------------------------------------------------------------------- */

typedef struct vnodes { char cap[32], out[32]; } vnodes;

static const char *std_name(v4l2_std_id s)
{
	return s == V4L2_STD_NTSC_M ? "NTSC" : s == V4L2_STD_PAL ? "PAL" : "-";
}

static void loop_case(const vnodes *n, int io, v4l2_std_id std, pl_format fmt, pl_v4l2_field field,
                      int32_t w, int32_t h, const char *spec)
{
	pl_v4l2_config c;
	pl_v4l2 v;
	pl_port port;
	cap k;
	char msg[256], what[160];
	uint8_t *ref;
	size_t lb;
	int err, ok = 0, alt = field == PL_V4L2_FIELD_ALTERNATE, top_ok = 0, bot_ok = 0, i;
	long end;

	snprintf(what, sizeof what, "%s %s %s %dx%d %s", io ? "HDMI" : "S-Video", std_name(std),
	         pl_format_name(fmt), (int)w, (int)h, pl_v4l2_field_name(field));
	pl_v4l2_config_default(&c);
	c.device = n->out;
	c.output = io;
	c.format = fmt;
	c.field = field;
	c.width = w;
	c.height = h;
	c.std = std == V4L2_STD_NTSC_M ? PL_V4L2_STD_NTSC : std == V4L2_STD_PAL ? PL_V4L2_STD_PAL
	                                                                       : PL_V4L2_STD_KEEP;
	err = pl_v4l2_open(&v, &c);
	if (!vm_check(err == 0, "%s: open %s: %s", what, n->out, err ? v.msg : "ok"))
		return;
	vm_check(v.width == w && v.height == h, "%s: size kept (%dx%d)", what, (int)v.width, (int)v.height);
	if (std == V4L2_STD_NTSC_M && field != PL_V4L2_FIELD_NONE)
		vm_check(v.bottom_first && (field == PL_V4L2_FIELD_INTERLACED_TB || v.order == PL_ORDER_INTERLACED_BOTTOM),
		         "%s: NTSC: the bottom field goes first (order %d)", what, (int)v.order);
	if (std == V4L2_STD_PAL && field == PL_V4L2_FIELD_ALTERNATE)
		vm_check(!v.bottom_first && v.order == PL_ORDER_INTERLACED, "%s: PAL: the top field goes first", what);
	lb = pl_format_line_bytes(fmt, w);
	ref = calloc((size_t)h, lb);
	if (!ref || vm_frame_image(spec, fmt, w, h, ref, lb, msg, sizeof msg) != 0) {
		vm_check(0, "%s: reference: %s", what, msg);
		free(ref);
		pl_v4l2_close(&v);
		return;
	}
	pl_v4l2_port(&v, &port);
	if (cap_open(&k, n->cap, io, std, v.fourcc, (uint32_t)w, (uint32_t)(alt ? h / 2 : h), v.v4l2_field) != 0) {
		cap_close(&k);
		pl_v4l2_close(&v);
		free(ref);
		return;
	}
	err = vm_frame_send(spec, &port, w, h, msg, sizeof msg);
	vm_check(err == 0, "%s: frame through the port: %s", what, err ? v.msg : "ok");
	end = vm_ms() + 30000;   /* returns as soon as both sides match */
	for (i = 0; err == 0 && vm_ms() < end && !ok; i++) {
		uint32_t fl;
		int b = cap_next(&k, 100, &fl);
		if (b >= 0) {
			if (!alt) {
				ok = rows_equal(k.map[b], k.bpl, ref, lb, 0, 1, h);
			} else if (fl == V4L2_FIELD_TOP) {
				top_ok |= rows_equal(k.map[b], k.bpl, ref, lb, 0, 2, h / 2);
			} else if (fl == V4L2_FIELD_BOTTOM) {
				bot_ok |= rows_equal(k.map[b], k.bpl, ref, lb, 1, 2, h / 2);
			}
			cap_requeue(&k, b);
			ok = ok || (top_ok && bot_ok);
		}
		/* ALTERNATE: keep both fields flowing while capturing. */
		if (alt && !ok && (err = vm_frame_send(spec, &port, w, h, msg, sizeof msg)) != 0)
			vm_check(0, "%s: frame %d: %s", what, i, v.msg);
	}
	if (alt)
		vm_check(top_ok && bot_ok, "%s: vivid captured the TOP field (%s) and the BOTTOM field (%s) "
		         "as the port flagged them, equal to the memory render", what,
		         top_ok ? "equal" : "not seen", bot_ok ? "equal" : "not seen");
	else
		vm_check(ok, "%s: vivid's capture of what the port wrote equals the memory render", what);
	cap_close(&k);
	err = pl_v4l2_close(&v);
	vm_check(err == 0, "%s: close: %s", what, err ? v.msg : "ok");
	free(ref);
}

/* SEQ_TB: vivid accepts it but does not loop it; check the buffer the port queued. */
static void seq_case(const vnodes *n, pl_v4l2_field field, int32_t w, int32_t h)
{
	pl_v4l2_config c;
	pl_v4l2 v;
	pl_port port;
	char msg[256];
	const uint8_t *buf;
	uint8_t *ref;
	size_t lb, len = 0;
	int32_t first = field == PL_V4L2_FIELD_SEQ_TB ? (h + 1) / 2 : h / 2;
	int err, ok;

	pl_v4l2_config_default(&c);
	c.device = n->out;
	c.output = 0;
	c.format = PL_FMT_YUYV;
	c.field = field;
	c.width = w;
	c.height = h;
	c.std = PL_V4L2_STD_NTSC;
	err = pl_v4l2_open(&v, &c);
	if (!vm_check(err == 0, "%s: vivid accepts it: %s", pl_v4l2_field_name(field), err ? v.msg : "ok"))
		return;
	lb = pl_format_line_bytes(c.format, w);
	ref = calloc((size_t)h, lb);
	pl_v4l2_port(&v, &port);
	err = vm_frame_send("pattern:5", &port, w, h, msg, sizeof msg);
	buf = pl_v4l2_last_buffer(&v, &len);
	ok = err == 0 && buf && ref && vm_frame_image("pattern:5", c.format, w, h, ref, lb, msg, sizeof msg) == 0;
	if (ok && field == PL_V4L2_FIELD_SEQ_TB)
		ok = rows_equal(buf, v.bytesperline, ref, lb, 0, 2, first) &&
		     rows_equal(buf + (size_t)first * v.bytesperline, v.bytesperline, ref, lb, 1, 2, h - first);
	else if (ok)
		ok = rows_equal(buf, v.bytesperline, ref, lb, 1, 2, first) &&
		     rows_equal(buf + (size_t)first * v.bytesperline, v.bytesperline, ref, lb, 0, 2, h - first);
	vm_check(ok, "%s: the queued buffer holds the %s field's rows, then the other's", pl_v4l2_field_name(field),
	         field == PL_V4L2_FIELD_SEQ_TB ? "top" : "bottom");
	free(ref);
	pl_v4l2_close(&v);
}

static void refusal_cases(const vnodes *n)
{
	pl_v4l2_config c;
	pl_v4l2 v;
	int err;

	pl_v4l2_config_default(&c);
	c.device = n->out;
	c.output = 1;                      /* HDMI: progressive only */
	c.field = PL_V4L2_FIELD_INTERLACED;
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_UNSUPPORTED && strstr(v.msg, "offered NONE"),
	         "HDMI refuses INTERLACED, saying what it offered: %s", v.msg);
	c.field = PL_V4L2_FIELD_NONE;
	c.std = PL_V4L2_STD_PAL;
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_UNSUPPORTED, "PAL on an HDMI output is refused: %s", v.msg);
	c.std = PL_V4L2_STD_KEEP;
	c.device = n->cap;
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_UNSUPPORTED, "a capture node is refused: %s", v.msg);
	c.device = "/dev/video99";
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_NODEV, "a missing device gives PL_ERR_NODEV: %s", v.msg);
	c.device = "/dev/null";
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_UNSUPPORTED, "/dev/null is not a V4L2 device: %s", v.msg);
	c.device = n->out;
	c.output = 7;
	err = pl_v4l2_open(&v, &c);
	vm_check(err == PL_ERR_ARG, "a missing output index is refused: %s", v.msg);
}

/* vivid nodes of instance `inst` ("platform:vivid-00N"). */
static int find_nodes(int inst, vnodes *n)
{
	char bus[32];
	int i, found = 0;
	snprintf(bus, sizeof bus, "platform:vivid-%03d", inst);
	n->cap[0] = n->out[0] = '\0';
	for (i = 0; i < 16; i++) {
		struct v4l2_capability vc;
		char dev[32];
		int fd;
		uint32_t caps;
		snprintf(dev, sizeof dev, "/dev/video%d", i);
		fd = open(dev, O_RDWR | O_NONBLOCK);
		if (fd < 0)
			continue;
		if (ioctl(fd, VIDIOC_QUERYCAP, &vc) == 0 && strcmp((const char *)vc.bus_info, bus) == 0) {
			caps = (vc.capabilities & V4L2_CAP_DEVICE_CAPS) ? vc.device_caps : vc.capabilities;
			if (caps & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_CAPTURE_MPLANE))
				snprintf(n->cap, sizeof n->cap, "%s", dev), found |= 1;
			if (caps & (V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_VIDEO_OUTPUT_MPLANE))
				snprintf(n->out, sizeof n->out, "%s", dev), found |= 2;
		}
		close(fd);
	}
	return found == 3;
}

/* ---- plrender --port v4l2 ------------------------------------------------------------- */

/* The output's crop and compose rectangles (what part of the buffer goes out,
** and where), logged: they are device state that outlives a file handle. */
static void log_selection(const char *dev, const char *what, const char *when, struct v4l2_rect *crop)
{
	struct v4l2_selection c, m;
	int fd = open(dev, O_RDWR | O_NONBLOCK), okc, okm;
	if (crop)
		memset(crop, 0, sizeof *crop);
	if (fd < 0)
		return;
	memset(&c, 0, sizeof c);
	memset(&m, 0, sizeof m);
	c.type = m.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	c.target = V4L2_SEL_TGT_CROP;
	m.target = V4L2_SEL_TGT_COMPOSE;
	okc = ioctl(fd, VIDIOC_G_SELECTION, &c) == 0;
	okm = ioctl(fd, VIDIOC_G_SELECTION, &m) == 0;
	vm_log("%s: %s: output crop %s%ux%u@%d,%d compose %s%ux%u@%d,%d", what, when, okc ? "" : "(no) ",
	       c.r.width, c.r.height, c.r.left, c.r.top, okm ? "" : "(no) ", m.r.width, m.r.height, m.r.left, m.r.top);
	if (okc && crop)
		*crop = c.r;
	close(fd);
}

/* Where the rows of a captured frame that differ from the reference come from:
** logged when a --port check fails, to tell a field swap or a one-line shift
** from a stale or torn buffer. */
static void explain_rows(pl_format fmt, const uint8_t *img, size_t bpl, int32_t h,
                         const unsigned char *ref, int32_t w, const char *what)
{
	long even = 0, odd = 0, up = 0, down = 0, swap = 0, blank = 0;
	int32_t r, first = -1, last = -1;
	for (r = 0; r < h; r++) {
		const uint8_t *row = img + (size_t)r * bpl;
		if (vm_rows_differ(fmt, row, bpl, r, 1, 1, ref, w) == 0)
			continue;
		if (first < 0) first = r;
		last = r;
		if (r & 1) odd++; else even++;
		if (r > 0 && vm_rows_differ(fmt, row, bpl, r - 1, 1, 1, ref, w) == 0) up++;
		if (r + 1 < h && vm_rows_differ(fmt, row, bpl, r + 1, 1, 1, ref, w) == 0) down++;
		if ((r ^ 1) < h && vm_rows_differ(fmt, row, bpl, r ^ 1, 1, 1, ref, w) == 0) swap++;
		if (vm_rows_differ(fmt, row, bpl, 0, 1, 1, ref, w) == 0) blank++;
	}
	vm_log("%s: rows differing: %ld even, %ld odd, rows %d..%d; of them equal to the reference's "
	       "row above %ld, below %ld, other field's partner (y^1) %ld, row 0 %ld", what, even, odd,
	       (int)first, (int)last, up, down, swap, blank);
}

/* plrender ... --port v4l2:OUT[:FIELD],...: vivid's capture of what plrender sent
** equals the picture plrender writes with -o for the same options (a first run
** without --port writes the reference; the --port run writes -o too, which must
** be the same file). The capture streams before plrender opens the output, as in
** loop_case(); --repeat keeps frames coming while the capture looks. */
static void cli_case(const vnodes *n, int io, v4l2_std_id std, const char *field, pl_format fmt,
                     int32_t w, int32_t h, unsigned repeat)
{
	static char out[8192];
	char spec[200], size[32], rep[16], what[240];
	const char *fname = pl_format_name(fmt);
	int alt = strcmp(field, "alternate") == 0, ok = 0, top_ok = 0, bot_ok = 0, rc, rw = 0, rh = 0, pw = 0, ph = 0;
	struct v4l2_rect crop;
	long seen = 0, best = -1, keep_seq = -1;
	uint8_t *keep = NULL;
	uint32_t keep_field = 0;
	int gone = 0, st = 0;
	uint32_t fourcc = 0, vfield = 0;
	unsigned char *ref, *got;
	vm_child child;
	cap k;
	long end;

	snprintf(spec, sizeof spec, "v4l2:%s%s%s,output=%d,format=%s,size=%dx%d,hold=2%s", n->out, field[0] ? ":" : "", field,
	         io, fname, (int)w, (int)h, std == V4L2_STD_NTSC_M ? ",std=ntsc" : std == V4L2_STD_PAL ? ",std=pal" : "");
	snprintf(size, sizeof size, "%dx%d", (int)w, (int)h);
	snprintf(rep, sizeof rep, "%u", repeat);
	snprintf(what, sizeof what, "plrender --port %s", spec);
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--algo", "watkins", "--shade", "gouraud", "--size", size,
		                    "--format", fname, "-o", "/tmp/cli-v4l2-ref.ppm", "--no-progress", NULL };
		rc = vm_run(a, NULL, 0, 180000, out, sizeof out);
		ref = rc == 0 ? vm_ppm_load("/tmp/cli-v4l2-ref.ppm", &rw, &rh) : NULL;
		if (!vm_check(ref && rw == w && rh == h, "%s: the reference (plrender -o, no --port): status %d %s",
		              what, rc, out)) {
			free(ref);
			return;
		}
	}
	/* The capture takes the fourcc and field the port settles on for this
	** output and standard (NTSC "interlaced" may become INTERLACED_BT): open
	** the port once to learn them. */
	{
		pl_v4l2_config c;
		pl_v4l2 v;
		pl_v4l2_config_default(&c);
		c.device = n->out;
		c.output = io;
		c.format = fmt;
		c.width = w;
		c.height = h;
		if (field[0])
			pl_v4l2_field_parse(field, &c.field);
		c.std = std == V4L2_STD_NTSC_M ? PL_V4L2_STD_NTSC : std == V4L2_STD_PAL ? PL_V4L2_STD_PAL : PL_V4L2_STD_KEEP;
		log_selection(n->out, what, "before the port opens", NULL);
		if (!vm_check(pl_v4l2_open(&v, &c) == 0, "%s: the port opens: %s", what, v.msg)) {
			free(ref);
			return;
		}
		fourcc = v.fourcc;
		vfield = v.v4l2_field;
		log_selection(n->out, what, "the port open", &crop);
		pl_v4l2_close(&v);
		/* vivid has crop on its outputs: the port must have reset a stale one */
		vm_check(crop.left == 0 && crop.top == 0 && (int32_t)crop.width == w &&
		         (int32_t)crop.height == (alt ? h / 2 : h), "%s: the output's crop is the whole buffer "
		         "(%ux%u at %d,%d)", what, crop.width, crop.height, crop.left, crop.top);
	}
	if (cap_open(&k, n->cap, io, std, fourcc, (uint32_t)w, (uint32_t)(alt ? h / 2 : h), vfield) != 0) {
		cap_close(&k);
		free(ref);
		return;
	}
	{
		const char *a[] = { "/plvm/plrender", "teapot", "--algo", "watkins", "--shade", "gouraud", "--port", spec,
		                    "--format", fname, "--repeat", rep, "-o", "/tmp/cli-v4l2.ppm", "--no-progress", NULL };
		unlink("/tmp/cli-v4l2.ppm");
		if (!vm_check(vm_spawn(&child, a) == 0, "%s: started", what)) {
			cap_close(&k);
			free(ref);
			return;
		}
	}
	keep = alt ? NULL : malloc((size_t)h * k.bpl);
	end = vm_ms() + 60000;   /* bounded; returns as soon as the capture matches */
	while (!ok && vm_ms() < end) {
		uint32_t fl;
		int b = cap_next(&k, 100, &fl);
		/* Once plrender is gone (its hold over) the stream is off: a second
		** more for what vivid already captured, then stop looking. */
		if (!gone && child.pid > 0 && waitpid(child.pid, &st, WNOHANG) == child.pid) {
			gone = 1;
			end = vm_ms() + 1000;
		}
		if (b < 0)
			continue;
		seen++;
		if (!alt) {
			long d = vm_rows_differ(fmt, k.map[b], k.bpl, 0, 1, h, ref, w);
			ok = d == 0;
			if (best < 0 || d < best) {
				best = d;
				if (keep)
					memcpy(keep, k.map[b], (size_t)h * k.bpl);
				keep_field = fl;
				keep_seq = seen;
			}
		} else if (fl == V4L2_FIELD_TOP)
			top_ok |= vm_rows_differ(fmt, k.map[b], k.bpl, 0, 2, h / 2, ref, w) == 0;
		else if (fl == V4L2_FIELD_BOTTOM)
			bot_ok |= vm_rows_differ(fmt, k.map[b], k.bpl, 1, 2, h / 2, ref, w) == 0;
		cap_requeue(&k, b);
		ok = ok || (top_ok && bot_ok);
	}
	if (!ok && keep && best > 0) {
		vm_log("%s: the closest of %ld captured buffers (number %ld, field %u) differs in %ld rows",
		       what, seen, keep_seq, (unsigned)keep_field, best);
		explain_rows(fmt, keep, k.bpl, h, ref, w, what);
	}
	free(keep);
	cap_close(&k);
	if (gone) {
		/* reaped above: collect its output, the status is st's */
		ssize_t r;
		while ((r = read(child.fd, out + child.got, sizeof out - 1 - child.got)) > 0)
			child.got += (size_t)r;
		out[child.got] = '\0';
		close(child.fd);
		rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
	} else {
		rc = vm_child_wait(&child, NULL, 0, 120000, out, sizeof out);
	}
	vm_check(ok, "%s: vivid captured plrender's frame%s, equal to its -o picture (%ld buffers looked at, "
	         "fewest rows differing %ld)", what,
	         alt ? (top_ok ? (bot_ok ? " (TOP and BOTTOM fields)" : " (TOP field only)") :
	                (bot_ok ? " (BOTTOM field only)" : " (no field)")) : "", seen, best);
	got = vm_ppm_load("/tmp/cli-v4l2.ppm", &pw, &ph);
	vm_check(got && pw == w && ph == h && memcmp(got, ref, (size_t)w * (size_t)h * 3) == 0,
	         "%s: -o written too, the same picture (status %d)", what, rc);
	free(got);
	free(ref);
}

/* vivid's "Disconnect" button acts like a USB unplug: every node of the instance
** fails from then on, and comes back once all its file handles are closed. The
** port: a clear error for the frame, a clean close, and it opens again. */
static void disconnect_case(const vnodes *n)
{
	pl_v4l2_config c;
	pl_v4l2 v;
	pl_port port;
	char msg[256];
	int err;

	pl_v4l2_config_default(&c);
	c.device = n->out;
	c.output = 1;
	c.format = PL_FMT_YUYV;
	c.width = 640;
	c.height = 480;
	err = pl_v4l2_open(&v, &c);
	if (!vm_check(err == 0, "disconnect: open %s: %s", n->out, err ? v.msg : "ok"))
		return;
	pl_v4l2_port(&v, &port);
	err = vm_frame_send("pattern:1", &port, 640, 480, msg, sizeof msg);
	vm_check(err == 0, "disconnect: a frame before: %s", err ? v.msg : "ok");
	if (!vm_check(find_ctrl_set(n->out, "Disconnect", 1), "disconnect: vivid's Disconnect pressed")) {
		pl_v4l2_close(&v);
		return;
	}
	err = vm_frame_send("pattern:2", &port, 640, 480, msg, sizeof msg);
	if (err == 0)   /* the frame may have been queued before the driver noticed */
		err = vm_frame_send("pattern:3", &port, 640, 480, msg, sizeof msg);
	vm_check(err == PL_ERR_DEVICE || err == PL_ERR_NODEV, "disconnect: the device gone mid-stream is a clear "
	         "error (%d): %s", err, v.msg);
	err = pl_v4l2_close(&v);
	vm_log("disconnect: close returned %d%s%s", err, err ? ": " : "", err ? v.msg : "");
	/* All handles closed: vivid reconnects; nothing of ours was left open. */
	{
		long end = vm_ms() + 20000;
		do err = pl_v4l2_open(&v, &c); while (err != 0 && vm_ms() < end && (vm_sleep_ms(100), 1));
	}
	if (vm_check(err == 0, "disconnect: after close it opens again: %s", err ? v.msg : "ok")) {
		pl_v4l2_port(&v, &port);
		err = vm_frame_send("pattern:4", &port, 640, 480, msg, sizeof msg);
		vm_check(err == 0, "disconnect: and takes frames: %s", err ? v.msg : "ok");
		pl_v4l2_close(&v);
	}
}

/* A signal every millisecond (handler without SA_RESTART), so that the port's
** ioctls and its bounded DQBUF wait see EINTR: frames still go out. */
static volatile sig_atomic_t ticks;
static void on_tick(int sig)
{
	(void)sig;
	ticks++;
}

static void eintr_case(const vnodes *n)
{
	struct sigaction sa, old;
	struct itimerval it, off;
	pl_v4l2_config c;
	pl_v4l2 v;
	pl_port port;
	char msg[256];
	int err = 0, i;

	pl_v4l2_config_default(&c);
	c.device = n->out;
	c.output = 1;
	c.format = PL_FMT_RGB565;
	c.width = 640;
	c.height = 480;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_tick;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGALRM, &sa, &old);
	memset(&it, 0, sizeof it);
	memset(&off, 0, sizeof off);
	it.it_interval.tv_usec = 1000;
	it.it_value.tv_usec = 1000;
	ticks = 0;
	setitimer(ITIMER_REAL, &it, NULL);
	err = pl_v4l2_open(&v, &c);
	if (err == 0) {
		pl_v4l2_port(&v, &port);
		for (i = 0; i < 8 && err == 0; i++)
			err = vm_frame_send("pattern:6", &port, 640, 480, msg, sizeof msg);
		if (err == 0)
			err = pl_v4l2_close(&v);
		else
			pl_v4l2_close(&v);
	}
	setitimer(ITIMER_REAL, &off, NULL);
	sigaction(SIGALRM, &old, NULL);
	vm_check(err == 0 && ticks > 0, "EINTR: open, 8 frames and close under a signal a millisecond (%d signals): %s",
	         (int)ticks, err ? v.msg : "ok");
}

int plvm_v4l2(int argc, char **argv)
{
	vnodes n, m;
	int cli_only = argc >= 2 && strcmp(argv[1], "cli") == 0;   /* plvm.v4l2=cli: iterating */
	if (!vm_check(find_nodes(0, &n), "vivid instance 0: capture %s, output %s", n.cap, n.out))
		return 0;
	vm_check(find_ctrl_set(n.cap, "Loop Video", 1) || find_ctrl_set(n.out, "Loop Video", 1), "Loop Video on");
	vm_check(find_ctrl_set(n.cap, "OSD Text Mode", 2) || find_ctrl_set(n.out, "OSD Text Mode", 2),
	         "OSD Text Mode 2");
	if (cli_only)
		goto cli;

	/* HDMI: progressive, every format. */
	loop_case(&n, 1, 0, PL_FMT_RGB888, PL_V4L2_FIELD_NONE, 640, 480, "pattern:0");
	loop_case(&n, 1, 0, PL_FMT_YUYV, PL_V4L2_FIELD_NONE, 640, 480, "pattern:1");
	loop_case(&n, 1, 0, PL_FMT_UYVY, PL_V4L2_FIELD_NONE, 640, 480, "pattern:2");
	loop_case(&n, 1, 0, PL_FMT_RGB565, PL_V4L2_FIELD_NONE, 640, 480, "pattern:3");
	loop_case(&n, 1, 0, PL_FMT_XRGB8888, PL_V4L2_FIELD_NONE, 640, 480, "pattern:4");
	/* S-Video: interlaced in one buffer, and one buffer per field. */
	loop_case(&n, 0, V4L2_STD_NTSC_M, PL_FMT_YUYV, PL_V4L2_FIELD_INTERLACED, 720, 480, "pattern:5");
	loop_case(&n, 0, V4L2_STD_NTSC_M, PL_FMT_UYVY, PL_V4L2_FIELD_INTERLACED_BT, 720, 480, "pattern:6");
	loop_case(&n, 0, V4L2_STD_PAL, PL_FMT_RGB565, PL_V4L2_FIELD_INTERLACED, 720, 576, "pattern:7");
	loop_case(&n, 0, V4L2_STD_NTSC_M, PL_FMT_YUYV, PL_V4L2_FIELD_ALTERNATE, 720, 480, "pattern:8");
	loop_case(&n, 0, V4L2_STD_PAL, PL_FMT_XRGB8888, PL_V4L2_FIELD_ALTERNATE, 720, 576, "pattern:9");
	seq_case(&n, PL_V4L2_FIELD_SEQ_TB, 720, 480);
	seq_case(&n, PL_V4L2_FIELD_SEQ_BT, 720, 480);
	refusal_cases(&n);

	/* The multi-planar instance. */
	if (vm_check(find_nodes(1, &m), "vivid instance 1 (multi-planar): capture %s, output %s", m.cap, m.out)) {
		find_ctrl_set(m.cap, "Loop Video", 1);
		find_ctrl_set(m.cap, "OSD Text Mode", 2);
		loop_case(&m, 1, 0, PL_FMT_RGB888, PL_V4L2_FIELD_NONE, 640, 480, "pattern:3");
		loop_case(&m, 0, V4L2_STD_NTSC_M, PL_FMT_YUYV, PL_V4L2_FIELD_ALTERNATE, 720, 480, "pattern:4");
		eintr_case(&m);
		disconnect_case(&m);
	}

	/* The same through plrender's --port. */
cli:
	cli_case(&n, 1, 0, "", PL_FMT_YUYV, 640, 480, 2);
	cli_case(&n, 0, V4L2_STD_NTSC_M, "alternate", PL_FMT_YUYV, 720, 480, 4);
	cli_case(&n, 0, V4L2_STD_NTSC_M, "interlaced", PL_FMT_YUYV, 720, 480, 4);
	cli_case(&n, 0, V4L2_STD_PAL, "interlaced", PL_FMT_RGB565, 720, 576, 4);
	{
		static char out[4096];
		const char *a[] = { "/plvm/plrender", "teapot", "--size", "320x240", "--port", "", "--no-progress", NULL };
		char spec[64];
		int rc;
		snprintf(spec, sizeof spec, "v4l2:%s,output=1,size=640x480", n.out);
		a[5] = spec;
		rc = vm_run(a, NULL, 0, 60000, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "640x480"), "--port v4l2 with another --size: status %d, %s", rc, out);
		a[5] = "v4l2:/dev/video99";
		rc = vm_run(a, NULL, 0, 60000, out, sizeof out);
		vm_check(rc == 1 && strstr(out, "/dev/video99"), "--port v4l2:/dev/video99: status %d, %s", rc, out);
		snprintf(spec, sizeof spec, "v4l2:%s,output=1", n.out);
		vm_port_no_permission(spec);
	}
	return 0;
}
