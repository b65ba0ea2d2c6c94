/* The analysis legend, drawn by the core into the bottom rows of the picture, one
** row at a time from pl_line_end() (so every port shows it): a dark panel with the
** mode's title (and "P5-P95" when the range is automatic), then either a colour
** bar of the frame's map with tick labels, colour swatches with labels (draft,
** continuity), or the title alone (zebra, highlight: the stripe period). Text is
** a built-in 5x7 bitmap font (glyphs in the style of the HD44780 character ROM),
** scaled by 1, 2 or 3 with the image width.
*/
#include "ana.h"

/* 5x7 glyphs, one byte a row (top first), bit 4 = leftmost column. */
static const uint8_t font[][7] = {
	{ 0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E }, /* 0 */
	{ 0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E }, /* 1 */
	{ 0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F }, /* 2 */
	{ 0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E }, /* 3 */
	{ 0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02 }, /* 4 */
	{ 0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E }, /* 5 */
	{ 0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E }, /* 6 */
	{ 0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08 }, /* 7 */
	{ 0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E }, /* 8 */
	{ 0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C }, /* 9 */
	{ 0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11 }, /* A */
	{ 0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E }, /* B */
	{ 0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E }, /* C */
	{ 0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C }, /* D */
	{ 0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F }, /* E */
	{ 0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10 }, /* F */
	{ 0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F }, /* G */
	{ 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11 }, /* H */
	{ 0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E }, /* I */
	{ 0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C }, /* J */
	{ 0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11 }, /* K */
	{ 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F }, /* L */
	{ 0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11 }, /* M */
	{ 0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11 }, /* N */
	{ 0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E }, /* O */
	{ 0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10 }, /* P */
	{ 0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D }, /* Q */
	{ 0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11 }, /* R */
	{ 0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E }, /* S */
	{ 0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04 }, /* T */
	{ 0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E }, /* U */
	{ 0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04 }, /* V */
	{ 0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A }, /* W */
	{ 0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11 }, /* X */
	{ 0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04 }, /* Y */
	{ 0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F }, /* Z */
	{ 0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00 }, /* - */
	{ 0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00 }, /* + */
	{ 0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C }, /* . */
	{ 0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E }, /* e */
	{ 0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00 }, /* = */
	{ 0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00 }, /* / */
	{ 0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03 }, /* % */
	{ 0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00 }, /* : */
	{ 0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02 }, /* ( */
	{ 0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08 }, /* ) */
	{ 0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02 }, /* < */
	{ 0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08 }, /* > */
};

static const char font_other[] = "-+.e=/%:()<>";

/* Glyph of c, or -1 (space and anything unknown: blank). */
static int glyph(char c)
{
	unsigned i;
	if (c >= '0' && c <= '9')
		return c - '0';
	if (c >= 'A' && c <= 'Z')
		return 10 + (c - 'A');
	if (c >= 'a' && c <= 'z' && c != 'e')
		return 10 + (c - 'a');
	for (i = 0; font_other[i]; i++)
		if (font_other[i] == c)
			return 36 + (int)i;
	return -1;
}

static size_t slen(const char *s)
{
	size_t n = 0;
	while (s[n])
		n++;
	return n;
}

static void scat(char *d, size_t n, const char *s)
{
	size_t k = slen(d);
	while (*s && k + 1 < n)
		d[k++] = *s++;
	d[k] = '\0';
}

/* ---- numbers ---------------------------------------------------------------------- */

void pl_ana_format(xf v, char *buf, size_t n)
{
	char t[24], dg[4];
	size_t k = 0;
	int32_t d, p, i;
	int64_t m3;
	xf a, x;
	if (n == 0)
		return;
	buf[0] = '\0';
	if (!v.m) {
		scat(buf, n, "0");
		return;
	}
	a = xf_abs(v);
	/* a in [2^(e+29), 2^(e+30)): decimal exponent of the leading digit, then
	** x = a / 10^(d - 2) in [100, 1000) after a correction step */
	d = (int32_t)pl_asr64((int64_t)(a.e + 29) * 1233, 12);
	for (;;) {
		x = a;
		p = d - 2;
		for (i = 0; i < (p < 0 ? -p : p); i++)
			x = p < 0 ? xf_mul(x, xf_int(10)) : xf_div(x, xf_int(10));
		m3 = xf_fixed(x, 0);
		if (m3 >= 1000)
			d++;
		else if (m3 < 100)
			d--;
		else
			break;
		if (d > 400 || d < -400) {   /* cannot happen for an xf; stay safe */
			m3 = 100;
			break;
		}
	}
	dg[0] = (char)('0' + m3 / 100);
	dg[1] = (char)('0' + m3 / 10 % 10);
	dg[2] = (char)('0' + m3 % 10);
	dg[3] = '\0';
	if (v.m < 0)
		t[k++] = '-';
	if (d >= -3 && d <= 4) {
		if (d < 0) {
			t[k++] = '0';
			t[k++] = '.';
			for (i = 0; i < -d - 1; i++)
				t[k++] = '0';
			for (i = 0; i < 3; i++)
				t[k++] = dg[i];
		} else {
			for (i = 0; i < 3 || i <= d; i++) {
				if (i == d + 1)
					t[k++] = '.';
				t[k++] = i < 3 ? dg[i] : '0';
			}
		}
	} else {
		t[k++] = dg[0];
		t[k++] = '.';
		t[k++] = dg[1];
		t[k++] = dg[2];
	}
	t[k] = '\0';
	/* trailing zeros of a fraction */
	{
		size_t j, dot = k;
		for (j = 0; j < k; j++)
			if (t[j] == '.')
				dot = j;
		if (dot < k) {
			while (k > dot + 1 && t[k - 1] == '0')
				k--;
			if (k == dot + 1)
				k--;
			t[k] = '\0';
		}
	}
	if (!(d >= -3 && d <= 4)) {
		int32_t e = d < 0 ? -d : d;
		t[k++] = 'e';
		if (d < 0)
			t[k++] = '-';
		if (e >= 100)
			t[k++] = (char)('0' + e / 100);
		if (e >= 10)
			t[k++] = (char)('0' + e / 10 % 10);
		t[k++] = (char)('0' + e % 10);
		t[k] = '\0';
	}
	scat(buf, n, t);
}

/* ---- layout ------------------------------------------------------------------------ */

#define PANEL C8V(0x20)
#define INK C8V(0xf0)
#define C8V(v) ((pl_c15)(((v) * 32768 + 127) / 255))

static int32_t text_w(const pl_ana *a, const char *s)
{
	int32_t n = (int32_t)slen(s);
	return n ? n * 6 * a->sc - a->sc : 0;
}

static const char *const titles[PL_ANALYSIS_COUNT] = {
	"", "GAUSS K", "MEAN H", "KMIN", "KMAX", "RADIUS", "ZEBRA", "HIGHLIGHT", "ISOPHOTE N.L",
	"DRAFT", "CONTINUITY"
};

static void add_label(pl_ana *a, const char *text, int32_t tick, const pl_c15 *rgb)
{
	ana_label *l;
	if (a->nlab >= ANA_TICKS)
		return;
	l = &a->lab[a->nlab++];
	l->text[0] = '\0';
	scat(l->text, sizeof l->text, text);
	l->tick = tick;
	l->x = 0;
	if (rgb) {
		l->rgb[0] = rgb[0];
		l->rgb[1] = rgb[1];
		l->rgb[2] = rgb[2];
	}
}

/* The bar pixel of value v. */
static int32_t bar_pos(const pl_ana *a, xf v)
{
	xf f = xf_div(xf_sub(v, a->lo), xf_sub(a->hi, a->lo));
	int64_t q = xf_fixed(xf_mul(f, xf_int(a->bar_x1 - a->bar_x0)), 0);
	if (q < 0) q = 0;
	if (q > a->bar_x1 - a->bar_x0 - 1) q = a->bar_x1 - a->bar_x0 - 1;
	return a->bar_x0 + (int32_t)q;
}

static int overlaps(const pl_ana *a, const ana_label *l, unsigned upto)
{
	unsigned i;
	int32_t w = text_w(a, l->text);
	for (i = 0; i < upto; i++) {
		const ana_label *o = &a->lab[i];
		if (o->tick >= 0 && l->x < o->x + text_w(a, o->text) + 6 * a->sc && o->x < l->x + w + 6 * a->sc)
			return 1;
	}
	return 0;
}

void pl_ana_legend_setup(pl_frame *fr, pl_ana *a)
{
	int32_t W = fr->width, H = fr->height, sc, content, x;
	int type;
	char num[ANA_LABEL];
	unsigned i;
	if (!a->legend)
		return;
	sc = W >= 1200 ? 3 : W >= 560 ? 2 : 1;
	a->sc = sc;
	type = a->map == MAP_SEQ || a->map == MAP_DIV || a->map == MAP_STEP ? LEG_BAR
	     : a->map == MAP_DRAFT || a->mode == PL_ANALYSIS_CONTINUITY ? LEG_SWATCH : LEG_TEXT;
	content = type == LEG_BAR ? 8 * sc + 2 * sc + 7 * sc : 7 * sc;
	a->py1 = H - 2 * sc;
	a->py0 = a->py1 - content - 4 * sc;
	if (W < 64 || a->py0 < 0) {
		a->legend = 0;
		return;
	}
	a->title[0] = '\0';
	scat(a->title, sizeof a->title, titles[a->mode]);
	if (a->mode == PL_ANALYSIS_ZEBRA || a->mode == PL_ANALYSIS_HIGHLIGHT) {
		xf per = a->mode == PL_ANALYSIS_ZEBRA ? xf_make(a->zstep, -32)
		                                      : xf_ldexp(xf_div(xf_int(1), a->hinv), -a->k);
		pl_ana_format(per, num, sizeof num);
		scat(a->title, sizeof a->title, " ");
		scat(a->title, sizeof a->title, num);
		if (a->mode == PL_ANALYSIS_ZEBRA)
			scat(a->title, sizeof a->title, " DEG");
	}
	if (a->automatic) {
		char pc[4];
		uint32_t q = a->p->pct ? a->p->pct : 5;
		scat(a->title, sizeof a->title, " P");
		pc[0] = (char)(q >= 10 ? '0' + q / 10 : '0' + q);
		pc[1] = (char)(q >= 10 ? '0' + q % 10 : '\0');
		pc[2] = '\0';
		scat(a->title, sizeof a->title, pc);
		scat(a->title, sizeof a->title, "-P");
		pc[0] = (char)('0' + (100 - q) / 10);
		pc[1] = (char)('0' + (100 - q) % 10);
		scat(a->title, sizeof a->title, pc);
	}
	a->px0 = 2 * sc;
	a->title_x = a->px0 + 2 * sc;
	a->bar_y0 = a->py0 + 2 * sc;
	a->nlab = 0;
	if (type == LEG_BAR) {
		a->px1 = W - 2 * sc;
		a->bar_y1 = a->bar_y0 + 8 * sc;
		a->lab_y0 = a->bar_y1 + 2 * sc;
		a->bar_x0 = a->title_x + text_w(a, a->title) + 6 * sc;
		a->bar_x1 = a->px1 - 14 * sc;
		if (a->bar_x1 - a->bar_x0 < 48 * sc) {   /* too narrow for the title */
			a->title[0] = '\0';
			a->bar_x0 = a->px0 + 14 * sc;
		}
		if (a->bar_x1 - a->bar_x0 < 16) {
			a->legend = 0;
			return;
		}
		/* ticks: the ends, then 0 (diverging) or the middle */
		pl_ana_format(a->lo, num, sizeof num);
		add_label(a, num, a->bar_x0, NULL);
		pl_ana_format(a->hi, num, sizeof num);
		add_label(a, num, a->bar_x1 - 1, NULL);
		if (a->map == MAP_DIV) {
			if (a->lo.m < 0 && a->hi.m > 0)
				add_label(a, "0", bar_pos(a, xf_make(0, 0)), NULL);
		} else {
			xf mid = xf_ldexp(xf_add(a->lo, a->hi), -1);
			pl_ana_format(mid, num, sizeof num);
			add_label(a, num, bar_pos(a, mid), NULL);
		}
		for (i = 0; i < a->nlab; i++) {
			ana_label *l = &a->lab[i];
			int32_t w = text_w(a, l->text);
			l->x = l->tick - w / 2;
			if (l->x < a->px0 + sc)
				l->x = a->px0 + sc;
			if (l->x + w > a->px1 - sc)
				l->x = a->px1 - sc - w;
			if (i >= 2 && overlaps(a, l, i))
				l->tick = -1;          /* dropped */
		}
	} else {
		/* swatches after the title, or the title alone */
		x = a->title_x + text_w(a, a->title) + 6 * sc;
		a->bar_y1 = a->bar_y0 + 7 * sc;
		a->lab_y0 = a->bar_y0;
		if (type == LEG_SWATCH) {
			static const char *const cont_text[3] = { "G2", "G1", "KINK/GAP" };
			static const pl_c15 cont_c[3][3] = {
				{ C8V(0x1a), C8V(0xc8), C8V(0x1a) }, { C8V(0xff), C8V(0xd8), C8V(0x00) },
				{ C8V(0xe8), C8V(0x10), C8V(0x10) }
			};
			for (i = 0; i < 3; i++) {
				char t[ANA_LABEL];
				pl_c15 c[3];
				t[0] = '\0';
				if (a->map == MAP_DRAFT) {
					xf dd = xf_make(a->draft, -32);
					pl_ana_format(dd, num, sizeof num);
					if (i == 0) { scat(t, sizeof t, "<-"); scat(t, sizeof t, num); }
					if (i == 1) { scat(t, sizeof t, "+-"); scat(t, sizeof t, num); }
					if (i == 2) { scat(t, sizeof t, ">"); scat(t, sizeof t, num); }
					pl_ana_colour(a, i == 0 ? xf_int(-90) : i == 1 ? xf_int(0) : xf_int(90), c);
				} else {
					scat(t, sizeof t, cont_text[i]);
					c[0] = cont_c[i][0];
					c[1] = cont_c[i][1];
					c[2] = cont_c[i][2];
				}
				add_label(a, t, x, c);
				a->lab[a->nlab - 1].x = x + 9 * sc;
				x += 9 * sc + text_w(a, t) + 8 * sc;
			}
		}
		a->px1 = x - 4 * sc;
		if (a->nlab == 0)
			a->px1 = a->title_x + text_w(a, a->title) + 2 * sc;
	}
	/* never beyond the image (text and swatches are clipped to the panel) */
	if (a->px1 > W - sc)
		a->px1 = W - sc;
	if (a->px1 <= a->px0)
		a->legend = 0;
}

/* ---- drawing ------------------------------------------------------------------------ */

static void put_px(pl_c15 *acc, int32_t x, const pl_c15 c[3])
{
	acc[3 * x] = c[0];
	acc[3 * x + 1] = c[1];
	acc[3 * x + 2] = c[2];
}

static void draw_text(pl_frame *fr, const pl_ana *a, const char *s, int32_t x, int32_t y0,
                      int32_t lim)
{
	static const pl_c15 ink[3] = { INK, INK, INK };
	int32_t r = (fr->pipe.y - y0), k, b, q;
	if (r < 0 || r >= 7 * a->sc)
		return;
	r /= a->sc;
	for (; *s; s++, x += 6 * a->sc) {
		int g = glyph(*s);
		if (g < 0)
			continue;
		for (b = 0; b < 5; b++)
			if (font[g][r] & (0x10 >> b))
				for (q = 0; q < a->sc; q++) {
					k = x + b * a->sc + q;
					if (k >= 0 && k < lim)
						put_px(fr->pipe.acc, k, ink);
				}
	}
}

void pl_ana_legend_row(pl_frame *fr, pl_ana *a)
{
	static const pl_c15 panel[3] = { PANEL, PANEL, PANEL }, ink[3] = { INK, INK, INK };
	int32_t y = fr->pipe.y, x, x0 = fr->pipe.x0, x1 = fr->pipe.x1, nx0, nx1, W = fr->width;
	const pl_c15 *bg = fr->opts->background;
	unsigned i;
	if (y < a->py0 || y >= a->py1)
		return;
	/* the row's written extent grows to hold the panel; pixels of the union in
	** neither get the background (the pipeline composed only [x0, x1)) */
	if (x1 <= x0)
		x0 = x1 = a->px0;
	nx0 = x0 < a->px0 ? x0 : a->px0;
	nx1 = x1 > a->px1 ? x1 : a->px1;
	for (x = nx0; x < nx1; x++)
		if ((x < x0 || x >= x1) && (x < a->px0 || x >= a->px1))
			put_px(fr->pipe.acc, x, bg);
	fr->pipe.x0 = nx0;
	fr->pipe.x1 = nx1;
	for (x = a->px0; x < a->px1; x++)
		put_px(fr->pipe.acc, x, panel);
	if (a->title[0])
		draw_text(fr, a, a->title, a->title_x,
		          a->bar_y0 + (a->bar_y1 - a->bar_y0 - 7 * a->sc) / 2, a->px1);
	if (a->map == MAP_SEQ || a->map == MAP_DIV || a->map == MAP_STEP) {
		int32_t n = a->bar_x1 - a->bar_x0;
		if (y >= a->bar_y0 && y < a->bar_y1)
			for (x = a->bar_x0; x < a->bar_x1; x++) {
				/* value at the pixel centre, linear from lo to hi */
				xf f = xf_div(xf_int(2 * (int64_t)(x - a->bar_x0) + 1), xf_int(2 * (int64_t)n));
				pl_c15 c[3];
				pl_ana_colour(a, xf_add(a->lo, xf_mul(f, xf_sub(a->hi, a->lo))), c);
				put_px(fr->pipe.acc, x, c);
			}
		if (y >= a->bar_y1 && y < a->lab_y0)
			for (i = 0; i < a->nlab; i++)
				if (a->lab[i].tick >= 0)
					for (x = a->lab[i].tick; x < a->lab[i].tick + a->sc && x < W; x++)
						put_px(fr->pipe.acc, x, ink);
		for (i = 0; i < a->nlab; i++)
			if (a->lab[i].tick >= 0)
				draw_text(fr, a, a->lab[i].text, a->lab[i].x, a->lab_y0, a->px1);
	} else {
		for (i = 0; i < a->nlab; i++) {
			const ana_label *l = &a->lab[i];
			if (y >= a->bar_y0 && y < a->bar_y1)
				for (x = l->x - 9 * a->sc; x < l->x - 2 * a->sc; x++)
					if (x >= 0 && x < a->px1)
						put_px(fr->pipe.acc, x, l->rgb);
			draw_text(fr, a, l->text, l->x, a->lab_y0, a->px1);
		}
	}
}
