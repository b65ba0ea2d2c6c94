/* The GUD host port over libusb (include/patchline/gud.h).
**
** Protocol: the kernel's include/drm/gud.h describes it; every request is a vendor
** control transfer to the interface (wIndex = interface number, wValue = the
** connector for connector requests); multi-byte fields are little-endian and the
** structures packed (sizes below). Frame data goes out as SET_BUFFER (rectangle,
** length, compression) followed by exactly one bulk OUT transfer.
**
** Invariants while open: dev_ is an open handle with iface_ claimed; band_ holds
** band_n_ consecutive rows starting at band_y_ of the frame being sent; once
** `gone` is set every operation fails with PL_ERR_DEVICE without touching USB.
*/
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <libusb.h>
#include <lz4.h>

#include "patchline.h"
#include "patchline/gud.h"

/* Protocol constants (gud.h). */
enum {
	REQ_GET_STATUS = 0x00, REQ_GET_DESCRIPTOR = 0x01, REQ_GET_FORMATS = 0x40,
	REQ_GET_PROPERTIES = 0x41, REQ_GET_CONNECTORS = 0x50, REQ_GET_CONNECTOR_PROPERTIES = 0x51,
	REQ_SET_CONNECTOR_FORCE_DETECT = 0x53, REQ_GET_CONNECTOR_STATUS = 0x54,
	REQ_GET_CONNECTOR_MODES = 0x55, REQ_SET_BUFFER = 0x60, REQ_SET_STATE_CHECK = 0x61,
	REQ_SET_STATE_COMMIT = 0x62, REQ_SET_CONTROLLER_ENABLE = 0x63, REQ_SET_DISPLAY_ENABLE = 0x64
};
#define GUD_MAGIC 0x1d50614du
#define GUD_FLAG_STATUS_ON_SET 1u
#define GUD_COMPRESSION_LZ4 1u
#define GUD_MODE_PREFERRED (1u << 10)
#define GUD_PROP_ROTATION 50u
#define GUD_ROTATION_0 1u
#define GUD_CONNECTED_MASK 3u
#define DESC_SIZE 30
#define PROP_SIZE 10
#define CONN_SIZE 5
#define MODE_SIZE 24
#define SETBUF_SIZE 25
#define MAX_PROPS 32

static const struct { uint16_t vid, pid; } known_ids[] = {
	{ 0x1d50, 0x614d }, { 0x16d0, 0x10a9 }, { 0x1209, 0x4fb3 }
};

/* Protocol format codes and the core's formats, richest first. */
static const struct { uint8_t code; pl_format f; const char *name; } fmt_map[] = {
	{ 0x80, PL_FMT_XRGB8888, "XRGB8888" }, { 0x50, PL_FMT_BGR888, "RGB888" },
	{ 0x40, PL_FMT_RGB565, "RGB565" }, { 0x30, PL_FMT_RGB332, "RGB332" },
	{ 0x08, PL_FMT_GRAY8, "R8" }, { 0x01, PL_FMT_MONO1, "R1" }
};

#if defined(__GNUC__)
static int fail(pl_gud *g, int err, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
#endif
static int fail(pl_gud *g, int err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(g->msg, sizeof g->msg, fmt, ap);
	va_end(ap);
	return err;
}

const char *pl_gud_status_str(uint8_t status)
{
	switch (status) {
	case 0: return "ok";
	case 1: return "busy";
	case 2: return "request not supported";
	case 3: return "protocol error";
	case 4: return "invalid parameter";
	case 5: return "error";
	default: return "unknown status";
	}
}

static const char *req_name(uint8_t r)
{
	switch (r) {
	case REQ_GET_STATUS: return "GET_STATUS";
	case REQ_GET_DESCRIPTOR: return "GET_DESCRIPTOR";
	case REQ_GET_FORMATS: return "GET_FORMATS";
	case REQ_GET_PROPERTIES: return "GET_PROPERTIES";
	case REQ_GET_CONNECTORS: return "GET_CONNECTORS";
	case REQ_GET_CONNECTOR_PROPERTIES: return "GET_CONNECTOR_PROPERTIES";
	case REQ_SET_CONNECTOR_FORCE_DETECT: return "SET_CONNECTOR_FORCE_DETECT";
	case REQ_GET_CONNECTOR_STATUS: return "GET_CONNECTOR_STATUS";
	case REQ_GET_CONNECTOR_MODES: return "GET_CONNECTOR_MODES";
	case REQ_SET_BUFFER: return "SET_BUFFER";
	case REQ_SET_STATE_CHECK: return "SET_STATE_CHECK";
	case REQ_SET_STATE_COMMIT: return "SET_STATE_COMMIT";
	case REQ_SET_CONTROLLER_ENABLE: return "SET_CONTROLLER_ENABLE";
	case REQ_SET_DISPLAY_ENABLE: return "SET_DISPLAY_ENABLE";
	default: return "request";
	}
}

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static uint16_t rd16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static void wr32(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24); }
static void wr16(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }

/* A libusb error as a pl_err, with msg "what: reason". An I/O error is often the
** first sign of an unplug: a device that then cannot even answer GET_STATUS is
** taken as gone (or dead, which is the same for the caller: close and reopen). */
static int usb_fail(pl_gud *g, int r, const char *what)
{
	if (r == LIBUSB_ERROR_IO && g->dev_ && !g->gone) {
		uint8_t b;
		int s = libusb_control_transfer(g->dev_, LIBUSB_ENDPOINT_IN | LIBUSB_REQUEST_TYPE_VENDOR |
		                                LIBUSB_RECIPIENT_INTERFACE, REQ_GET_STATUS, 0, (uint16_t)g->iface_,
		                                &b, 1, 200);
		if (s == LIBUSB_ERROR_NO_DEVICE || s == LIBUSB_ERROR_IO || s == LIBUSB_ERROR_TIMEOUT)
			r = LIBUSB_ERROR_NO_DEVICE;
	}
	switch (r) {
	case LIBUSB_ERROR_NO_DEVICE:
		g->gone = 1;
		return fail(g, PL_ERR_DEVICE, "gud: %s: the device went away (unplugged?) or stopped answering", what);
	case LIBUSB_ERROR_TIMEOUT:
		return fail(g, PL_ERR_TIMEOUT, "gud: %s: no answer within %d ms", what, (int)g->timeout_ms_);
	case LIBUSB_ERROR_ACCESS:
		return fail(g, PL_ERR_PERM, "gud: %s: no permission (udev rule or root needed)", what);
	case LIBUSB_ERROR_INTERRUPTED:
		return fail(g, PL_ERR_INTR, "gud: %s: interrupted", what);
	case LIBUSB_ERROR_NOT_FOUND:
		return fail(g, PL_ERR_NODEV, "gud: %s: %s", what, libusb_strerror(r));
	default:
		return fail(g, PL_ERR_DEVICE, "gud: %s: %s", what, libusb_strerror(r));
	}
}

static int get_status(pl_gud *g, uint8_t *st)
{
	uint8_t b = 0xFF;
	int r = libusb_control_transfer(g->dev_, LIBUSB_ENDPOINT_IN | LIBUSB_REQUEST_TYPE_VENDOR |
	                                LIBUSB_RECIPIENT_INTERFACE, REQ_GET_STATUS, 0,
	                                (uint16_t)g->iface_, &b, 1, (unsigned)g->timeout_ms_);
	if (r != 1)
		return r < 0 ? r : LIBUSB_ERROR_IO;
	*st = b;
	g->last_status = b;
	return 0;
}

/* One control request. IN: up to len bytes into data, *got their number. A stall,
** and (for devices that ask for it) every SET, is followed by GET_STATUS. */
static int ctrl(pl_gud *g, int in, uint8_t req, uint16_t value, void *data, uint16_t len, int *got)
{
	int r;
	uint8_t st = 0;
	if (g->gone)
		return fail(g, PL_ERR_DEVICE, "gud: %s: the device went away (unplugged?)", req_name(req));
	r = libusb_control_transfer(g->dev_, (uint8_t)((in ? LIBUSB_ENDPOINT_IN : LIBUSB_ENDPOINT_OUT) |
	                            LIBUSB_REQUEST_TYPE_VENDOR | LIBUSB_RECIPIENT_INTERFACE), req, value,
	                            (uint16_t)g->iface_, data, len, (unsigned)g->timeout_ms_);
	if (r == LIBUSB_ERROR_PIPE) {
		int s = get_status(g, &st);
		if (s != 0)
			return usb_fail(g, s, "GET_STATUS after a stall");
		return fail(g, PL_ERR_DEVICE, "gud: %s was stalled; the device's status: %s", req_name(req),
		            pl_gud_status_str(st));
	}
	if (r < 0)
		return usb_fail(g, r, req_name(req));
	if (!in && (g->flags & GUD_FLAG_STATUS_ON_SET)) {
		int s = get_status(g, &st);
		if (s != 0)
			return usb_fail(g, s, "GET_STATUS");
		if (st != 0)
			return fail(g, st == 1 ? PL_ERR_DEVICE : PL_ERR_DEVICE, "gud: %s: the device says: %s",
			            req_name(req), pl_gud_status_str(st));
	}
	if (!in && r != len)
		return fail(g, PL_ERR_DEVICE, "gud: %s: %d of %u bytes taken", req_name(req), r, (unsigned)len);
	if (got)
		*got = r;
	return 0;
}

static int set_u8(pl_gud *g, uint8_t req, uint8_t v)
{
	return ctrl(g, 0, req, 0, &v, 1, NULL);
}

/* ---- finding the device --------------------------------------------------------------- */

static int wanted(const pl_gud_config *c, uint16_t vid, uint16_t pid)
{
	unsigned i;
	if (c->vid || c->pid)
		return vid == c->vid && pid == c->pid;
	for (i = 0; i < sizeof known_ids / sizeof known_ids[0]; i++)
		if (vid == known_ids[i].vid && pid == known_ids[i].pid)
			return 1;
	return 0;
}

/* The vendor interface with a bulk OUT endpoint, from the active configuration. */
static int find_iface(libusb_device *d, int *iface, uint8_t *ep)
{
	struct libusb_config_descriptor *cfg = NULL;
	int i, a, e, found = 0;
	if (libusb_get_active_config_descriptor(d, &cfg) != 0 || !cfg)
		return 0;
	for (i = 0; i < cfg->bNumInterfaces && !found; i++)
		for (a = 0; a < cfg->interface[i].num_altsetting && !found; a++) {
			const struct libusb_interface_descriptor *id = &cfg->interface[i].altsetting[a];
			if (id->bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC)
				continue;
			for (e = 0; e < id->bNumEndpoints; e++) {
				const struct libusb_endpoint_descriptor *ed = &id->endpoint[e];
				if ((ed->bmAttributes & 3) == LIBUSB_TRANSFER_TYPE_BULK &&
				    (ed->bEndpointAddress & LIBUSB_ENDPOINT_IN) == 0) {
					*iface = id->bInterfaceNumber;
					*ep = ed->bEndpointAddress;
					found = 1;
					break;
				}
			}
		}
	libusb_free_config_descriptor(cfg);
	return found;
}

static int find_device(pl_gud *g, const pl_gud_config *c)
{
	libusb_device **list = NULL;
	ssize_t n = libusb_get_device_list(g->ctx_, &list), i;
	int r = PL_ERR_NODEV, seen = 0;

	if (n < 0)
		return usb_fail(g, (int)n, "listing USB devices");
	for (i = 0; i < n; i++) {
		struct libusb_device_descriptor dd;
		libusb_device_handle *h = NULL;
		int iface = 0;
		uint8_t ep = 0;
		if (libusb_get_device_descriptor(list[i], &dd) != 0 || !wanted(c, dd.idVendor, dd.idProduct))
			continue;
		seen++;
		if (!find_iface(list[i], &iface, &ep))
			continue;
		r = libusb_open(list[i], &h);
		if (r != 0) {
			r = usb_fail(g, r, "opening the device");
			continue;
		}
		g->dev_ = h;
		g->iface_ = iface;
		g->ep_out_ = ep;
		g->vid = dd.idVendor;
		g->pid = dd.idProduct;
		r = 0;
		break;
	}
	libusb_free_device_list(list, 1);
	if (r == PL_ERR_NODEV) {
		if (c->vid || c->pid)
			fail(g, r, "gud: no USB device %04x:%04x with a vendor interface and a bulk OUT endpoint%s",
			     c->vid, c->pid, seen ? " (the device has none)" : "");
		else
			fail(g, r, "gud: no GUD display found (USB IDs 1d50:614d, 16d0:10a9, 1209:4fb3)");
	}
	return r;
}

/* ---- open / close --------------------------------------------------------------------------- */

void pl_gud_config_default(pl_gud_config *c)
{
	memset(c, 0, sizeof *c);
	c->format = PL_FMT_COUNT;
	c->compress = 1;
	c->timeout_ms = 3000;
}

static void put_mode(uint8_t *p, const pl_gud_mode *m)
{
	wr32(p, m->clock_khz);
	wr16(p + 4, m->hdisplay); wr16(p + 6, m->hsync_start); wr16(p + 8, m->hsync_end); wr16(p + 10, m->htotal);
	wr16(p + 12, m->vdisplay); wr16(p + 14, m->vsync_start); wr16(p + 16, m->vsync_end); wr16(p + 18, m->vtotal);
	wr32(p + 20, m->flags & 0x3FFFu);   /* the internal flags (preferred) are not sent back */
}

static int setup(pl_gud *g, const pl_gud_config *c)
{
	uint8_t buf[MAX_PROPS * PROP_SIZE * 2 + 32], props[MAX_PROPS * PROP_SIZE], cprops[MAX_PROPS * PROP_SIZE];
	uint8_t modes[PL_GUD_MAX_MODES * MODE_SIZE], state[26 + 2 * MAX_PROPS * PROP_SIZE];
	unsigned i, np = 0, ncp = 0, rotation = 0;
	int got = 0, err, mi = -1;
	size_t sl;

	/* Descriptor. */
	if ((err = ctrl(g, 1, REQ_GET_DESCRIPTOR, 0, buf, DESC_SIZE, &got)) != 0)
		return err;
	if (got != DESC_SIZE || rd32(buf) != GUD_MAGIC)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: %04x:%04x is not a GUD display (descriptor of %d bytes, "
		            "magic 0x%08x)", g->vid, g->pid, got, got >= 4 ? rd32(buf) : 0u);
	g->version = buf[4];
	g->flags = rd32(buf + 5);
	g->compression = buf[9];
	g->max_buffer_size = rd32(buf + 10);
	g->min_width = rd32(buf + 14); g->max_width = rd32(buf + 18);
	g->min_height = rd32(buf + 22); g->max_height = rd32(buf + 26);
	if (g->version != 1)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: protocol version %u (this host speaks version 1)", g->version);
	if (!g->max_width || !g->max_height || g->min_width > g->max_width || g->min_height > g->max_height)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: the descriptor's size limits are invalid");

	/* Formats. */
	if ((err = ctrl(g, 1, REQ_GET_FORMATS, 0, g->formats, PL_GUD_MAX_FORMATS, &got)) != 0)
		return err;
	g->nformats = (unsigned)got;
	if (c->format != PL_FMT_COUNT) {
		for (i = 0; i < sizeof fmt_map / sizeof fmt_map[0]; i++)
			if (fmt_map[i].f == c->format)
				break;
		if (i == sizeof fmt_map / sizeof fmt_map[0] || !memchr(g->formats, fmt_map[i].code, g->nformats)) {
			char list[160] = "";
			unsigned k, j;
			for (k = 0; k < g->nformats; k++)
				for (j = 0; j < sizeof fmt_map / sizeof fmt_map[0]; j++)
					if (fmt_map[j].code == g->formats[k] && strlen(list) + 12 < sizeof list) {
						strcat(list, " ");
						strcat(list, fmt_map[j].name);
					}
			return fail(g, PL_ERR_UNSUPPORTED, "gud: the device does not take %s; it offers:%s",
			            pl_format_name(c->format), list[0] ? list : " nothing this host knows");
		}
	} else {
		for (i = 0; i < sizeof fmt_map / sizeof fmt_map[0]; i++)
			if (memchr(g->formats, fmt_map[i].code, g->nformats))
				break;
		if (i == sizeof fmt_map / sizeof fmt_map[0])
			return fail(g, PL_ERR_UNSUPPORTED, "gud: the device offers no format this host knows");
	}
	g->format = fmt_map[i].f;
	g->gud_format = fmt_map[i].code;

	/* Properties (rotation must be stated in the state if the device has it). */
	if ((err = ctrl(g, 1, REQ_GET_PROPERTIES, 0, props, sizeof props, &got)) != 0)
		return err;
	if (got % PROP_SIZE)
		return fail(g, PL_ERR_DEVICE, "gud: GET_PROPERTIES gave %d bytes", got);
	np = (unsigned)got / PROP_SIZE;
	g->nproperties = np;
	for (i = 0; i < np; i++)
		if (rd16(props + i * PROP_SIZE) == GUD_PROP_ROTATION) {
			rotation = 1;
			wr32(props + i * PROP_SIZE + 2, GUD_ROTATION_0);
			wr32(props + i * PROP_SIZE + 6, 0);
		}

	/* Connectors, the chosen one's properties, status and modes. */
	if ((err = ctrl(g, 1, REQ_GET_CONNECTORS, 0, buf, 32 * CONN_SIZE, &got)) != 0)
		return err;
	if (got <= 0 || got % CONN_SIZE)
		return fail(g, PL_ERR_DEVICE, "gud: GET_CONNECTORS gave %d bytes (the device needs a connector)", got);
	g->nconnectors = (unsigned)got / CONN_SIZE;
	if (g->connector_ < 0 || (unsigned)g->connector_ >= g->nconnectors)
		return fail(g, PL_ERR_ARG, "gud: no connector %d (the device has %u)", g->connector_, g->nconnectors);
	if ((err = ctrl(g, 1, REQ_GET_CONNECTOR_PROPERTIES, (uint16_t)g->connector_, cprops, sizeof cprops, &got)) != 0)
		return err;
	if (got % PROP_SIZE)
		return fail(g, PL_ERR_DEVICE, "gud: GET_CONNECTOR_PROPERTIES gave %d bytes", got);
	ncp = (unsigned)got / PROP_SIZE;
	g->nconn_properties = ncp;
	if ((err = ctrl(g, 0, REQ_SET_CONNECTOR_FORCE_DETECT, (uint16_t)g->connector_, NULL, 0, NULL)) != 0)
		return err;
	if ((err = ctrl(g, 1, REQ_GET_CONNECTOR_STATUS, (uint16_t)g->connector_, buf, 1, &got)) != 0)
		return err;
	g->connector_status = got == 1 ? buf[0] : 0;
	if ((g->connector_status & GUD_CONNECTED_MASK) == 0)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: connector %d reports no display connected", g->connector_);
	if ((err = ctrl(g, 1, REQ_GET_CONNECTOR_MODES, (uint16_t)g->connector_, modes, sizeof modes, &got)) != 0)
		return err;
	if (got % MODE_SIZE)
		return fail(g, PL_ERR_DEVICE, "gud: GET_CONNECTOR_MODES gave %d bytes", got);
	g->nmodes = (unsigned)got / MODE_SIZE;
	if (g->nmodes == 0)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: the device lists no modes (modes only as EDID are not "
		            "supported by this host)");
	for (i = 0; i < g->nmodes; i++) {
		const uint8_t *p = modes + i * MODE_SIZE;
		pl_gud_mode *m = &g->modes[i];
		m->clock_khz = rd32(p);
		m->hdisplay = rd16(p + 4); m->hsync_start = rd16(p + 6); m->hsync_end = rd16(p + 8); m->htotal = rd16(p + 10);
		m->vdisplay = rd16(p + 12); m->vsync_start = rd16(p + 14); m->vsync_end = rd16(p + 16); m->vtotal = rd16(p + 18);
		m->flags = rd32(p + 20);
		if (c->width > 0 || c->height > 0) {
			if (mi < 0 && (c->width <= 0 || m->hdisplay == c->width) && (c->height <= 0 || m->vdisplay == c->height))
				mi = (int)i;
		} else if (mi < 0 && (m->flags & GUD_MODE_PREFERRED)) {
			mi = (int)i;
		}
	}
	if (mi < 0 && c->width <= 0 && c->height <= 0)
		mi = 0;
	if (mi < 0)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: no %dx%d mode (the preferred is %ux%u)", (int)c->width,
		            (int)c->height, g->modes[0].hdisplay, g->modes[0].vdisplay);
	if (g->modes[mi].hdisplay == 0 || g->modes[mi].vdisplay == 0 || g->modes[mi].hdisplay > PL_MAX_WIDTH ||
	    g->modes[mi].vdisplay > PL_MAX_HEIGHT)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: unusable mode %ux%u", g->modes[mi].hdisplay, g->modes[mi].vdisplay);
	g->width = g->modes[mi].hdisplay;
	g->height = g->modes[mi].vdisplay;

	/* State check with mode, format, connector and every property, then the
	** same sequence the kernel driver uses. */
	put_mode(state, &g->modes[mi]);
	state[24] = g->gud_format;
	state[25] = (uint8_t)g->connector_;
	sl = 26;
	memcpy(state + sl, cprops, (size_t)ncp * PROP_SIZE);
	sl += (size_t)ncp * PROP_SIZE;
	if (rotation) {
		for (i = 0; i < np; i++)
			if (rd16(props + i * PROP_SIZE) == GUD_PROP_ROTATION) {
				memcpy(state + sl, props + i * PROP_SIZE, PROP_SIZE);
				sl += PROP_SIZE;
			}
	}
	if ((err = ctrl(g, 0, REQ_SET_STATE_CHECK, 0, state, (uint16_t)sl, NULL)) != 0)
		return err;
	if ((err = set_u8(g, REQ_SET_CONTROLLER_ENABLE, 1)) != 0 ||
	    (err = ctrl(g, 0, REQ_SET_STATE_COMMIT, 0, NULL, 0, NULL)) != 0 ||
	    (err = set_u8(g, REQ_SET_DISPLAY_ENABLE, 1)) != 0)
		return err;
	g->compressing = c->compress && (g->compression & GUD_COMPRESSION_LZ4);
	return 0;
}

int pl_gud_open(pl_gud *g, const pl_gud_config *cin)
{
	pl_gud_config c;
	libusb_context *ctx = NULL;
	int r, err;

	memset(g, 0, sizeof *g);
	if (cin) c = *cin; else pl_gud_config_default(&c);
	g->timeout_ms_ = c.timeout_ms > 0 ? c.timeout_ms : 3000;
	g->connector_ = c.connector;
	g->stop_ = c.stop;
	r = libusb_init(&ctx);
	if (r != 0)
		return fail(g, PL_ERR_DEVICE, "gud: libusb_init: %s", libusb_strerror(r));
	g->ctx_ = ctx;
	if ((err = find_device(g, &c)) != 0)
		goto out;
	r = libusb_kernel_driver_active(g->dev_, g->iface_);
	if (r == 1) {
		r = libusb_detach_kernel_driver(g->dev_, g->iface_);
		if (r != 0) {
			err = usb_fail(g, r, "detaching the kernel driver");
			goto out;
		}
		g->detached = 1;
	}
	r = libusb_claim_interface(g->dev_, g->iface_);
	if (r != 0) {
		err = r == LIBUSB_ERROR_BUSY ? fail(g, PL_ERR_DEVICE, "gud: the interface is in use by another program")
		                             : usb_fail(g, r, "claiming the interface");
		goto out;
	}
	g->claimed_ = 1;
	if ((err = setup(g, &c)) != 0)
		goto out;
	return 0;
out:
	{
		char keep[sizeof g->msg];
		memcpy(keep, g->msg, sizeof keep);
		pl_gud_close(g);
		memcpy(g->msg, keep, sizeof keep);
	}
	return err;
}

int pl_gud_close(pl_gud *g)
{
	int err = 0;
	if (g->dev_) {
		if (g->claimed_ && !g->gone) {
			/* Best effort: a display that is going away needs no goodbye. */
			int32_t t = g->timeout_ms_;
			g->timeout_ms_ = t < 500 ? t : 500;
			(void)set_u8(g, REQ_SET_DISPLAY_ENABLE, 0);
			if (!g->gone)
				(void)set_u8(g, REQ_SET_CONTROLLER_ENABLE, 0);
			g->timeout_ms_ = t;
		}
		if (g->claimed_)
			(void)libusb_release_interface(g->dev_, g->iface_);
		if (g->detached && !g->gone)
			(void)libusb_attach_kernel_driver(g->dev_, g->iface_);
		libusb_close(g->dev_);
		g->dev_ = NULL;
	}
	g->claimed_ = 0;
	if (g->ctx_) {
		libusb_exit(g->ctx_);
		g->ctx_ = NULL;
	}
	free(g->band_);
	free(g->lz4_);
	g->band_ = g->lz4_ = NULL;
	return err;
}

/* ---- the port ---------------------------------------------------------------------------------- */

static int flush_band(pl_gud *g)
{
	uint8_t req[SETBUF_SIZE];
	const uint8_t *data = g->band_;
	size_t len = g->pitch_ * (size_t)g->band_n_;
	int csize = 0, sent = 0, r, err;

	if (g->band_n_ == 0)
		return 0;
	if (g->compressing && len > 1) {
		csize = LZ4_compress_default((const char *)g->band_, (char *)g->lz4_, (int)len, (int)(len - 1));
		if (csize > 0)
			data = g->lz4_;
		else
			csize = 0;   /* no gain: this band goes out raw */
	}
	wr32(req, 0);
	wr32(req + 4, (uint32_t)g->band_y_);
	wr32(req + 8, (uint32_t)g->fw_);
	wr32(req + 12, (uint32_t)g->band_n_);
	wr32(req + 16, (uint32_t)len);
	req[20] = (uint8_t)(csize ? GUD_COMPRESSION_LZ4 : 0);
	wr32(req + 21, (uint32_t)csize);
	if ((err = ctrl(g, 0, REQ_SET_BUFFER, 0, req, SETBUF_SIZE, NULL)) != 0)
		return err;
	r = libusb_bulk_transfer(g->dev_, g->ep_out_, (unsigned char *)(uintptr_t)data,
	                         csize ? csize : (int)len, &sent, (unsigned)g->timeout_ms_);
	if (r != 0)
		return usb_fail(g, r, "bulk transfer of a band");
	if (sent != (csize ? csize : (int)len))
		return fail(g, PL_ERR_DEVICE, "gud: bulk transfer: %d of %d bytes sent", sent, csize ? csize : (int)len);
	g->bands++;
	if (csize)
		g->bands_compressed++;
	g->bytes_raw += len;
	g->bytes_sent += (uint64_t)(csize ? csize : (int)len);
	g->band_n_ = 0;
	return 0;
}

static int g_frame_begin(void *ctx, const pl_frame_info *fi)
{
	pl_gud *g = ctx;
	size_t pitch, need;
	int32_t band;
	if (!g->dev_)
		return fail(g, PL_ERR_ARG, "gud: the device is not open");
	if (g->gone)
		return fail(g, PL_ERR_DEVICE, "gud: the device went away (unplugged?)");
	if (fi->format != g->format || fi->width <= 0 || fi->height <= 0 || fi->width > g->width ||
	    fi->height > g->height)
		return fail(g, PL_ERR_ARG, "gud: frame %dx%d %s, the display takes up to %dx%d %s",
		            (int)fi->width, (int)fi->height, pl_format_name(fi->format), (int)g->width,
		            (int)g->height, pl_format_name(g->format));
	pitch = pl_format_line_bytes(g->format, fi->width);
	if (g->max_buffer_size && g->max_buffer_size < pitch)
		return fail(g, PL_ERR_UNSUPPORTED, "gud: the device's buffer (%u bytes) is smaller than a line",
		            (unsigned)g->max_buffer_size);
	band = g->max_buffer_size ? (int32_t)(g->max_buffer_size / pitch) : fi->height;
	if (band > fi->height)
		band = fi->height;
	need = pitch * (size_t)band;
	if (!g->band_ || g->pitch_ * (size_t)g->band_max_ < need) {
		free(g->band_);
		free(g->lz4_);
		g->band_ = malloc(need);
		g->lz4_ = malloc(need);
		if (!g->band_ || !g->lz4_) {
			free(g->band_); free(g->lz4_);
			g->band_ = g->lz4_ = NULL;
			return fail(g, PL_ERR_NOMEM, "gud: no memory for a %zu-byte band", need);
		}
	}
	g->pitch_ = pitch;
	g->band_max_ = band;
	g->fw_ = fi->width;
	g->fh_ = fi->height;
	g->band_n_ = 0;
	g->band_y_ = 0;
	return 0;
}

static int g_line(void *ctx, int32_t y, const uint8_t *px, size_t nbytes)
{
	pl_gud *g = ctx;
	int err;
	if (g->stop_ && *g->stop_)
		return fail(g, PL_ERR_INTR, "gud: interrupted");
	if (!g->band_ || y < 0 || y >= g->fh_ || nbytes < g->pitch_)
		return fail(g, PL_ERR_ARG, "gud: line %d outside the frame", (int)y);
	/* Bands are runs of consecutive rows. */
	if (g->band_n_ && y != g->band_y_ + g->band_n_ && (err = flush_band(g)) != 0)
		return err;
	if (g->band_n_ == 0)
		g->band_y_ = y;
	memcpy(g->band_ + (size_t)g->band_n_ * g->pitch_, px, g->pitch_);
	if (++g->band_n_ == g->band_max_)
		return flush_band(g);
	return 0;
}

static int g_frame_end(void *ctx)
{
	pl_gud *g = ctx;
	int err = flush_band(g);
	if (err == 0)
		g->frames++;
	return err;
}

static const pl_port_ops gud_ops = {
	g_frame_begin, g_line, NULL, NULL, g_frame_end
};

void pl_gud_port(pl_gud *g, pl_port *port)
{
	memset(port, 0, sizeof *port);
	port->ops = &gud_ops;
	port->ctx = g;
	port->format = g->format;
	port->order = PL_ORDER_RASTER;
	port->line_buffers = 1;
}
