/* The ST7789 / ILI9341 controller model (see spimodel.h). Written from the command
** descriptions of the two datasheets (ST7789VW v1.0 ch. 9, ILI9341 v1.11 ch. 8),
** not from any driver. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "spimodel.h"

#if defined(__GNUC__)
static void violation(spimodel *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#endif
static void violation(spimodel *m, const char *fmt, ...)
{
	if (m->errors++ == 0) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(m->err, sizeof m->err, fmt, ap);
		va_end(ap);
	}
}

static void after_reset(spimodel *m)
{
	/* Reset values: MADCTL 0, COLMOD 0x66 (18 bits), sleep in, display off,
	** inversion off, full-RAM window. */
	m->madctl = 0;
	m->colmod = 0x66;
	m->sleeping = 1;
	m->display_on = 0;
	m->inverted = 0;
	m->xs = 0; m->xe = SPIM_W - 1;
	m->ys = 0; m->ye = SPIM_H - 1;
	m->cmd = -1;
	m->in_ramwr = 0;
	m->half = -1;
}

void spimodel_init(spimodel *m)
{
	memset(m, 0, sizeof *m);
	after_reset(m);
}

void spimodel_reset(spimodel *m)
{
	m->resets++;
	after_reset(m);
}

/* The MCU window's limits: with MV the column counter runs along the long side. */
static unsigned xlim(const spimodel *m) { return (m->madctl & 0x20) ? SPIM_H : SPIM_W; }
static unsigned ylim(const spimodel *m) { return (m->madctl & 0x20) ? SPIM_W : SPIM_H; }

static void put_pixel(spimodel *m, uint16_t v)
{
	unsigned col, row, mx = (m->madctl & 0x40) != 0, my = (m->madctl & 0x80) != 0;
	if (m->y > m->ye) {
		violation(m, "more pixels than the %u..%u x %u..%u window", m->xs, m->xe, m->ys, m->ye);
		return;
	}
	if (m->madctl & 0x20) {
		col = mx ? SPIM_W - 1u - m->y : m->y;
		row = my ? SPIM_H - 1u - m->x : m->x;
	} else {
		col = mx ? SPIM_W - 1u - m->x : m->x;
		row = my ? SPIM_H - 1u - m->y : m->y;
	}
	if (col < SPIM_W && row < SPIM_H)
		m->ram[row][col] = v;
	m->pixels++;
	if (m->x == m->xe) {
		m->x = m->xs;
		m->y++;
	} else {
		m->x++;
	}
}

static void logcmd(spimodel *m, uint8_t c)
{
	if (m->loglen + 4 < sizeof m->log)
		m->loglen += (size_t)snprintf(m->log + m->loglen, sizeof m->log - m->loglen, "%02x ", c);
}

/* Parameter counts of the commands the port sends (other commands: any). */
static int nparams(uint8_t c)
{
	switch (c) {
	case 0x2A: case 0x2B: return 4;
	case 0x36: case 0x3A: return 1;
	case 0x01: case 0x11: case 0x13: case 0x20: case 0x21: case 0x28: case 0x29: return 0;
	default: return -1;
	}
}

static void end_command(spimodel *m)
{
	/* A command ends when the next one starts: check what it got. */
	if (m->cmd >= 0 && m->cmd != 0x2C) {
		int want = nparams((uint8_t)m->cmd);
		if (want >= 0 && m->nparam != want)
			violation(m, "command 0x%02x got %d parameters, takes %d", m->cmd, m->nparam, want);
		if (m->cmd == 0x2A && m->nparam == 4) {
			unsigned s = (unsigned)m->param[0] << 8 | m->param[1], e = (unsigned)m->param[2] << 8 | m->param[3];
			if (s > e || e >= xlim(m))
				violation(m, "CASET %u..%u outside 0..%u", s, e, xlim(m) - 1);
			m->xs = (uint16_t)s; m->xe = (uint16_t)e;
		}
		if (m->cmd == 0x2B && m->nparam == 4) {
			unsigned s = (unsigned)m->param[0] << 8 | m->param[1], e = (unsigned)m->param[2] << 8 | m->param[3];
			if (s > e || e >= ylim(m))
				violation(m, "RASET %u..%u outside 0..%u", s, e, ylim(m) - 1);
			m->ys = (uint16_t)s; m->ye = (uint16_t)e;
		}
		if (m->cmd == 0x36 && m->nparam == 1)
			m->madctl = m->param[0];
		if (m->cmd == 0x3A && m->nparam == 1)
			m->colmod = m->param[0];
	}
	if (m->cmd == 0x2C && m->half >= 0)
		violation(m, "RAMWR ended in the middle of a pixel");
	m->half = -1;
	m->in_ramwr = 0;
	m->cmd = -1;
}

void spimodel_feed(spimodel *m, int dc, const uint8_t *p, size_t n)
{
	size_t i;
	m->transfers++;
	for (i = 0; i < n; i++) {
		uint8_t b = p[i];
		if (!dc) {
			end_command(m);
			logcmd(m, b);
			switch (b) {
			case 0x01: m->swresets++; after_reset(m); break;
			case 0x11: m->sleeping = 0; break;
			case 0x10: m->sleeping = 1; break;
			case 0x20: m->inverted = 0; break;
			case 0x21: m->inverted = 1; break;
			case 0x28: m->display_on = 0; break;
			case 0x29: m->display_on = 1; break;
			case 0x2C:
				if ((m->colmod & 0x0F) != 0x05)
					violation(m, "RAMWR with COLMOD 0x%02x (not 16 bits per pixel)", m->colmod);
				m->ramwr++;
				m->in_ramwr = 1;
				m->x = m->xs;
				m->y = m->ys;
				break;
			default: break;
			}
			m->cmd = b;
			m->nparam = 0;
			continue;
		}
		if (m->cmd < 0) {
			violation(m, "data byte 0x%02x without a command", b);
			continue;
		}
		if (m->in_ramwr) {
			if (m->half < 0) {
				m->half = b;
			} else {
				put_pixel(m, (uint16_t)(m->half << 8 | b));
				m->half = -1;
			}
			continue;
		}
		if (m->nparam < (int)sizeof m->param)
			m->param[m->nparam] = b;
		m->nparam++;
	}
}

uint16_t spimodel_glass(const spimodel *m, int ox, int oy, int w, int h, int mirror_x, int mirror_y,
                        int gx, int gy)
{
	int col = ox + (mirror_x ? w - 1 - gx : gx), row = oy + (mirror_y ? h - 1 - gy : gy);
	if (col < 0 || row < 0 || col >= SPIM_W || row >= SPIM_H)
		return 0;
	return m->ram[row][col];
}
