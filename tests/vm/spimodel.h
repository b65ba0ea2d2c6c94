/* A command-level model of the ST7789 / ILI9341 controllers, for the SPI port's
** tests (on the host, and in the VM behind real GPIO lines): it takes the byte
** stream with the D/C level of each transfer, interprets the commands the port
** uses as the datasheets define them (SWRESET, SLPOUT, NORON, INVON/INVOFF,
** DISPON, CASET, RASET, RAMWR, MADCTL, COLMOD; others are logged), writes RAMWR
** pixels into its 240 x 320 frame memory through the MADCTL address mapping, and
** counts every violation (data without a command, pixels before 16-bit COLMOD,
** windows outside the RAM, more pixels than the window, a pixel split across a
** command, wrong parameter counts). */
#ifndef VM_SPIMODEL_H
#define VM_SPIMODEL_H

#include <stddef.h>
#include <stdint.h>

#define SPIM_W 240
#define SPIM_H 320

typedef struct spimodel {
	uint16_t ram[SPIM_H][SPIM_W];   /* RGB565 as received (first byte high) */
	uint8_t madctl, colmod;
	int cmd, nparam;                /* command taking parameters, -1 none */
	uint8_t param[16];
	uint16_t xs, xe, ys, ye, x, y;
	int half;                       /* a pixel's first byte is pending: -1 none */
	int sleeping, display_on, inverted, in_ramwr;
	unsigned resets, swresets, ramwr, transfers;
	unsigned long pixels, errors;
	char err[256];                  /* the first violation */
	char log[1024];                 /* command bytes in order, hex */
	size_t loglen;
} spimodel;

void spimodel_init(spimodel *m);
/* A hardware reset (RESET pulsed low). */
void spimodel_reset(spimodel *m);
/* One transfer: n bytes with D/C at level dc (0 command, 1 data). */
void spimodel_feed(spimodel *m, int dc, const uint8_t *p, size_t n);
/* The pixel a viewer sees at (gx, gy) of a w x h visible area at (ox, oy) of the
** RAM, on a module whose glass is mirrored (mirror_x, mirror_y). */
uint16_t spimodel_glass(const spimodel *m, int ox, int oy, int w, int h, int mirror_x, int mirror_y,
                        int gx, int gy);

#endif
