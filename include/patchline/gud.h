/* The GUD port: a user-space host for the Generic USB Display protocol (the Linux
** kernel's gud driver and the gud-pico firmware speak it), over libusb.
**
**   pl_gud g; pl_gud_config c; pl_port port;
**   pl_gud_config_default(&c);                // any device the kernel driver binds
**   if (pl_gud_open(&g, &c) != 0) { fprintf(stderr, "%s\n", g.msg); ... }
**   pl_gud_port(&g, &port);                   // raster order, g.format
**   ... pl_render(..., &port, ...) at g.width x g.height, once per frame ...
**   pl_gud_close(&g);
**
** Open: finds the device (VID:PID 1d50:614d, 16d0:10a9 or 1209:4fb3 as the kernel
** driver does, or the one given) with a vendor-class (0xFF) interface and a bulk
** OUT endpoint (read from the configuration descriptor, never assumed), detaches
** a kernel driver bound to it (re-attached on close) and claims it; reads the
** display descriptor (magic, version 1), the formats, properties, connectors,
** connector properties, forces a detect and reads the connector status and modes;
** picks the preferred mode (or the one asked for) and a format; sends STATE_CHECK
** and, as the kernel driver does, CONTROLLER_ENABLE, STATE_COMMIT, DISPLAY_ENABLE.
** Frames: the port takes rows in raster order and sends them as bands of lines, a
** SET_BUFFER request then one bulk transfer per band, bands no larger than the
** device's max_buffer_size; each band is LZ4-compressed (liblz4, one raw block)
** when the device supports it and the block is smaller.
** Formats: R1 (mono1, dithered by the core), R8 (gray8), RGB332, RGB565,
** RGB888 (bgr888 bytes), XRGB8888; by default the richest the device offers.
** Errors: a stalled request is followed by GET_STATUS, whose code is reported
** (devices with STATUS_ON_SET get GET_STATUS after every SET); every transfer has
** a timeout (PL_ERR_TIMEOUT); a device unplugged mid-frame gives PL_ERR_DEVICE
** and every later call fails the same way until close(), which always works.
*/
#ifndef PATCHLINE_GUD_H
#define PATCHLINE_GUD_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include "port.h"

#define PL_GUD_MAX_FORMATS 32
#define PL_GUD_MAX_MODES 16

typedef struct pl_gud_mode {
	uint32_t clock_khz;
	uint16_t hdisplay, hsync_start, hsync_end, htotal;
	uint16_t vdisplay, vsync_start, vsync_end, vtotal;
	uint32_t flags;               /* GUD mode flags; bit 10: preferred */
} pl_gud_mode;

typedef struct pl_gud_config {
	uint16_t vid, pid;            /* 0:0: the IDs the kernel driver binds */
	pl_format format;             /* PL_FMT_COUNT (default): the richest offered */
	int compress;                 /* 1 (default): LZ4 when the device supports it */
	int32_t width, height;        /* 0: the preferred mode */
	int connector;                /* default 0 */
	int32_t timeout_ms;           /* every transfer; default 3000 */
	volatile sig_atomic_t *stop;  /* when set, line() fails with PL_ERR_INTR */
} pl_gud_config;

typedef struct pl_gud {
	/* Read-only for the caller after a successful open. */
	int32_t width, height;
	pl_format format;
	uint8_t gud_format;           /* the protocol's code of it */
	uint16_t vid, pid;
	uint8_t version, compression; /* device's descriptor */
	uint32_t flags, max_buffer_size;
	uint32_t min_width, max_width, min_height, max_height;
	uint8_t formats[PL_GUD_MAX_FORMATS];
	unsigned nformats, nproperties, nconnectors, nconn_properties, nmodes;
	pl_gud_mode modes[PL_GUD_MAX_MODES];
	uint8_t connector_status;
	int compressing;              /* LZ4 in use */
	int detached;                 /* a kernel driver was detached from the interface */
	int gone;                     /* the device went away */
	uint32_t frames, bands, bands_compressed;
	uint64_t bytes_raw, bytes_sent;
	uint8_t last_status;          /* the last GET_STATUS answer */
	char msg[320];
	/* Private. */
	void *ctx_, *dev_;            /* libusb_context, libusb_device_handle */
	int iface_, claimed_, connector_;
	uint8_t ep_out_;
	int32_t timeout_ms_, fw_, fh_, band_y_, band_n_, band_max_;
	size_t pitch_;
	uint8_t *band_, *lz4_;
	size_t lz4_cap_;
	volatile sig_atomic_t *stop_;
} pl_gud;

/* Defaults: the kernel driver's IDs, the richest format, LZ4 on, preferred mode,
** connector 0, 3000 ms timeouts, no stop flag. */
void pl_gud_config_default(pl_gud_config *c);

/* Finds, claims and sets up the device. Returns 0 or PL_ERR_NODEV (no GUD device),
** PL_ERR_PERM (no access to it), PL_ERR_UNSUPPORTED (protocol version, no usable
** format or mode, disconnected display), PL_ERR_DEVICE (a request failed: msg
** names it and the device's status), PL_ERR_TIMEOUT. Nothing stays claimed on
** error. */
int pl_gud_open(pl_gud *g, const pl_gud_config *c);

/* The port: format g->format, raster order; frames up to g->width x g->height
** (a smaller frame goes to the top left). */
void pl_gud_port(pl_gud *g, pl_port *port);

/* Turns the display and controller off (if the device is still there), releases
** the interface, re-attaches a detached kernel driver, closes. Safe on a zeroed
** or closed struct. */
int pl_gud_close(pl_gud *g);

/* The protocol's status code as text ("invalid parameter" ...). */
const char *pl_gud_status_str(uint8_t status);

#endif
