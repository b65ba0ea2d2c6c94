#!/usr/bin/env python3
"""Accuracy against cost of the patch methods and the baselines, from the table
tests/bench.sh prints (the issue-4 section, 15 columns), as a PNG drawn here
(python3's standard library only: no matplotlib, no gnuplot on the build hosts).

  make bench | tee bench.txt
  python3 docs/plot_bench.py bench.txt docs/accuracy-cost.png

Two panels: the mean and the 99th-percentile normal error (degrees, against the
exact ray cast) over the instructions per covered pixel (callgrind, inside
pl_render), both log scales. Filled marks: the teapot at 320x240 with the
foundation camera; hollow: the other scenes and sizes. Dashed: the issue's
targets (0.1 deg mean / 0.5 deg p99, 300 instructions a pixel)."""
import sys, math, struct, zlib

# 5x7 glyphs (src/shade/legend.c's, HD44780 style): one byte a row, bit 4 left
FONT = {
    '0': (0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E), '1': (0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E),
    '2': (0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F), '3': (0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E),
    '4': (0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02), '5': (0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E),
    '6': (0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E), '7': (0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08),
    '8': (0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E), '9': (0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C),
    'A': (0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11), 'B': (0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E),
    'C': (0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E), 'D': (0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C),
    'E': (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F), 'F': (0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10),
    'G': (0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F), 'H': (0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11),
    'I': (0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E), 'J': (0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C),
    'K': (0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11), 'L': (0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F),
    'M': (0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11), 'N': (0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11),
    'O': (0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E), 'P': (0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10),
    'Q': (0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D), 'R': (0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11),
    'S': (0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E), 'T': (0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04),
    'U': (0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E), 'V': (0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04),
    'W': (0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A), 'X': (0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11),
    'Y': (0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04), 'Z': (0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F),
    '-': (0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00), '+': (0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00),
    '.': (0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C), '=': (0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00),
    '/': (0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00), '%': (0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03),
    ':': (0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00), '(': (0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02),
    ')': (0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08), ',': (0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08),
}

W, H = 1400, 700


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray([255]) * (w * h * 3)

    def put(self, x, y, c):
        if 0 <= x < self.w and 0 <= y < self.h:
            i = (y * self.w + x) * 3
            self.px[i:i + 3] = bytes(c)

    def rect(self, x0, y0, x1, y1, c):
        for y in range(max(0, y0), min(self.h, y1)):
            for x in range(max(0, x0), min(self.w, x1)):
                self.put(x, y, c)

    def line(self, x0, y0, x1, y1, c, dash=0, width=1):
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        for k in range(n + 1):
            if dash and (k // dash) % 2:
                continue
            t = k / n
            x, y = x0 + (x1 - x0) * t, y0 + (y1 - y0) * t
            for d in range(width):
                self.put(int(round(x)) + (d if abs(y1 - y0) > abs(x1 - x0) else 0),
                         int(round(y)) + (0 if abs(y1 - y0) > abs(x1 - x0) else d), c)

    def circle(self, cx, cy, r, c, filled):
        for y in range(-r - 1, r + 2):
            for x in range(-r - 1, r + 2):
                d = math.hypot(x, y)
                if (filled and d <= r + 0.3) or (not filled and r - 0.9 <= d <= r + 0.4):
                    self.put(int(cx) + x, int(cy) + y, c)

    def text(self, x, y, s, c, scale=2):
        for ch in s.upper():
            g = FONT.get(ch)
            if g:
                for r, bits in enumerate(g):
                    for col in range(5):
                        if bits & (0x10 >> col):
                            self.rect(x + col * scale, y + r * scale, x + (col + 1) * scale,
                                      y + (r + 1) * scale, c)
            x += 6 * scale
        return x

    def png(self, path):
        raw = b''.join(b'\0' + bytes(self.px[y * self.w * 3:(y + 1) * self.w * 3]) for y in range(self.h))

        def chunk(t, d):
            return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
        data = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', self.w, self.h, 8, 2, 0, 0, 0)) +
                chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))
        open(path, 'wb').write(data)


FAMILIES = [  # (label, test(algo, shade, options), colour)
    ('PIXEL', lambda a, s, o: a == 'pixel', (220, 30, 30)),
    ('HYBRID', lambda a, s, o: a == 'hybrid', (20, 60, 220)),
    ('BLEND', lambda a, s, o: a == 'blend', (150, 60, 190)),
    ('BLINN', lambda a, s, o: a == 'blinn', (240, 140, 0)),
    ('WHITTED', lambda a, s, o: a == 'whitted', (130, 80, 30)),
    ('ZBUF FLAT', lambda a, s, o: a == 'zbuffer' and s == 'flat', (170, 170, 170)),
    ('ZBUF GOURAUD', lambda a, s, o: a == 'zbuffer' and s == 'gouraud', (30, 160, 60)),
    ('ZBUF PHONG', lambda a, s, o: a == 'zbuffer' and s == 'phong', (0, 160, 170)),
    ('CATMULL', lambda a, s, o: a == 'catmull', (0, 0, 0)),
]


def parse(path):
    rows = []
    for line in open(path):
        f = [x.strip() for x in line.strip().strip('|').split('|')]
        if len(f) != 15 or not f[5].isdigit():
            continue
        try:
            rows.append(dict(scene=f[0], size=f[1], algo=f[2], shade=f[3], opts=f[4], ipp=float(f[7]),
                             mean=float(f[10]), p99=float(f[11]), nmax=float(f[12]), covbad=int(f[13])))
        except ValueError:
            pass
    return rows


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else 'bench.txt'
    out = sys.argv[2] if len(sys.argv) > 2 else 'docs/accuracy-cost.png'
    rows = parse(src)
    if not rows:
        sys.exit('plot_bench: no issue-4 rows in ' + src)
    cv = Canvas(W, H)
    xmin, xmax, ymin, ymax = 2.0, 5.5, -4.0, 2.0     # log10 ranges
    panels = [('MEAN NORMAL ERROR (DEG)', 'mean', 0.1), ('P99 NORMAL ERROR (DEG)', 'p99', 0.5)]
    pw, ph, top = 470, 560, 60
    for k, (title, key, target) in enumerate(panels):
        x0 = 80 + k * (pw + 90)
        y0 = top
        X = lambda v: x0 + (math.log10(max(v, 1e-9)) - xmin) / (xmax - xmin) * pw
        Y = lambda v: y0 + ph - (math.log10(max(v, 10 ** ymin)) - ymin) / (ymax - ymin) * ph
        cv.text(x0, y0 - 30, title, (0, 0, 0))
        # grid and ticks
        for e in range(int(xmin), int(xmax) + 1):
            for m in (1, 2, 5):
                v = m * 10 ** e
                if xmin <= math.log10(v) <= xmax:
                    xx = X(v)
                    cv.line(xx, y0, xx, y0 + ph, (235, 235, 235) if m > 1 else (210, 210, 210))
                    if m == 1:
                        cv.text(int(xx) - 6 * len(str(v)), y0 + ph + 8, str(v), (0, 0, 0))
        for e in range(int(ymin), int(ymax) + 1):
            v = 10.0 ** e
            yy = Y(v)
            cv.line(x0, yy, x0 + pw, yy, (210, 210, 210))
            lab = ('%g' % v)
            cv.text(x0 - 12 * len(lab) - 6, int(yy) - 7, lab, (0, 0, 0))
        cv.line(x0, y0, x0, y0 + ph, (0, 0, 0))
        cv.line(x0, y0 + ph, x0 + pw, y0 + ph, (0, 0, 0))
        cv.line(x0, y0, x0 + pw, y0, (0, 0, 0))
        cv.line(x0 + pw, y0, x0 + pw, y0 + ph, (0, 0, 0))
        # targets
        cv.line(x0, Y(target), x0 + pw, Y(target), (220, 30, 30), dash=6)
        cv.line(X(300), y0, X(300), y0 + ph, (220, 30, 30), dash=6)
        cv.text(x0 + 4, int(Y(target)) - 18, 'TARGET %g' % target, (220, 30, 30))
        cv.text(int(X(300)) + 4, y0 + 4, '300', (220, 30, 30))
        cv.text(x0 + pw // 2 - 150, y0 + ph + 30, 'INSTRUCTIONS / COVERED PIXEL', (0, 0, 0))
        # points: hollow first, the teapot 320x240 on top
        for filled in (False, True):
            for r in rows:
                main_pt = r['scene'] == 'teapot' and r['size'] == '320x240'
                if main_pt != filled:
                    continue
                col = next((c for _, t, c in FAMILIES if t(r['algo'], r['shade'], r['opts'])), None)
                if col is None:
                    continue
                v = min(max(r[key], 10 ** ymin), 10 ** ymax)    # off scale: on the frame
                xv = min(max(r['ipp'], 10 ** xmin), 10 ** xmax)
                cv.circle(X(xv), Y(v), 6 if filled else 4, col, filled)
    # legend
    lx, ly = W - 200, top + 10
    cv.rect(lx - 10, ly - 10, W - 8, ly + 24 * len(FAMILIES) + 60, (250, 250, 250))
    for i, (lab, _, col) in enumerate(FAMILIES):
        cv.circle(lx + 6, ly + 24 * i + 7, 6, col, True)
        cv.text(lx + 20, ly + 24 * i, lab, (0, 0, 0))
    cv.circle(lx + 6, ly + 24 * len(FAMILIES) + 12, 6, (0, 0, 0), True)
    cv.text(lx + 20, ly + 24 * len(FAMILIES) + 6, 'TEAPOT 320', (0, 0, 0))
    cv.circle(lx + 6, ly + 24 * len(FAMILIES) + 36, 4, (0, 0, 0), False)
    cv.text(lx + 20, ly + 24 * len(FAMILIES) + 30, 'OTHERS', (0, 0, 0))
    cv.png(out)
    print('plot_bench: %d rows -> %s' % (len(rows), out))


if __name__ == '__main__':
    main()
