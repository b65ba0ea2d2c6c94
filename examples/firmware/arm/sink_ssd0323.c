/* The sink on a real (emulated) SPI panel: the lm3s6965evb's OLED, an SSD0323
** (128x64 shown, 4-bit grey, two pixels a byte, high nibble = left pixel) on SSI0
** (a PL022 SPI controller) with its D/C line on GPIO PC7.
**
** Each line: a column window 0..63 (bytes) and a row window y..y, then the line's
** 64 bytes as data. Setting the row per line is what lets the renderer emit rows in
** any order (raster or interlaced) with no frame buffer anywhere.
**
** This is the seam (fw.h) for one board: a port to another panel changes the
** register addresses and the command bytes; with DMA, fw_sink_line would start
** the transfer and fw_sink_sync wait for it (and fw_sink_line_buffers return 2).
** Written against QEMU's model (hw/display/ssd0323.c): it implements 0x15, 0x75
** and 0xA0; the real EVB revision has an SSD1329 and needs its own init.
*/
#include "fw.h"

#define REG(a) (*(volatile uint32_t *)(a))

/* system control: clock gating (QEMU does not enforce it; a real chip does) */
#define SYSCTL_RCGC1 REG(0x400FE104u)     /* bit 4: SSI0 */
#define SYSCTL_RCGC2 REG(0x400FE108u)     /* bits 0..6: GPIO ports A..G */

/* SSI0, a PL022 */
#define SSI0_CR0 REG(0x40008000u)
#define SSI0_CR1 REG(0x40008004u)
#define SSI0_DR REG(0x40008008u)
#define SSI0_SR REG(0x4000800Cu)
#define SSI0_CPSR REG(0x40008010u)
#define SSI_SR_TNF (1u << 1)              /* transmit FIFO not full */
#define SSI_SR_RNE (1u << 2)              /* receive FIFO not empty */

/* GPIO port C: PC7 = OLED D/C (1 data, 0 command); the data register is masked
** by address bits 9..2, so 0x40006000 + (0x80 << 2) reaches only PC7. */
#define GPIOC_PC7 REG(0x40006200u)
#define GPIOC_DIR REG(0x40006400u)
#define GPIOC_DEN REG(0x4000651Cu)
/* GPIO port A: SSI0 pins PA2..PA5 to their alternate function */
#define GPIOA_AFSEL REG(0x40004420u)
#define GPIOA_DEN REG(0x4000451Cu)

#define OLED_W 128
#define OLED_H 64

static int ready;

static void spi_byte(uint8_t b)
{
	while (!(SSI0_SR & SSI_SR_TNF)) {}
	SSI0_DR = b;
	/* Every byte sent clocks one in: drain it, or the FIFO fills and stalls. */
	while (!(SSI0_SR & SSI_SR_RNE)) {}
	(void)SSI0_DR;
}

static void oled_cmd(const uint8_t *c, unsigned n)
{
	GPIOC_PC7 = 0;
	while (n--) spi_byte(*c++);
}

static void oled_init(void)
{
	static const uint8_t init[] = {
		0xAE,             /* display off while setting up */
		0xA0, 0x00,       /* remap: horizontal address increment */
		0xAF              /* display on */
	};
	SYSCTL_RCGC1 |= 1u << 4;
	SYSCTL_RCGC2 |= (1u << 0) | (1u << 2) | (1u << 3);
	GPIOA_AFSEL |= 0x3Cu;
	GPIOA_DEN |= 0x3Cu;
	GPIOC_DIR |= 0x80u;     /* the model ignores D/C writes before this */
	GPIOC_DEN |= 0x80u;
	SSI0_CR1 = 0;           /* disabled while configuring */
	SSI0_CPSR = 2;
	SSI0_CR0 = 0xC7;        /* SPI (Motorola) mode 3, 8-bit frames */
	SSI0_CR1 = 2;           /* SSE: enable, master */
	oled_cmd(init, sizeof init);
	ready = 1;
}

int fw_sink_begin(const pl_frame_info *fi, const char *tag)
{
	(void)tag;
	if (fi->width != OLED_W || fi->height != OLED_H || fi->format != PL_FMT_GRAY4)
		return PL_ERR_UNSUPPORTED;
	if (!ready) oled_init();
	return 0;
}

int fw_sink_line(int32_t y, const uint8_t *px, size_t nbytes)
{
	uint8_t win[6];
	if (y < 0 || y >= OLED_H || nbytes != OLED_W / 2) return PL_ERR_ARG;
	win[0] = 0x15; win[1] = 0; win[2] = OLED_W / 2 - 1;   /* columns (bytes) */
	win[3] = 0x75; win[4] = (uint8_t)y; win[5] = (uint8_t)y;
	oled_cmd(win, sizeof win);
	GPIOC_PC7 = 0x80;
	while (nbytes--) spi_byte(*px++);
	return 0;
}

int fw_sink_sync(void)
{
	return 0;    /* polled SPI: every byte has left when fw_sink_line returns */
}

int fw_sink_end(void)
{
	return 0;
}

unsigned fw_sink_line_buffers(void)
{
	return 1;
}
