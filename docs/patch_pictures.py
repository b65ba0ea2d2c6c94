#!/usr/bin/env python3
"""The pictures of docs/hybrid.md, rendered with plrender and composed here
(python3's standard library only).

  python3 docs/patch_pictures.py [build/bin/plrender]

docs/patch-methods.png   the teapot (foundation camera, 320x240) by every patch
                         method and the z-buffer baselines, side by side
docs/mach-bands.png      close-ups (640x480 renders, 3x): Gouraud on dice 4 and 8
                         against Phong on dice 8 and hybrid (the exact normals)
docs/patch-mixed.png     mixed scenes: a plane through the teapot (the curve where
                         they meet), the same plane transparent, the teacup and
                         the teaspoon
"""
import os, subprocess, sys, tempfile
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_bench import Canvas  # noqa: E402

R = sys.argv[1] if len(sys.argv) > 1 else 'build/bin/plrender'
CAM = ['--eye', '0,-8,4', '--at', '0,0,1.2', '--up', '0,0,1', '--fov', '35']
TMP = tempfile.mkdtemp()


def render(args, size='320x240'):
    out = os.path.join(TMP, 'r.ppm')
    subprocess.run([R] + args + ['--size', size, '--format', 'rgb888', '--no-progress', '-o', out], check=True)
    d = open(out, 'rb').read()
    parts = d.split(b'\n', 3)
    w, h = map(int, parts[1].split())
    return w, h, parts[3]


def blit(cv, img, x0, y0, crop=None, scale=1):
    w, h, px = img
    cx, cy, cw, ch = crop if crop else (0, 0, w, h)
    for y in range(ch * scale):
        for x in range(cw * scale):
            i = ((cy + y // scale) * w + (cx + x // scale)) * 3
            cv.put(x0 + x, y0 + y, px[i:i + 3])


def label(cv, x, y, s):
    cv.rect(x, y, x + 12 * len(s) + 8, y + 20, (0, 0, 0))
    cv.text(x + 4, y + 3, s, (255, 255, 255))


def grid(path, cells, cols, cw, ch, pad=6):
    rows = (len(cells) + cols - 1) // cols
    cv = Canvas(cols * (cw + pad) + pad, rows * (ch + pad) + pad)
    cv.rect(0, 0, cv.w, cv.h, (40, 40, 40))
    for k, (lab, img, crop, scale) in enumerate(cells):
        x, y = pad + (k % cols) * (cw + pad), pad + (k // cols) * (ch + pad)
        blit(cv, img, x, y, crop, scale)
        label(cv, x + 4, y + 4, lab)
    cv.png(path)
    print('patch_pictures: ' + path)


def main():
    tp = 'tests/data/teapot.bpt'
    methods = [
        ('PIXEL', ['--algo', 'pixel']),
        ('HYBRID --TOL 0.1', ['--algo', 'hybrid', '--tol', '0.1']),
        ('BLEND --BLEND-ORDER 5', ['--algo', 'blend', '--blend-order', '5']),
        ('BLINN', ['--algo', 'blinn']),
        ('WHITTED', ['--algo', 'whitted']),
        ('ZBUFFER GOURAUD DICE 8', ['--algo', 'zbuffer', '--shade', 'gouraud', '--dice', '8']),
        ('ZBUFFER PHONG DICE 8', ['--algo', 'zbuffer', '--shade', 'phong', '--dice', '8']),
        ('CATMULL', ['--algo', 'catmull']),
    ]
    cells = [(lab, render([tp] + a + CAM), None, 1) for lab, a in methods]
    grid('docs/patch-methods.png', cells, 4, 320, 240)
    # the highlight on the body (top row) and the shading bands on its lower side
    # (bottom row), 640x480 renders, 3x
    close = [
        ('GOURAUD DICE 4', ['--algo', 'zbuffer', '--shade', 'gouraud', '--dice', '4']),
        ('GOURAUD DICE 8', ['--algo', 'zbuffer', '--shade', 'gouraud', '--dice', '8']),
        ('PHONG DICE 8', ['--algo', 'zbuffer', '--shade', 'phong', '--dice', '8']),
        ('HYBRID --TOL 0.1', ['--algo', 'hybrid', '--tol', '0.1']),
    ]
    imgs = [(lab, render([tp] + a + CAM, '640x480')) for lab, a in close]
    cells = [(lab, img, (280, 165, 110, 80), 3) for lab, img in imgs]
    cells += [(lab, img, (390, 260, 110, 80), 3) for lab, img in imgs]
    grid('docs/mach-bands.png', cells, 4, 330, 240)
    # mixed scenes
    plane = os.path.join(TMP, 'plane.obj')
    for name, d in (('plane', 1), ('glass', 0.5)):
        open(os.path.join(TMP, name + '.mtl'), 'w').write('newmtl green\nKd 0.2 0.7 0.3\nKs 0.3\nNs 20\nd %g\n' % d)
        open(os.path.join(TMP, name + '.obj'), 'w').write(
            'mtllib %s.mtl\nusemtl green\nv -3.6 -2.6 0.5\nv 3.6 -2.6 0.5\nv 3.6 2.6 2.3\nv -3.6 2.6 2.3\nf 1 2 3 4\n' % name)
    cells = [
        ('HYBRID: TEAPOT + PLANE', render([tp, plane, '--algo', 'hybrid'] + CAM), None, 1),
        ('HYBRID: TRANSPARENT PLANE', render([tp, os.path.join(TMP, 'glass.obj'), '--algo', 'hybrid'] + CAM), None, 1),
        ('HYBRID: TEACUP', render(['tests/data/teacup.bpt', '--algo', 'hybrid']), None, 1),
        ('HYBRID: TEASPOON', render(['tests/data/teaspoon.bpt', '--algo', 'hybrid']), None, 1),
    ]
    grid('docs/patch-mixed.png', cells, 2, 320, 240)


if __name__ == '__main__':
    main()
