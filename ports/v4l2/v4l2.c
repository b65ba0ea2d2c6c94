/* The V4L2 video-output port (include/patchline/v4l2.h).
**
** Invariants while open: fd_ >= 0 (non-blocking), nbuf buffers mapped; queued_[i]
** says whether buffer i belongs to the driver (queued and not dequeued) and a
** queued buffer is never written; cur_ is the buffer being filled (never queued)
** or -1. Every wait for the driver is a poll() with timeout_ms_.
*/
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <linux/videodev2.h>

#include "patchline.h"
#include "patchline/v4l2.h"

#if defined(__GNUC__)
static int fail(pl_v4l2 *v, int err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
#endif
static int fail(pl_v4l2 *v, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(v->msg, sizeof v->msg, fmt, ap);
	va_end(ap);
	return err;
}

static int errno_err(int e)
{
	switch (e) {
	case ENOENT: case ENXIO: return PL_ERR_NODEV;
	case ENODEV: case EIO: case EPIPE: return PL_ERR_DEVICE;
	case EACCES: case EPERM: return PL_ERR_PERM;
	case EINTR: return PL_ERR_INTR;
	case ETIMEDOUT: case EAGAIN: return PL_ERR_TIMEOUT;
	default: return PL_ERR_DEVICE;
	}
}

/* ioctl() again on EINTR: the driver has not done anything yet then. */
static int xioctl(int fd, unsigned long req, void *arg)
{
	int r;
	do r = ioctl(fd, req, arg); while (r != 0 && errno == EINTR);
	return r;
}

/* ---- names and layouts ------------------------------------------------------------ */

static const struct { pl_format f; uint32_t fourcc; } fmt_map[] = {
	{ PL_FMT_RGB565, V4L2_PIX_FMT_RGB565 },
	{ PL_FMT_XRGB8888, V4L2_PIX_FMT_XBGR32 },     /* bytes B, G, R, X */
	{ PL_FMT_XBGR8888, V4L2_PIX_FMT_RGBX32 },     /* bytes R, G, B, X */
	{ PL_FMT_RGB888, V4L2_PIX_FMT_RGB24 },
	{ PL_FMT_BGR888, V4L2_PIX_FMT_BGR24 },
	{ PL_FMT_YUYV, V4L2_PIX_FMT_YUYV },
	{ PL_FMT_UYVY, V4L2_PIX_FMT_UYVY },
	{ PL_FMT_RGB332, V4L2_PIX_FMT_RGB332 },
	{ PL_FMT_GRAY8, V4L2_PIX_FMT_GREY },
};

static const char *const field_names[] = {
	"none", "interlaced", "interlaced-tb", "interlaced-bt", "seq-tb", "seq-bt", "alternate"
};

static const uint32_t field_v4l2[] = {
	V4L2_FIELD_NONE, V4L2_FIELD_INTERLACED, V4L2_FIELD_INTERLACED_TB, V4L2_FIELD_INTERLACED_BT,
	V4L2_FIELD_SEQ_TB, V4L2_FIELD_SEQ_BT, V4L2_FIELD_ALTERNATE
};

const char *pl_v4l2_field_name(pl_v4l2_field f)
{
	return (unsigned)f < sizeof field_names / sizeof field_names[0] ? field_names[f] : NULL;
}

int pl_v4l2_field_parse(const char *name, pl_v4l2_field *f)
{
	unsigned i;
	for (i = 0; i < sizeof field_names / sizeof field_names[0]; i++)
		if (strcmp(name, field_names[i]) == 0) {
			*f = (pl_v4l2_field)i;
			return 0;
		}
	return PL_ERR_ARG;
}

static const char *v4l2_field_str(uint32_t f)
{
	switch (f) {
	case V4L2_FIELD_ANY: return "ANY";
	case V4L2_FIELD_NONE: return "NONE";
	case V4L2_FIELD_TOP: return "TOP";
	case V4L2_FIELD_BOTTOM: return "BOTTOM";
	case V4L2_FIELD_INTERLACED: return "INTERLACED";
	case V4L2_FIELD_SEQ_TB: return "SEQ_TB";
	case V4L2_FIELD_SEQ_BT: return "SEQ_BT";
	case V4L2_FIELD_ALTERNATE: return "ALTERNATE";
	case V4L2_FIELD_INTERLACED_TB: return "INTERLACED_TB";
	case V4L2_FIELD_INTERLACED_BT: return "INTERLACED_BT";
	default: return "?";
	}
}

static void fourcc_str(uint32_t f, char out[5])
{
	unsigned i;
	for (i = 0; i < 4; i++) {
		char ch = (char)((f >> (8 * i)) & 0xFFu);
		out[i] = ch >= 32 && ch < 127 ? ch : '?';
	}
	out[4] = '\0';
}

int32_t pl_v4l2_buffer_row(pl_v4l2_field field, int32_t height, int32_t y)
{
	switch (field) {
	case PL_V4L2_FIELD_SEQ_TB:   /* top field (even rows) first */
		return (y & 1) ? (height + 1) / 2 + y / 2 : y / 2;
	case PL_V4L2_FIELD_SEQ_BT:   /* bottom field (odd rows) first */
		return (y & 1) ? y / 2 : height / 2 + y / 2;
	case PL_V4L2_FIELD_ALTERNATE:
		return y / 2;
	default:
		return y;
	}
}

/* ---- open / close ------------------------------------------------------------------ */

void pl_v4l2_config_default(pl_v4l2_config *c)
{
	memset(c, 0, sizeof *c);
	c->output = -1;
	c->format = PL_FMT_YUYV;
	c->field = PL_V4L2_FIELD_NONE;
	c->std = PL_V4L2_STD_KEEP;
	c->buffers = 3;
	c->timeout_ms = 1000;
}

/* The formats the driver enumerates, for a refusal message. */
static void list_formats(pl_v4l2 *v, char *out, size_t n)
{
	struct v4l2_fmtdesc d;
	size_t used = 0;
	unsigned i;
	out[0] = '\0';
	for (i = 0; i < 64; i++) {
		char s[5];
		int k;
		memset(&d, 0, sizeof d);
		d.index = i;
		d.type = v->buftype_;
		if (xioctl(v->fd_, VIDIOC_ENUM_FMT, &d) != 0)
			break;
		fourcc_str(d.pixelformat, s);
		k = snprintf(out + used, n - used, "%s%s", i ? " " : "", s);
		if (k < 0 || (size_t)k >= n - used)
			break;
		used += (size_t)k;
	}
}

static int set_std(pl_v4l2 *v, const pl_v4l2_config *c)
{
	struct v4l2_output out;
	v4l2_std_id id = 0;
	int idx = 0;

	memset(&out, 0, sizeof out);
	if (xioctl(v->fd_, VIDIOC_G_OUTPUT, &idx) == 0) {
		out.index = (uint32_t)idx;
		if (xioctl(v->fd_, VIDIOC_ENUMOUTPUT, &out) != 0)
			memset(&out, 0, sizeof out);
	}
	if (c->std != PL_V4L2_STD_KEEP) {
		if (!(out.capabilities & V4L2_OUT_CAP_STD))
			return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: output %d (%.32s) has no TV standards "
			            "(it is not an analogue TV output); leave the standard out",
			            c->device, idx, (const char *)out.name);
		id = c->std == PL_V4L2_STD_PAL ? V4L2_STD_PAL : V4L2_STD_NTSC_M;
		if (xioctl(v->fd_, VIDIOC_S_STD, &id) != 0)
			return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: S_STD %s refused (%s); the output offers "
			            "standards 0x%llx", c->device, c->std == PL_V4L2_STD_PAL ? "PAL" : "NTSC",
			            strerror(errno), (unsigned long long)out.std);
	}
	v->bottom_first = 0;
	if ((out.capabilities & V4L2_OUT_CAP_STD) && xioctl(v->fd_, VIDIOC_G_STD, &id) == 0)
		v->bottom_first = (id & V4L2_STD_525_60) != 0;   /* NTSC sends the bottom field first */
	return 0;
}

/* Crop (the part of each buffer that goes out) and compose (where it goes on the
** display) are device state that outlives file handles, and S_FMT may only fit
** the old rectangles inside the new format: after an ALTERNATE run (crop 720x240,
** one field) vivid kept that crop for an INTERLACED 720x480 format on the same
** standard, so only the top half of each frame went out. Reset both to the
** driver's defaults. A driver without a target (ENOTTY, EINVAL) shows the whole
** buffer; one that keeps a crop other than its default is an error. */
static int reset_selection(pl_v4l2 *v, const pl_v4l2_config *c)
{
	static const uint32_t tgt[2][2] = {
		{ V4L2_SEL_TGT_CROP_DEFAULT, V4L2_SEL_TGT_CROP },
		{ V4L2_SEL_TGT_COMPOSE_DEFAULT, V4L2_SEL_TGT_COMPOSE },
	};
	struct v4l2_selection s, def;
	unsigned i;
	int have_crop = 0;

	memset(&def, 0, sizeof def);
	for (i = 0; i < 2; i++) {
		memset(&s, 0, sizeof s);
		s.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;   /* single-planar type, also for MPLANE queues */
		s.target = tgt[i][0];
		if (xioctl(v->fd_, VIDIOC_G_SELECTION, &s) != 0)
			continue;
		if (i == 0) {
			def = s;
			have_crop = 1;
		}
		s.target = tgt[i][1];
		s.flags = 0;
		(void)xioctl(v->fd_, VIDIOC_S_SELECTION, &s);   /* checked below by reading back */
	}
	if (!have_crop)
		return 0;
	memset(&s, 0, sizeof s);
	s.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	s.target = V4L2_SEL_TGT_CROP;
	if (xioctl(v->fd_, VIDIOC_G_SELECTION, &s) == 0 &&
	    (s.r.left != def.r.left || s.r.top != def.r.top || s.r.width != def.r.width ||
	     s.r.height != def.r.height))
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: the output crops the buffer to %ux%u at %d,%d "
		            "and does not take its default %ux%u at %d,%d", c->device, s.r.width, s.r.height,
		            s.r.left, s.r.top, def.r.width, def.r.height, def.r.left, def.r.top);
	return 0;
}

static int set_format(pl_v4l2 *v, const pl_v4l2_config *c, uint32_t fourcc)
{
	struct v4l2_format f;
	uint32_t want_field = field_v4l2[c->field];
	int alt = c->field == PL_V4L2_FIELD_ALTERNATE;
	int yuv = c->format == PL_FMT_YUYV || c->format == PL_FMT_UYVY;
	uint32_t w, h, got_fourcc, got_field, bpl, size;
	char a[5], b[5], list[200];

	memset(&f, 0, sizeof f);
	f.type = v->buftype_;
	if (xioctl(v->fd_, VIDIOC_G_FMT, &f) != 0)
		return fail(v, errno_err(errno), "v4l2: %s: G_FMT: %s", c->device, strerror(errno));
	if (v->mplane_) {
		w = c->width > 0 ? (uint32_t)c->width : f.fmt.pix_mp.width;
		h = c->height > 0 ? (uint32_t)c->height : f.fmt.pix_mp.height *
		    (V4L2_FIELD_HAS_T_OR_B(f.fmt.pix_mp.field) ? 2u : 1u);
		memset(&f.fmt.pix_mp, 0, sizeof f.fmt.pix_mp);
		f.fmt.pix_mp.width = w;
		f.fmt.pix_mp.height = alt ? h / 2 : h;
		f.fmt.pix_mp.pixelformat = fourcc;
		f.fmt.pix_mp.field = want_field;
		f.fmt.pix_mp.num_planes = 1;
		f.fmt.pix_mp.colorspace = yuv ? V4L2_COLORSPACE_SMPTE170M : V4L2_COLORSPACE_SRGB;
		f.fmt.pix_mp.ycbcr_enc = yuv ? V4L2_YCBCR_ENC_601 : V4L2_YCBCR_ENC_DEFAULT;
		f.fmt.pix_mp.quantization = yuv ? V4L2_QUANTIZATION_LIM_RANGE : V4L2_QUANTIZATION_FULL_RANGE;
	} else {
		w = c->width > 0 ? (uint32_t)c->width : f.fmt.pix.width;
		h = c->height > 0 ? (uint32_t)c->height : f.fmt.pix.height *
		    (V4L2_FIELD_HAS_T_OR_B(f.fmt.pix.field) ? 2u : 1u);
		memset(&f.fmt.pix, 0, sizeof f.fmt.pix);
		f.fmt.pix.width = w;
		f.fmt.pix.height = alt ? h / 2 : h;
		f.fmt.pix.pixelformat = fourcc;
		f.fmt.pix.field = want_field;
		f.fmt.pix.colorspace = yuv ? V4L2_COLORSPACE_SMPTE170M : V4L2_COLORSPACE_SRGB;
		f.fmt.pix.ycbcr_enc = yuv ? V4L2_YCBCR_ENC_601 : V4L2_YCBCR_ENC_DEFAULT;
		f.fmt.pix.quantization = yuv ? V4L2_QUANTIZATION_LIM_RANGE : V4L2_QUANTIZATION_FULL_RANGE;
	}
	if (alt && (h & 1u))
		return fail(v, PL_ERR_ARG, "v4l2: ALTERNATE needs an even frame height, not %u", (unsigned)h);
	if (xioctl(v->fd_, VIDIOC_S_FMT, &f) != 0) {
		int e = errno;
		fourcc_str(fourcc, a);
		list_formats(v, list, sizeof list);
		return fail(v, e == EBUSY ? PL_ERR_DEVICE : PL_ERR_UNSUPPORTED,
		            "v4l2: %s: S_FMT %s %ux%u field %s: %s (it offers: %s)", c->device, a,
		            (unsigned)w, (unsigned)h, v4l2_field_str(want_field), strerror(e), list);
	}
	if (v->mplane_) {
		got_fourcc = f.fmt.pix_mp.pixelformat; got_field = f.fmt.pix_mp.field;
		w = f.fmt.pix_mp.width; h = f.fmt.pix_mp.height;
		bpl = f.fmt.pix_mp.plane_fmt[0].bytesperline; size = f.fmt.pix_mp.plane_fmt[0].sizeimage;
		if (f.fmt.pix_mp.num_planes != 1)
			return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: the format has %u planes; the port "
			            "writes packed single-plane formats", c->device, f.fmt.pix_mp.num_planes);
	} else {
		got_fourcc = f.fmt.pix.pixelformat; got_field = f.fmt.pix.field;
		w = f.fmt.pix.width; h = f.fmt.pix.height;
		bpl = f.fmt.pix.bytesperline; size = f.fmt.pix.sizeimage;
	}
	if (got_fourcc != fourcc) {
		fourcc_str(fourcc, a);
		fourcc_str(got_fourcc, b);
		list_formats(v, list, sizeof list);
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: asked for %s, the driver offered %s "
		            "(it lists: %s)", c->device, a, b, list);
	}
	if (got_field != want_field)
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: asked for field order %s, the driver offered "
		            "%s at %ux%u", c->device, v4l2_field_str(want_field), v4l2_field_str(got_field),
		            (unsigned)w, (unsigned)h);
	if (w == 0 || h == 0 || w > PL_MAX_WIDTH || (alt ? 2 * h : h) > PL_MAX_HEIGHT)
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: unusable size %ux%u", c->device,
		            (unsigned)w, (unsigned)h);
	if (bpl < pl_format_line_bytes(c->format, (int32_t)w) || (uint64_t)bpl * h > size)
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s: bytesperline %u / sizeimage %u too small for "
		            "%ux%u %s", c->device, (unsigned)bpl, (unsigned)size, (unsigned)w, (unsigned)h,
		            pl_format_name(c->format));
	if (reset_selection(v, c) != 0)
		return PL_ERR_UNSUPPORTED;
	v->width = (int32_t)w;
	v->height = (int32_t)(alt ? 2 * h : h);
	v->bytesperline = bpl;
	v->sizeimage = size;
	v->fourcc = fourcc;
	v->v4l2_field = got_field;
	return 0;
}

static void fill_buf(const pl_v4l2 *v, struct v4l2_buffer *b, struct v4l2_plane *pl, uint32_t index)
{
	memset(b, 0, sizeof *b);
	b->type = v->buftype_;
	b->memory = V4L2_MEMORY_MMAP;
	b->index = index;
	if (v->mplane_) {
		memset(pl, 0, sizeof *pl);
		b->m.planes = pl;
		b->length = 1;
	}
}

static int map_buffers(pl_v4l2 *v, const pl_v4l2_config *c)
{
	struct v4l2_requestbuffers rb;
	unsigned i, want = c->buffers ? c->buffers : 3;

	if (want < 2) want = 2;
	if (want > PL_V4L2_MAX_BUFFERS) want = PL_V4L2_MAX_BUFFERS;
	memset(&rb, 0, sizeof rb);
	rb.count = want;
	rb.type = v->buftype_;
	rb.memory = V4L2_MEMORY_MMAP;
	if (xioctl(v->fd_, VIDIOC_REQBUFS, &rb) != 0)
		return fail(v, errno == EINVAL ? PL_ERR_UNSUPPORTED : errno_err(errno),
		            "v4l2: %s: REQBUFS (mmap streaming): %s", c->device, strerror(errno));
	if (rb.count < 2 || rb.count > PL_V4L2_MAX_BUFFERS)
		return fail(v, PL_ERR_DEVICE, "v4l2: %s: the driver gave %u buffers", c->device, rb.count);
	v->nbuf = rb.count;
	for (i = 0; i < v->nbuf; i++) {
		struct v4l2_buffer b;
		struct v4l2_plane pl;
		uint32_t off, len;
		void *p;
		fill_buf(v, &b, &pl, i);
		if (xioctl(v->fd_, VIDIOC_QUERYBUF, &b) != 0)
			return fail(v, errno_err(errno), "v4l2: %s: QUERYBUF: %s", c->device, strerror(errno));
		off = v->mplane_ ? pl.m.mem_offset : b.m.offset;
		len = v->mplane_ ? pl.length : b.length;
		if (len < v->sizeimage)
			return fail(v, PL_ERR_DEVICE, "v4l2: %s: buffer %u is %u bytes, sizeimage %zu",
			            c->device, i, (unsigned)len, v->sizeimage);
		p = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_SHARED, v->fd_, (off_t)off);
		if (p == MAP_FAILED)
			return fail(v, errno_err(errno), "v4l2: %s: mmap: %s", c->device, strerror(errno));
		v->map_[i] = p;
		v->len_[i] = len;
		memset(p, 0, len);
	}
	return 0;
}

int pl_v4l2_open(pl_v4l2 *v, const pl_v4l2_config *c)
{
	struct v4l2_capability cap;
	uint32_t caps, fourcc = 0;
	unsigned i;
	int err;

	memset(v, 0, sizeof *v);
	v->fd_ = -1;
	v->cur_ = v->last_ = -1;
	if (!c || !c->device)
		return fail(v, PL_ERR_ARG, "v4l2: no device given");
	for (i = 0; i < sizeof fmt_map / sizeof fmt_map[0]; i++)
		if (fmt_map[i].f == c->format)
			fourcc = fmt_map[i].fourcc;
	if (!fourcc)
		return fail(v, PL_ERR_UNSUPPORTED, "v4l2: format %s has no V4L2 equivalent here "
		            "(rgb565, xrgb8888, xbgr8888, rgb888, bgr888, yuyv, uyvy, rgb332, gray8)",
		            pl_format_name(c->format) ? pl_format_name(c->format) : "?");
	if ((unsigned)c->field > PL_V4L2_FIELD_ALTERNATE)
		return fail(v, PL_ERR_ARG, "v4l2: bad field order %d", (int)c->field);
	v->timeout_ms_ = c->timeout_ms > 0 ? c->timeout_ms : 1000;
	v->stop_ = c->stop;
	v->format = c->format;
	v->field = c->field;

	v->fd_ = open(c->device, O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (v->fd_ < 0) {
		int e = errno;
		return fail(v, errno_err(e) == PL_ERR_DEVICE && e == ENODEV ? PL_ERR_NODEV : errno_err(e),
		            "v4l2: %s: %s", c->device, strerror(e));
	}
	v->open_ = 1;
	memset(&cap, 0, sizeof cap);
	if (xioctl(v->fd_, VIDIOC_QUERYCAP, &cap) != 0) {
		err = fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s is not a V4L2 device (%s)", c->device, strerror(errno));
		goto out;
	}
	memcpy(v->card, cap.card, sizeof v->card - 1);
	caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
	if (caps & V4L2_CAP_VIDEO_OUTPUT) {
		v->buftype_ = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	} else if (caps & V4L2_CAP_VIDEO_OUTPUT_MPLANE) {
		v->buftype_ = V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE;
		v->mplane_ = 1;
	} else {
		err = fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s (%.32s) is not a video output device "
		           "(capabilities 0x%08x)", c->device, v->card, (unsigned)caps);
		goto out;
	}
	if (!(caps & V4L2_CAP_STREAMING)) {
		err = fail(v, PL_ERR_UNSUPPORTED, "v4l2: %s (%.32s) cannot stream (no V4L2_CAP_STREAMING)",
		           c->device, v->card);
		goto out;
	}
	if (c->output >= 0) {
		int idx = c->output;
		if (xioctl(v->fd_, VIDIOC_S_OUTPUT, &idx) != 0) {
			err = fail(v, errno == EINVAL ? PL_ERR_ARG : errno_err(errno),
			           "v4l2: %s: no output %d (%s)", c->device, c->output, strerror(errno));
			goto out;
		}
	}
	if ((err = set_std(v, c)) != 0 || (err = set_format(v, c, fourcc)) != 0 ||
	    (err = map_buffers(v, c)) != 0)
		goto out;
	switch (c->field) {
	case PL_V4L2_FIELD_NONE: v->order = PL_ORDER_RASTER; break;
	case PL_V4L2_FIELD_INTERLACED_TB: case PL_V4L2_FIELD_SEQ_TB: v->order = PL_ORDER_INTERLACED; break;
	case PL_V4L2_FIELD_INTERLACED_BT: case PL_V4L2_FIELD_SEQ_BT: v->order = PL_ORDER_INTERLACED_BOTTOM; break;
	default:
		v->order = v->bottom_first ? PL_ORDER_INTERLACED_BOTTOM : PL_ORDER_INTERLACED;
		break;
	}
	return 0;
out:
	{
		char keep[sizeof v->msg];
		memcpy(keep, v->msg, sizeof keep);
		pl_v4l2_close(v);
		memcpy(v->msg, keep, sizeof keep);
	}
	return err;
}

int pl_v4l2_close(pl_v4l2 *v)
{
	unsigned i;
	int err = 0;
	if (!v->open_)
		return 0;
	if (v->streaming_) {
		uint32_t t = v->buftype_;
		if (xioctl(v->fd_, VIDIOC_STREAMOFF, &t) != 0)
			err = fail(v, errno_err(errno), "v4l2: STREAMOFF: %s", strerror(errno));
		v->streaming_ = 0;
	}
	for (i = 0; i < PL_V4L2_MAX_BUFFERS; i++)
		if (v->map_[i]) {
			munmap(v->map_[i], v->len_[i]);
			v->map_[i] = NULL;
		}
	if (v->nbuf) {
		struct v4l2_requestbuffers rb;
		memset(&rb, 0, sizeof rb);
		rb.type = v->buftype_;
		rb.memory = V4L2_MEMORY_MMAP;
		(void)xioctl(v->fd_, VIDIOC_REQBUFS, &rb);
		v->nbuf = 0;
	}
	close(v->fd_);
	v->fd_ = -1;
	v->open_ = 0;
	return err;
}

const uint8_t *pl_v4l2_last_buffer(const pl_v4l2 *v, size_t *len)
{
	if (!v->open_ || v->last_ < 0)
		return NULL;
	if (len)
		*len = v->sizeimage;
	return v->map_[v->last_];
}

/* ---- streaming ---------------------------------------------------------------------- */

static long now_ms(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (long)t.tv_sec * 1000L + t.tv_nsec / 1000000L;
}

/* A buffer the port may write: a never-queued one, or one the driver gives back
** within the timeout. */
static int acquire(pl_v4l2 *v)
{
	struct v4l2_buffer b;
	struct v4l2_plane pl;
	unsigned i;
	long deadline;

	if (v->cur_ >= 0)
		return 0;
	for (i = 0; i < v->nbuf; i++)
		if (!v->queued_[i]) {
			v->cur_ = (int)i;
			return 0;
		}
	deadline = now_ms() + v->timeout_ms_;
	for (;;) {
		struct pollfd p;
		int r;
		long left;
		fill_buf(v, &b, &pl, 0);
		if (xioctl(v->fd_, VIDIOC_DQBUF, &b) == 0)
			break;
		if (errno != EAGAIN)
			return fail(v, errno_err(errno), "v4l2: DQBUF: %s%s", strerror(errno),
			            errno == ENODEV ? " (the device went away)" : "");
		p.fd = v->fd_;
		p.events = POLLOUT;
		p.revents = 0;
		left = deadline - now_ms();
		r = left > 0 ? poll(&p, 1, (int)left) : 0;
		if (r == 0)
			return fail(v, PL_ERR_TIMEOUT, "v4l2: no buffer came back from the driver within %d ms",
			            (int)v->timeout_ms_);
		/* A signal: stop if the caller asked to, else wait out the same bound
		** (a timer or SIGCHLD must not cost a frame). */
		if (r < 0 && errno == EINTR && v->stop_ && *v->stop_)
			return fail(v, PL_ERR_INTR, "v4l2: interrupted while waiting for a buffer");
		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0 || (p.revents & (POLLERR | POLLHUP | POLLNVAL)))
			return fail(v, PL_ERR_DEVICE, "v4l2: the device reports an error while streaming%s",
			            (p.revents & POLLHUP) ? " (hang-up: it went away)" : "");
	}
	if (b.index >= v->nbuf)
		return fail(v, PL_ERR_DEVICE, "v4l2: DQBUF gave buffer %u of %u", b.index, v->nbuf);
	v->queued_[b.index] = 0;
	v->cur_ = (int)b.index;
	return 0;
}

static int queue(pl_v4l2 *v, int index, uint32_t field)
{
	struct v4l2_buffer b;
	struct v4l2_plane pl;
	fill_buf(v, &b, &pl, (uint32_t)index);
	b.field = field;
	if (v->mplane_)
		pl.bytesused = (uint32_t)v->sizeimage;
	else
		b.bytesused = (uint32_t)v->sizeimage;
	if (xioctl(v->fd_, VIDIOC_QBUF, &b) != 0)
		return fail(v, errno_err(errno), "v4l2: QBUF: %s%s", strerror(errno),
		            errno == ENODEV ? " (the device went away)" : "");
	v->queued_[index] = 1;
	v->last_ = index;
	v->fields++;
	return 0;
}

static int stream_on(pl_v4l2 *v)
{
	uint32_t t = v->buftype_;
	if (v->streaming_)
		return 0;
	if (xioctl(v->fd_, VIDIOC_STREAMON, &t) != 0)
		return fail(v, errno_err(errno), "v4l2: STREAMON: %s", strerror(errno));
	v->streaming_ = 1;
	return 0;
}

static int v_frame_begin(void *ctx, const pl_frame_info *fi)
{
	pl_v4l2 *v = ctx;
	if (!v->open_)
		return fail(v, PL_ERR_ARG, "v4l2: the device is not open");
	if (fi->format != v->format || fi->width != v->width || fi->height != v->height)
		return fail(v, PL_ERR_ARG, "v4l2: frame %dx%d %s, the output takes %dx%d %s",
		            (int)fi->width, (int)fi->height, pl_format_name(fi->format),
		            (int)v->width, (int)v->height, pl_format_name(v->format));
	v->field_i_ = 0;
	return acquire(v);
}

static int v_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	pl_v4l2 *v = ctx;
	size_t lb = pl_format_line_bytes(v->format, v->width);
	int32_t row;
	if (v->cur_ < 0 || y < 0 || y >= v->height || nbytes < lb)
		return fail(v, PL_ERR_ARG, "v4l2: line %d outside a frame", (int)y);
	row = pl_v4l2_buffer_row(v->field, v->height, y);
	memcpy(v->map_[v->cur_] + (size_t)row * v->bytesperline, px, lb);
	return 0;
}

static int v_field_end(void *ctx, int field)
{
	pl_v4l2 *v = ctx;
	int err, bottom;
	if (v->field != PL_V4L2_FIELD_ALTERNATE)
		return 0;
	if (v->cur_ < 0)
		return fail(v, PL_ERR_ARG, "v4l2: field end outside a frame");
	/* The first emitted field is the bottom one when the order says so. */
	bottom = (v->order == PL_ORDER_INTERLACED_BOTTOM) ? field == 0 : field != 0;
	if ((err = queue(v, v->cur_, bottom ? V4L2_FIELD_BOTTOM : V4L2_FIELD_TOP)) != 0)
		return err;
	v->cur_ = -1;
	if ((err = stream_on(v)) != 0)
		return err;
	v->field_i_++;
	if (field == 0)
		return acquire(v);
	return 0;
}

static int v_frame_end(void *ctx)
{
	pl_v4l2 *v = ctx;
	int err;
	unsigned i;
	if (v->field == PL_V4L2_FIELD_ALTERNATE) {
		if (v->field_i_ != 2)
			return fail(v, PL_ERR_ARG, "v4l2: frame ended after %d fields", v->field_i_);
		v->frames++;
		return 0;
	}
	if (v->cur_ < 0)
		return fail(v, PL_ERR_ARG, "v4l2: frame end outside a frame");
	if (!v->streaming_) {
		/* First frame: every buffer shows it, so a driver that waits for several
		** queued buffers starts, and a still frame stays up. */
		for (i = 0; i < v->nbuf; i++)
			if ((int)i != v->cur_ && !v->queued_[i]) {
				memcpy(v->map_[i], v->map_[v->cur_], v->sizeimage);
				if ((err = queue(v, (int)i, v->v4l2_field)) != 0)
					return err;
			}
	}
	if ((err = queue(v, v->cur_, v->v4l2_field)) != 0)
		return err;
	v->cur_ = -1;
	if ((err = stream_on(v)) != 0)
		return err;
	v->frames++;
	return 0;
}

static const pl_port_ops v4l2_ops = {
	v_frame_begin, v_line, NULL, v_field_end, v_frame_end
};

void pl_v4l2_port(pl_v4l2 *v, pl_port *port)
{
	memset(port, 0, sizeof *port);
	port->ops = &v4l2_ops;
	port->ctx = v;
	port->format = v->format;
	port->order = v->order;
	port->line_buffers = 1;
}
