/* --port SPEC: one word to any device port (see ports/open.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <errno.h>
#include "open.h"

static const char help[] =
	"  --port SPEC sends the frame to a device (also writes -o when given):\n"
	"    fbdev[:DEVICE][,rotate=DEG][,single][,vsync][,hold=S]\n"
	"        Linux frame buffer (default /dev/fb0)\n"
	"    v4l2:DEVICE[:FIELD][,format=F][,std=pal|ntsc][,output=N][,size=WxH]\n"
	"        video output; FIELD none|interlaced|interlaced-tb|interlaced-bt|\n"
	"        seq-tb|seq-bt|alternate; F yuyv (default), uyvy, rgb565, xrgb8888 ...\n"
	"    gud[:VID:PID][,format=F][,nolz4][,size=WxH]\n"
	"        USB display (GUD) through libusb; VID:PID in hex\n"
	"    spi:PANEL,dev=/dev/spidevB.C,dc=N[,chip=gpiochip0][,reset=N][,bl=N][,te=N]\n"
	"        [,size=WxH][,offset=X,Y][,rotate=DEG][,speed=HZ][,bgr=0|1][,invert=0|1]\n"
	"        [,mirror=none|x|y|xy][,te-timeout=MS]\n"
	"        ST7789 / ILI9341 panel (PANEL st7789|ili9341); line offsets on the chip\n"
	"    hold=S (any port) keeps the picture up S seconds before closing\n";

const char *pl_port_spec_help(void)
{
	return help;
}

/* Splits "key=value" items separated by commas (values may not contain commas,
** except offset=X,Y which is joined back by the caller). */
typedef struct kv { char key[24]; char val[128]; } kv;

static int split(const char *s, kv *items, int max)
{
	int n = 0;
	while (*s && n < max) {
		const char *e = strchr(s, ','), *eq;
		size_t len = e ? (size_t)(e - s) : strlen(s);
		eq = memchr(s, '=', len);
		memset(&items[n], 0, sizeof items[n]);
		if (eq) {
			snprintf(items[n].key, sizeof items[n].key, "%.*s", (int)(eq - s), s);
			snprintf(items[n].val, sizeof items[n].val, "%.*s", (int)(len - (size_t)(eq - s) - 1), eq + 1);
		} else {
			snprintf(items[n].key, sizeof items[n].key, "%.*s", (int)len, s);
		}
		n++;
		s += len;
		if (*s == ',')
			s++;
	}
	return n;
}

/* The caller names the spec ("--port SPEC: " + msg), as it does for device errors. */
static int bad(pl_port_dev *d, const char *what, const char *spec)
{
	(void)spec;
	snprintf(d->msg, sizeof d->msg, "%s", what);
	return PL_ERR_ARG;
}

static int num(const char *s, long lo, long hi, long *v)
{
	char *end;
	long x;
	errno = 0;
	x = strtol(s, &end, 0);
	if (!*s || *end || errno || x < lo || x > hi)
		return -1;
	*v = x;
	return 0;
}

static int size(const char *s, int32_t *w, int32_t *h)
{
	long a, b;
	const char *x = strchr(s, 'x');
	char buf[32];
	if (!x || (size_t)(x - s) >= sizeof buf)
		return -1;
	snprintf(buf, sizeof buf, "%.*s", (int)(x - s), s);
	if (num(buf, 1, PL_MAX_WIDTH, &a) || num(x + 1, 1, PL_MAX_HEIGHT, &b))
		return -1;
	*w = (int32_t)a;
	*h = (int32_t)b;
	return 0;
}

static int copy_msg(pl_port_dev *d, int err, const char *m)
{
	snprintf(d->msg, sizeof d->msg, "%s", m);
	return err;
}

int pl_port_open_spec(pl_port_dev *d, const char *spec, pl_order order, volatile sig_atomic_t *stop)
{
	kv it[24];
	const char *rest;
	int n, i, err;
	long v;

	memset(d, 0, sizeof *d);
	if (!spec)
		return bad(d, "empty", "");
	if (strncmp(spec, "fbdev", 5) == 0 && (spec[5] == '\0' || spec[5] == ':' || spec[5] == ',')) {
		pl_fbdev_config c;
		char dev[128] = "/dev/fb0";
		pl_fbdev_config_default(&c);
		c.stop = stop;
		rest = spec + 5;
		if (*rest == ':') {
			const char *e = strchr(rest + 1, ',');
			snprintf(dev, sizeof dev, "%.*s", (int)(e ? e - rest - 1 : (long)strlen(rest + 1)), rest + 1);
			rest = e ? e : rest + strlen(rest);
		}
		if (*rest == ',')
			rest++;
		n = split(rest, it, 24);
		for (i = 0; i < n; i++) {
			if (strcmp(it[i].key, "rotate") == 0 && num(it[i].val, 0, 270, &v) == 0) c.rotate = (int)v;
			else if (strcmp(it[i].key, "single") == 0) c.double_buffer = PL_FBDEV_OFF;
			else if (strcmp(it[i].key, "vsync") == 0) c.vsync = 1;
			else if (strcmp(it[i].key, "hold") == 0 && num(it[i].val, 0, 86400, &v) == 0) d->hold_s = (unsigned)v;
			else return bad(d, "unknown or bad item (rotate=DEG, single, vsync, hold=S)", spec);
		}
		c.device = dev;
		if ((err = pl_fbdev_open(&d->u.fb, &c)) != 0)
			return copy_msg(d, err, d->u.fb.msg);
		d->kind = PL_PORTDEV_FBDEV;
		pl_fbdev_port(&d->u.fb, order, &d->port);
		d->width = d->u.fb.width;
		d->height = d->u.fb.height;
		return 0;
	}
	if (strncmp(spec, "v4l2:", 5) == 0) {
		pl_v4l2_config c;
		char dev[128], fld[32] = "";
		const char *e, *colon;
		pl_v4l2_config_default(&c);
		c.stop = stop;
		rest = spec + 5;
		e = strchr(rest, ',');
		colon = strchr(rest, ':');
		if (colon && (!e || colon < e)) {
			snprintf(dev, sizeof dev, "%.*s", (int)(colon - rest), rest);
			snprintf(fld, sizeof fld, "%.*s", (int)(e ? e - colon - 1 : (long)strlen(colon + 1)), colon + 1);
		} else {
			snprintf(dev, sizeof dev, "%.*s", (int)(e ? e - rest : (long)strlen(rest)), rest);
		}
		if (!dev[0])
			return bad(d, "no device (v4l2:/dev/videoN)", spec);
		if (fld[0] && pl_v4l2_field_parse(fld, &c.field) != 0)
			return bad(d, "unknown field order", spec);
		n = e ? split(e + 1, it, 24) : 0;
		for (i = 0; i < n; i++) {
			if (strcmp(it[i].key, "format") == 0 && pl_format_parse(it[i].val, &c.format) == 0) continue;
			else if (strcmp(it[i].key, "std") == 0 && strcmp(it[i].val, "pal") == 0) c.std = PL_V4L2_STD_PAL;
			else if (strcmp(it[i].key, "std") == 0 && strcmp(it[i].val, "ntsc") == 0) c.std = PL_V4L2_STD_NTSC;
			else if (strcmp(it[i].key, "output") == 0 && num(it[i].val, 0, 255, &v) == 0) c.output = (int)v;
			else if (strcmp(it[i].key, "size") == 0 && size(it[i].val, &c.width, &c.height) == 0) continue;
			else if (strcmp(it[i].key, "hold") == 0 && num(it[i].val, 0, 86400, &v) == 0) d->hold_s = (unsigned)v;
			else return bad(d, "unknown or bad item (format=F, std=pal|ntsc, output=N, size=WxH, hold=S)", spec);
		}
		c.device = dev;
		if ((err = pl_v4l2_open(&d->u.v4l2, &c)) != 0)
			return copy_msg(d, err, d->u.v4l2.msg);
		d->kind = PL_PORTDEV_V4L2;
		pl_v4l2_port(&d->u.v4l2, &d->port);
		d->width = d->u.v4l2.width;
		d->height = d->u.v4l2.height;
		d->exact_size = 1;
		return 0;
	}
	if (strncmp(spec, "gud", 3) == 0 && (spec[3] == '\0' || spec[3] == ':' || spec[3] == ',')) {
		pl_gud_config c;
		pl_gud_config_default(&c);
		c.stop = stop;
		rest = spec + 3;
		if (*rest == ':') {
			unsigned vid, pid;
			int used = 0;
			if (sscanf(rest + 1, "%4x:%4x%n", &vid, &pid, &used) != 2)
				return bad(d, "VID:PID in hex expected (gud:1d50:614d)", spec);
			c.vid = (uint16_t)vid;
			c.pid = (uint16_t)pid;
			rest += 1 + used;
		}
		if (*rest == ',')
			rest++;
		n = split(rest, it, 24);
		for (i = 0; i < n; i++) {
			if (strcmp(it[i].key, "format") == 0 && pl_format_parse(it[i].val, &c.format) == 0) continue;
			else if (strcmp(it[i].key, "nolz4") == 0) c.compress = 0;
			else if (strcmp(it[i].key, "size") == 0 && size(it[i].val, &c.width, &c.height) == 0) continue;
			else if (strcmp(it[i].key, "hold") == 0 && num(it[i].val, 0, 86400, &v) == 0) d->hold_s = (unsigned)v;
			else return bad(d, "unknown or bad item (format=F, nolz4, size=WxH, hold=S)", spec);
		}
		if ((err = pl_gud_open(&d->u.gud, &c)) != 0)
			return copy_msg(d, err, d->u.gud.msg);
		d->kind = PL_PORTDEV_GUD;
		pl_gud_port(&d->u.gud, &d->port);
		d->width = d->u.gud.width;
		d->height = d->u.gud.height;
		return 0;
	}
	if (strncmp(spec, "spi:", 4) == 0) {
		pl_spi_config c;
		pl_spi_panel panel;
		char dev[128] = "", chip[64] = "gpiochip0";
		n = split(spec + 4, it, 24);
		if (n == 0 || pl_spi_panel_parse(it[0].key, &panel) != 0)
			return bad(d, "the panel comes first: spi:st7789,... or spi:ili9341,...", spec);
		pl_spi_config_default(&c, panel);
		c.stop = stop;
		for (i = 1; i < n; i++) {
			const char *k = it[i].key, *val = it[i].val;
			if (strcmp(k, "dev") == 0) snprintf(dev, sizeof dev, "%s", val);
			else if (strcmp(k, "chip") == 0) snprintf(chip, sizeof chip, "%s", val);
			else if (strcmp(k, "dc") == 0 && num(val, 0, 4095, &v) == 0) c.dc = (int)v;
			else if (strcmp(k, "reset") == 0 && num(val, 0, 4095, &v) == 0) c.reset = (int)v;
			else if (strcmp(k, "bl") == 0 && num(val, 0, 4095, &v) == 0) c.backlight = (int)v;
			else if (strcmp(k, "te") == 0 && num(val, 0, 4095, &v) == 0) { c.te = (int)v; if (!c.te_timeout_ms) c.te_timeout_ms = 100; }
			else if (strcmp(k, "te-timeout") == 0 && num(val, 1, 60000, &v) == 0) c.te_timeout_ms = (int32_t)v;
			else if (strcmp(k, "size") == 0 && size(val, &c.width, &c.height) == 0) continue;
			else if (strcmp(k, "offset") == 0 && i + 1 < n && !it[i + 1].val[0] &&
			         num(val, 0, 320, &v) == 0) {
				long y;
				c.x_offset = (int32_t)v;
				if (num(it[i + 1].key, 0, 320, &y) != 0)
					return bad(d, "offset=X,Y", spec);
				c.y_offset = (int32_t)y;
				i++;
			}
			else if (strcmp(k, "rotate") == 0 && num(val, 0, 270, &v) == 0) c.rotate = (int)v;
			else if (strcmp(k, "speed") == 0 && num(val, 1000, 200000000, &v) == 0) c.speed_hz = (uint32_t)v;
			else if (strcmp(k, "mode") == 0 && num(val, 0, 3, &v) == 0) c.spi_mode = (uint8_t)v;
			else if (strcmp(k, "bgr") == 0 && num(val, 0, 1, &v) == 0) c.bgr = (int)v;
			else if (strcmp(k, "invert") == 0 && num(val, 0, 1, &v) == 0) c.invert = (int)v;
			else if (strcmp(k, "mirror") == 0) {
				c.mirror_x = strchr(val, 'x') != NULL;
				c.mirror_y = strchr(val, 'y') != NULL;
			}
			else if (strcmp(k, "hold") == 0 && num(val, 0, 86400, &v) == 0) d->hold_s = (unsigned)v;
			else return bad(d, "unknown or bad item (see --help)", spec);
		}
		if (!dev[0])
			return bad(d, "dev=/dev/spidevB.C is required", spec);
		if (c.dc < 0)
			return bad(d, "dc=LINE is required (the D/C line's offset on the GPIO chip)", spec);
		c.spidev = dev;
		c.gpiochip = chip;
		if ((err = pl_spi_open(&d->u.spi, &c)) != 0)
			return copy_msg(d, err, d->u.spi.msg);
		d->kind = PL_PORTDEV_SPI;
		pl_spi_port(&d->u.spi, &d->port);
		d->width = d->u.spi.width;
		d->height = d->u.spi.height;
		return 0;
	}
	return bad(d, "unknown port (fbdev, v4l2, gud, spi)", spec);
}

int pl_port_close_spec(pl_port_dev *d)
{
	int err = 0;
	if (d->kind != PL_PORTDEV_NONE && d->hold_s) {
		struct timespec t;
		t.tv_sec = (time_t)d->hold_s;
		t.tv_nsec = 0;
		nanosleep(&t, NULL);   /* a signal ends the hold early */
	}
	switch (d->kind) {
	case PL_PORTDEV_FBDEV: err = pl_fbdev_close(&d->u.fb); if (err) copy_msg(d, err, d->u.fb.msg); break;
	case PL_PORTDEV_V4L2: err = pl_v4l2_close(&d->u.v4l2); if (err) copy_msg(d, err, d->u.v4l2.msg); break;
	case PL_PORTDEV_GUD: err = pl_gud_close(&d->u.gud); break;
	case PL_PORTDEV_SPI: err = pl_spi_close(&d->u.spi); break;
	default: break;
	}
	d->kind = PL_PORTDEV_NONE;
	return err;
}
