/* gudev: a GUD (Generic USB Display) device on FunctionFS, for the VM tests.
**
**   gudev FFS_DIR CONTROL_SOCKET GADGET_DIR [WIDTH HEIGHT]
**
** FFS_DIR is a mounted functionfs instance of the gadget at GADGET_DIR (configfs);
** the device answers the GUD control requests on ep0, receives SET_BUFFER + bulk
** transfers on ep1 (LZ4 blocks decompressed with liblz4) and keeps the picture it
** was sent. It speaks the protocol as include/drm/gud.h describes it; the VM test
** proves it against the kernel's own gud driver before the project's libusb host
** is tested with it.
**
** The control socket takes one command per connection and answers one line:
**   DUMP PATH          write "GUDFB W H FORMAT FRAMES\n" + the picture to PATH
**   STATS              counters, the request log, the state
**   SET k=v ...        formats=01,30,40,80 (hex)  lz4=0|1  maxbuf=N  stall=REQ:STATUS
**                      (the next request REQ (hex) is stalled and GET_STATUS says
**                      STATUS)  hang=0|1 (stop reading bulk data)  unplug=N (unbind
**                      the UDC after N more bulk bytes)  clearlog=1
**   REPLUG             bind the UDC again
**   QUIT
*/
#define _DEFAULT_SOURCE 1   /* htole32(), usleep() */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <endian.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <lz4.h>
#include "gudproto.h"

static struct {
	pthread_mutex_t mu;
	pthread_cond_t cv;
	/* configuration */
	uint8_t formats[16];
	unsigned nformats;
	unsigned lz4;
	uint32_t maxbuf, w, h;
	int stall_req;
	uint8_t stall_status;
	int hang;
	long unplug_after;
	/* state */
	uint8_t status;
	int enabled, ctrl_en, disp_en;
	int pending_fmt, fmt;          /* GUD format codes, -1 none */
	uint8_t *fb;
	size_t pitch;
	unsigned long frames, bytes, errors, setbufs, lz4_frames;
	char log[4096];
	size_t loglen;
	/* bulk hand-off */
	int armed;
	uint32_t bx, by, bw, bh, blen, bcomp, bclen;
	int bfmt;                      /* the format the armed request was checked against */
	int reading;                   /* the bulk thread is inside read() */
	pthread_t bulk;
	int quit;
} D;

static int ep0 = -1, ep1 = -1;
static const char *gadget_dir;

#if defined(__GNUC__)
static void logreq(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
#endif
static void logreq(const char *fmt, ...)
{
	va_list ap;
	char b[96];
	int n;
	va_start(ap, fmt);
	n = vsnprintf(b, sizeof b, fmt, ap);
	va_end(ap);
	if (n > 0 && D.loglen + (size_t)n + 2 < sizeof D.log) {
		memcpy(D.log + D.loglen, b, (size_t)n);
		D.loglen += (size_t)n;
		D.log[D.loglen++] = ' ';
		D.log[D.loglen] = '\0';
	}
}

static size_t fmt_pitch(int fmt, uint32_t w)
{
	switch (fmt) {
	case GUDP_FMT_R1: return (w + 7) / 8;
	case GUDP_FMT_R8: case GUDP_FMT_RGB332: return w;
	case GUDP_FMT_RGB565: return 2 * (size_t)w;
	case GUDP_FMT_RGB888: return 3 * (size_t)w;
	case GUDP_FMT_XRGB8888: case GUDP_FMT_ARGB8888: return 4 * (size_t)w;
	default: return 0;
	}
}

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static uint16_t rd16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static void wr32(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24); }
static void wr16(uint8_t *p, uint32_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }

static void set_udc(int bind)
{
	char path[800], name[256] = "";
	FILE *f;
	if (bind) {
		DIR *d = opendir("/sys/class/udc");
		struct dirent *e;
		while (d && (e = readdir(d)))
			if (e->d_name[0] != '.')
				snprintf(name, sizeof name, "%s", e->d_name);
		if (d)
			closedir(d);
	}
	snprintf(path, sizeof path, "%s/UDC", gadget_dir);
	f = fopen(path, "w");
	if (f) {
		fprintf(f, "%s\n", name);
		fclose(f);
	}
	fprintf(stderr, "gudev: %s the UDC\n", bind ? "bound" : "unbound");
}

/* ---- ep0 ----------------------------------------------------------------------------- */

static void stall(int in)
{
	char b;
	/* The opposite direction stalls the pending request. */
	if (in) { if (read(ep0, &b, 0) < 0) { /* expected: the stall */ } }
	else { if (write(ep0, &b, 0) < 0) { /* expected */ } }
}

static void reply(const void *buf, size_t n, uint16_t wlen)
{
	if (n > wlen)
		n = wlen;
	if (write(ep0, buf, n) < 0)
		fprintf(stderr, "gudev: ep0 write: %s\n", strerror(errno));
}

static int offered(int fmt)
{
	unsigned i;
	for (i = 0; i < D.nformats; i++)
		if (D.formats[i] == fmt)
			return 1;
	return 0;
}

static void handle_setup(const struct usb_ctrlrequest *s)
{
	int in = (s->bRequestType & USB_DIR_IN) != 0;
	uint8_t req = s->bRequest;
	uint16_t wlen = le16toh(s->wLength);
	uint8_t buf[512];
	size_t n = 0;

	pthread_mutex_lock(&D.mu);
	logreq("%02x", req);
	if ((s->bRequestType & USB_TYPE_MASK) != USB_TYPE_VENDOR) {
		pthread_mutex_unlock(&D.mu);
		stall(in);
		return;
	}
	if (D.stall_req == req) {
		D.stall_req = -1;
		D.status = D.stall_status;
		logreq("(stalled)");
		pthread_mutex_unlock(&D.mu);
		stall(in);
		return;
	}
	if (in) {
		memset(buf, 0, sizeof buf);
		switch (req) {
		case GUDP_GET_STATUS:
			buf[0] = D.status; n = 1;
			break;
		case GUDP_GET_DESCRIPTOR:
			wr32(buf, GUDP_MAGIC);
			buf[4] = 1;                                   /* version */
			wr32(buf + 5, GUDP_FLAG_STATUS_ON_SET);
			buf[9] = (uint8_t)(D.lz4 ? GUDP_LZ4 : 0);
			wr32(buf + 10, D.maxbuf);
			wr32(buf + 14, D.w); wr32(buf + 18, D.w);
			wr32(buf + 22, D.h); wr32(buf + 26, D.h);
			n = 30;
			break;
		case GUDP_GET_FORMATS:
			memcpy(buf, D.formats, D.nformats); n = D.nformats;
			break;
		case GUDP_GET_PROPERTIES: case GUDP_GET_CONNECTOR_PROPERTIES: case GUDP_GET_CONNECTOR_EDID:
			n = 0;
			break;
		case GUDP_GET_CONNECTORS:
			buf[0] = 0;                                   /* PANEL */
			wr32(buf + 1, 0); n = 5;
			break;
		case GUDP_GET_CONNECTOR_STATUS:
			buf[0] = GUDP_CONNECTOR_STATUS_CONNECTED; n = 1;
			break;
		case GUDP_GET_CONNECTOR_MODES:
			wr32(buf, D.w * D.h * 60 / 1000);            /* kHz */
			wr16(buf + 4, D.w); wr16(buf + 6, D.w + 16); wr16(buf + 8, D.w + 32); wr16(buf + 10, D.w + 48);
			wr16(buf + 12, D.h); wr16(buf + 14, D.h + 2); wr16(buf + 16, D.h + 4); wr16(buf + 18, D.h + 6);
			wr32(buf + 20, GUDP_MODE_FLAG_PREFERRED);
			n = 24;
			break;
		default:
			D.status = GUDP_STATUS_REQUEST_NOT_SUPPORTED;
			pthread_mutex_unlock(&D.mu);
			stall(1);
			return;
		}
		if (req != GUDP_GET_STATUS)
			D.status = GUDP_STATUS_OK;
		pthread_mutex_unlock(&D.mu);
		reply(buf, n, wlen);
		return;
	}
	pthread_mutex_unlock(&D.mu);
	/* OUT: take the data stage (or acknowledge a request without one) first. */
	if (wlen > sizeof buf) {
		stall(0);
		return;
	}
	if (read(ep0, buf, wlen) < 0) {
		fprintf(stderr, "gudev: ep0 read: %s\n", strerror(errno));
		return;
	}
	pthread_mutex_lock(&D.mu);
	D.status = GUDP_STATUS_OK;
	switch (req) {
	case GUDP_SET_CONNECTOR_FORCE_DETECT:
		break;
	case GUDP_SET_STATE_CHECK:
		if (wlen < 26 || (wlen - 26) % 10 || rd16(buf + 4) != D.w || rd16(buf + 12) != D.h ||
		    !offered(buf[24]) || buf[25] != 0) {
			D.status = GUDP_STATUS_INVALID_PARAMETER;
			D.pending_fmt = -1;
		} else {
			D.pending_fmt = buf[24];
		}
		break;
	case GUDP_SET_STATE_COMMIT:
		if (D.pending_fmt < 0) {
			D.status = GUDP_STATUS_PROTOCOL_ERROR;
			break;
		}
		if (D.pending_fmt != D.fmt || !D.fb) {
			D.fmt = D.pending_fmt;
			D.pitch = fmt_pitch(D.fmt, D.w);
			free(D.fb);
			D.fb = calloc(D.h, D.pitch);
		}
		break;
	case GUDP_SET_CONTROLLER_ENABLE:
		if (wlen != 1) D.status = GUDP_STATUS_INVALID_PARAMETER; else D.ctrl_en = buf[0];
		break;
	case GUDP_SET_DISPLAY_ENABLE:
		if (wlen != 1) D.status = GUDP_STATUS_INVALID_PARAMETER; else D.disp_en = buf[0];
		break;
	case GUDP_SET_BUFFER: {
		uint32_t x = rd32(buf), y = rd32(buf + 4), w = rd32(buf + 8), h = rd32(buf + 12);
		uint32_t len = rd32(buf + 16), comp = buf[20], clen = rd32(buf + 21);
		D.setbufs++;
		if (wlen != 25 || !D.fb || w == 0 || h == 0 || x >= D.w || y >= D.h || w > D.w - x ||
		    h > D.h - y || (D.fmt == GUDP_FMT_R1 && x % 8) || len != fmt_pitch(D.fmt, w) * h ||
		    (D.maxbuf && len > D.maxbuf) || (comp && (comp != GUDP_LZ4 || !D.lz4 || clen == 0 || clen > len))) {
			D.status = GUDP_STATUS_INVALID_PARAMETER;
			D.errors++;
			logreq("(bad %u,%u %ux%u len %u comp %u/%u)", x, y, w, h, len, comp, clen);
			break;
		}
		D.bx = x; D.by = y; D.bw = w; D.bh = h; D.blen = len; D.bcomp = comp; D.bclen = comp ? clen : len;
		D.bfmt = D.fmt;
		D.armed = 1;
		/* A host that sends a new SET_BUFFER has given up on the transfer the bulk
		** thread may still be reading: interrupt that read. */
		if (D.reading)
			pthread_kill(D.bulk, SIGUSR1);
		pthread_cond_broadcast(&D.cv);
		break;
	}
	default:
		D.status = GUDP_STATUS_REQUEST_NOT_SUPPORTED;
		break;
	}
	pthread_mutex_unlock(&D.mu);
}

static void *ep0_main(void *arg)
{
	(void)arg;
	for (;;) {
		struct usb_functionfs_event ev[4];
		ssize_t r = read(ep0, ev, sizeof ev);
		int i;
		if (r < 0) {
			if (errno == EINTR || errno == EAGAIN)
				continue;
			fprintf(stderr, "gudev: ep0 events: %s\n", strerror(errno));
			usleep(100000);
			continue;
		}
		for (i = 0; i < (int)(r / (ssize_t)sizeof ev[0]); i++) {
			switch (ev[i].type) {
			case FUNCTIONFS_ENABLE:
				pthread_mutex_lock(&D.mu);
				D.enabled = 1;
				pthread_cond_broadcast(&D.cv);
				pthread_mutex_unlock(&D.mu);
				break;
			case FUNCTIONFS_DISABLE: case FUNCTIONFS_UNBIND:
				pthread_mutex_lock(&D.mu);
				D.enabled = 0;
				D.armed = 0;
				pthread_mutex_unlock(&D.mu);
				break;
			case FUNCTIONFS_SETUP:
				handle_setup(&ev[i].u.setup);
				break;
			default:
				break;
			}
		}
	}
	return NULL;
}

/* ---- bulk ------------------------------------------------------------------------------- */

static void *bulk_main(void *arg)
{
	uint8_t *raw = NULL, *dec = NULL;
	size_t cap = 0;
	(void)arg;
	for (;;) {
		uint32_t x, y, w, h, len, comp, clen, got = 0, r;
		const uint8_t *src;
		int ok = 1, fmt;
		pthread_mutex_lock(&D.mu);
		while (!(D.armed && D.enabled && !D.hang) && !D.quit)
			pthread_cond_wait(&D.cv, &D.mu);
		if (D.quit) {
			pthread_mutex_unlock(&D.mu);
			break;
		}
		x = D.bx; y = D.by; w = D.bw; h = D.bh; len = D.blen; comp = D.bcomp; clen = D.bclen;
		fmt = D.bfmt;
		D.armed = 0;
		D.reading = 1;
		pthread_mutex_unlock(&D.mu);
		if (cap < len) {
			free(raw); free(dec);
			raw = malloc(len); dec = malloc(len);
			cap = raw && dec ? len : 0;
			if (!cap) { fprintf(stderr, "gudev: out of memory\n"); continue; }
		}
		/* Exactly the transfer's length: no zero-length packet follows a multiple of
		** the packet size, so a longer read would swallow the next transfer. */
		while (got < clen) {
			ssize_t k = read(ep1, raw + got, clen - got > 65536 ? 65536 : clen - got);
			if (k < 0 && errno == EINTR) {
				pthread_mutex_lock(&D.mu);
				k = D.armed;
				pthread_mutex_unlock(&D.mu);
				if (k) { fprintf(stderr, "gudev: transfer abandoned by the host\n"); ok = 0; break; }
				continue;
			}
			if (k <= 0) { fprintf(stderr, "gudev: bulk read: %s\n", k < 0 ? strerror(errno) : "EOF"); ok = 0; break; }
			got += (uint32_t)k;
		}
		src = raw;
		if (ok && comp) {
			int d = LZ4_decompress_safe((const char *)raw, (char *)dec, (int)clen, (int)len);
			if (d != (int)len) { fprintf(stderr, "gudev: LZ4 block gives %d bytes, not %u\n", d, len); ok = 0; }
			src = dec;
		}
		pthread_mutex_lock(&D.mu);
		D.reading = 0;
		if (ok && D.fb && fmt != D.fmt) {
			fprintf(stderr, "gudev: format changed under a transfer: dropped\n");
			ok = 0;
		}
		if (ok && D.fb) {
			size_t rp = fmt_pitch(D.fmt, w), off = fmt_pitch(D.fmt, x);
			if (D.fmt == GUDP_FMT_R1) off = x / 8;
			for (r = 0; r < h; r++)
				memcpy(D.fb + (size_t)(y + r) * D.pitch + off, src + (size_t)r * rp, rp);
			D.frames++;
			D.bytes += clen;
			if (comp) D.lz4_frames++;
		} else {
			D.errors++;
		}
		if (D.unplug_after >= 0) {
			D.unplug_after -= (long)clen;
			if (D.unplug_after <= 0) {
				D.unplug_after = -1;
				pthread_mutex_unlock(&D.mu);
				set_udc(0);
				continue;
			}
		}
		pthread_mutex_unlock(&D.mu);
	}
	free(raw);
	free(dec);
	return NULL;
}

/* ---- control socket ---------------------------------------------------------------------- */

static void do_set(char *args, char *out, size_t n)
{
	char *tok, *save = NULL;
	pthread_mutex_lock(&D.mu);
	for (tok = strtok_r(args, " \n", &save); tok; tok = strtok_r(NULL, " \n", &save)) {
		char *v = strchr(tok, '=');
		if (!v) continue;
		*v++ = '\0';
		if (strcmp(tok, "formats") == 0) {
			char *f, *s2 = NULL;
			D.nformats = 0;
			for (f = strtok_r(v, ",", &s2); f && D.nformats < 16; f = strtok_r(NULL, ",", &s2))
				D.formats[D.nformats++] = (uint8_t)strtoul(f, NULL, 16);
		} else if (strcmp(tok, "lz4") == 0) D.lz4 = (unsigned)atoi(v);
		else if (strcmp(tok, "maxbuf") == 0) D.maxbuf = (uint32_t)strtoul(v, NULL, 10);
		else if (strcmp(tok, "hang") == 0) {
			/* Back from a hang the host has given up on the transfer it armed. */
			D.hang = atoi(v);
			if (!D.hang)
				D.armed = 0;
			pthread_cond_broadcast(&D.cv);
		}
		else if (strcmp(tok, "unplug") == 0) D.unplug_after = atol(v);
		else if (strcmp(tok, "clearlog") == 0) { D.loglen = 0; D.log[0] = '\0'; }
		else if (strcmp(tok, "stall") == 0) {
			char *c = strchr(v, ':');
			D.stall_req = (int)strtol(v, NULL, 16);
			D.stall_status = (uint8_t)(c ? atoi(c + 1) : GUDP_STATUS_ERROR);
		}
	}
	pthread_mutex_unlock(&D.mu);
	snprintf(out, n, "OK");
}

static void *ctl_main(void *arg)
{
	int ls = *(int *)arg;
	for (;;) {
		char line[512], out[4608];
		ssize_t k;
		int c = accept(ls, NULL, NULL);
		if (c < 0) { if (errno == EINTR) continue; break; }
		k = read(c, line, sizeof line - 1);
		if (k <= 0) { close(c); continue; }
		line[k] = '\0';
		out[0] = '\0';
		if (strncmp(line, "DUMP ", 5) == 0) {
			char *p = line + 5, *nl = strchr(p, '\n');
			FILE *f;
			if (nl) *nl = '\0';
			pthread_mutex_lock(&D.mu);
			f = fopen(p, "wb");
			if (f && D.fb) {
				fprintf(f, "GUDFB %u %u %d %lu\n", D.w, D.h, D.fmt, D.frames);
				fwrite(D.fb, D.pitch, D.h, f);
				snprintf(out, sizeof out, "OK frames=%lu", D.frames);
			} else {
				snprintf(out, sizeof out, "ERR %s", D.fb ? strerror(errno) : "no picture yet");
			}
			if (f) fclose(f);
			pthread_mutex_unlock(&D.mu);
		} else if (strncmp(line, "STATS", 5) == 0) {
			pthread_mutex_lock(&D.mu);
			snprintf(out, sizeof out, "OK frames=%lu lz4=%lu setbufs=%lu errors=%lu bytes=%lu fmt=%d ctrl=%d disp=%d enabled=%d log=%s",
			         D.frames, D.lz4_frames, D.setbufs, D.errors, D.bytes, D.fmt, D.ctrl_en, D.disp_en,
			         D.enabled, D.log);
			pthread_mutex_unlock(&D.mu);
		} else if (strncmp(line, "SET ", 4) == 0) {
			do_set(line + 4, out, sizeof out);
		} else if (strncmp(line, "REPLUG", 6) == 0) {
			set_udc(1);
			snprintf(out, sizeof out, "OK");
		} else if (strncmp(line, "QUIT", 4) == 0) {
			if (write(c, "OK\n", 3) < 0) {}
			close(c);
			exit(0);
		} else {
			snprintf(out, sizeof out, "ERR unknown command");
		}
		strncat(out, "\n", sizeof out - strlen(out) - 1);
		if (write(c, out, strlen(out)) < 0) {}
		close(c);
	}
	return NULL;
}

static void on_usr1(int sig) { (void)sig; }

/* ---- descriptors and main ------------------------------------------------------------------- */

static int write_descriptors(void)
{
	struct {
		struct usb_functionfs_descs_head_v2 h;
		__le32 fs_count, hs_count;
		struct { struct usb_interface_descriptor i; struct usb_endpoint_descriptor_no_audio e; }
			__attribute__((packed)) fs, hs;
	} __attribute__((packed)) d;
	struct {
		struct usb_functionfs_strings_head h;
		__le16 lang;
		char s[sizeof "GUD test display"];
	} __attribute__((packed)) str;

	memset(&d, 0, sizeof d);
	d.h.magic = htole32(FUNCTIONFS_DESCRIPTORS_MAGIC_V2);
	d.h.length = htole32(sizeof d);
	d.h.flags = htole32(FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC);
	d.fs_count = htole32(2);
	d.hs_count = htole32(2);
	d.fs.i.bLength = USB_DT_INTERFACE_SIZE;
	d.fs.i.bDescriptorType = USB_DT_INTERFACE;
	d.fs.i.bNumEndpoints = 1;
	d.fs.i.bInterfaceClass = USB_CLASS_VENDOR_SPEC;
	d.fs.i.iInterface = 1;
	d.fs.e.bLength = USB_DT_ENDPOINT_SIZE;
	d.fs.e.bDescriptorType = USB_DT_ENDPOINT;
	d.fs.e.bEndpointAddress = 1 | USB_DIR_OUT;
	d.fs.e.bmAttributes = USB_ENDPOINT_XFER_BULK;
	d.fs.e.wMaxPacketSize = htole16(64);
	d.hs = d.fs;
	d.hs.e.wMaxPacketSize = htole16(512);

	memset(&str, 0, sizeof str);
	str.h.magic = htole32(FUNCTIONFS_STRINGS_MAGIC);
	str.h.length = htole32(sizeof str);
	str.h.str_count = htole32(1);
	str.h.lang_count = htole32(1);
	str.lang = htole16(0x0409);
	memcpy(str.s, "GUD test display", sizeof str.s);

	if (write(ep0, &d, sizeof d) != (ssize_t)sizeof d) {
		fprintf(stderr, "gudev: descriptors: %s\n", strerror(errno));
		return -1;
	}
	if (write(ep0, &str, sizeof str) != (ssize_t)sizeof str) {
		fprintf(stderr, "gudev: strings: %s\n", strerror(errno));
		return -1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	char path[512];
	struct sockaddr_un a;
	pthread_t t0, t1, t2;
	int ls;

	if (argc < 4) {
		fprintf(stderr, "usage: gudev FFS_DIR CONTROL_SOCKET GADGET_DIR [WIDTH HEIGHT]\n");
		return 2;
	}
	gadget_dir = argv[3];
	pthread_mutex_init(&D.mu, NULL);
	pthread_cond_init(&D.cv, NULL);
	D.w = argc > 5 ? (uint32_t)atoi(argv[4]) : 320;
	D.h = argc > 5 ? (uint32_t)atoi(argv[5]) : 240;
	D.formats[0] = GUDP_FMT_XRGB8888;
	D.formats[1] = GUDP_FMT_RGB565;
	D.nformats = 2;
	D.lz4 = 1;
	D.stall_req = -1;
	D.unplug_after = -1;
	D.pending_fmt = D.fmt = -1;

	snprintf(path, sizeof path, "%s/ep0", argv[1]);
	ep0 = open(path, O_RDWR);
	if (ep0 < 0 || write_descriptors() != 0) {
		fprintf(stderr, "gudev: %s: %s\n", path, strerror(errno));
		return 1;
	}
	snprintf(path, sizeof path, "%s/ep1", argv[1]);
	ep1 = open(path, O_RDWR);
	if (ep1 < 0) {
		fprintf(stderr, "gudev: %s: %s\n", path, strerror(errno));
		return 1;
	}
	ls = socket(AF_UNIX, SOCK_STREAM, 0);
	memset(&a, 0, sizeof a);
	a.sun_family = AF_UNIX;
	snprintf(a.sun_path, sizeof a.sun_path, "%s", argv[2]);
	unlink(argv[2]);
	if (ls < 0 || bind(ls, (struct sockaddr *)&a, sizeof a) != 0 || listen(ls, 4) != 0) {
		fprintf(stderr, "gudev: control socket %s: %s\n", argv[2], strerror(errno));
		return 1;
	}
	{
		struct sigaction sa;
		memset(&sa, 0, sizeof sa);
		sa.sa_handler = on_usr1;          /* no SA_RESTART: it interrupts read() */
		sigemptyset(&sa.sa_mask);
		sigaction(SIGUSR1, &sa, NULL);
		signal(SIGPIPE, SIG_IGN);
	}
	pthread_create(&t0, NULL, ep0_main, NULL);
	pthread_create(&t1, NULL, bulk_main, NULL);
	D.bulk = t1;
	pthread_create(&t2, NULL, ctl_main, &ls);
	fprintf(stderr, "gudev: ready, %ux%u\n", D.w, D.h);
	pthread_join(t2, NULL);
	return 0;
}
