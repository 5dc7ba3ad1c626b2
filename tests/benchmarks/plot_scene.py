#!/usr/bin/env python3
"""Plot scene_bench's per-frame figures (--per-frame F.csv) along the camera
path: triangles drawn (log scale) and frame time, one line per mode at one
pixel error. Python's standard library only (PNG written with zlib; a 5x7
pixel font for the labels), so it runs wherever the benchmark does.

  usage: plot_scene.py FRAMES.csv OUT.png [--pixel-error P]
"""
import csv, math, struct, sys, zlib

FONT = {  # 5x7, rows top to bottom, 5 bits each
    '0': [14, 17, 19, 21, 25, 17, 14], '1': [4, 12, 4, 4, 4, 4, 14], '2': [14, 17, 1, 2, 4, 8, 31],
    '3': [31, 2, 4, 2, 1, 17, 14], '4': [2, 6, 10, 18, 31, 2, 2], '5': [31, 16, 30, 1, 1, 17, 14],
    '6': [6, 8, 16, 30, 17, 17, 14], '7': [31, 1, 2, 4, 8, 8, 8], '8': [14, 17, 17, 14, 17, 17, 14],
    '9': [14, 17, 17, 15, 1, 2, 12], '.': [0, 0, 0, 0, 0, 12, 12], '-': [0, 0, 0, 31, 0, 0, 0],
    ' ': [0] * 7, '(': [2, 4, 8, 8, 8, 4, 2], ')': [8, 4, 2, 2, 2, 4, 8], '/': [1, 1, 2, 4, 8, 16, 16],
    ',': [0, 0, 0, 0, 12, 4, 8], '+': [0, 4, 4, 31, 4, 4, 0], '=': [0, 0, 31, 0, 31, 0, 0], ':': [0, 12, 12, 0, 12, 12, 0],
    'a': [0, 0, 14, 1, 15, 17, 15], 'b': [16, 16, 22, 25, 17, 17, 30], 'c': [0, 0, 14, 16, 16, 17, 14],
    'd': [1, 1, 13, 19, 17, 17, 15], 'e': [0, 0, 14, 17, 31, 16, 14], 'f': [6, 9, 8, 28, 8, 8, 8],
    'g': [0, 15, 17, 17, 15, 1, 14], 'h': [16, 16, 22, 25, 17, 17, 17], 'i': [4, 0, 12, 4, 4, 4, 14],
    'k': [16, 16, 18, 20, 24, 20, 18], 'l': [12, 4, 4, 4, 4, 4, 14], 'm': [0, 0, 26, 21, 21, 17, 17],
    'n': [0, 0, 22, 25, 17, 17, 17], 'o': [0, 0, 14, 17, 17, 17, 14], 'p': [0, 0, 30, 17, 30, 16, 16],
    'r': [0, 0, 22, 25, 16, 16, 16], 's': [0, 0, 14, 16, 14, 1, 30], 't': [8, 8, 28, 8, 8, 9, 6],
    'u': [0, 0, 17, 17, 17, 19, 13], 'v': [0, 0, 17, 17, 17, 10, 4], 'w': [0, 0, 17, 17, 21, 21, 10],
    'x': [0, 0, 17, 10, 4, 10, 17], 'y': [0, 0, 17, 17, 15, 1, 14], 'z': [0, 0, 31, 2, 4, 8, 31],
    'P': [30, 17, 17, 30, 16, 16, 16], 'k': [16, 16, 18, 20, 24, 20, 18], 'M': [17, 27, 21, 21, 17, 17, 17],
}
COLOURS = {'full': (90, 90, 90), 'rt': (214, 39, 40), 'rt-shared': (255, 127, 14), 'rt-cache': (44, 160, 44),
           'chain': (31, 119, 180)}


class Canvas:
    def __init__(self, w, h):
        self.w, self.h = w, h
        self.px = bytearray([255] * (w * h * 3))

    def dot(self, x, y, c):
        if 0 <= x < self.w and 0 <= y < self.h:
            i = 3 * (y * self.w + x)
            self.px[i:i + 3] = bytes(c)

    def line(self, x0, y0, x1, y1, c, thick=1):
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        for k in range(n + 1):
            x = x0 + (x1 - x0) * k / n
            y = y0 + (y1 - y0) * k / n
            for dx in range(thick):
                for dy in range(thick):
                    self.dot(int(round(x)) + dx, int(round(y)) + dy, c)

    def text(self, x, y, s, c=(0, 0, 0), scale=2):
        for ch in s:
            rows = FONT.get(ch, FONT[' '])
            for r, bits in enumerate(rows):
                for b in range(5):
                    if bits >> (4 - b) & 1:
                        for sx in range(scale):
                            for sy in range(scale):
                                self.dot(x + b * scale + sx, y + r * scale + sy, c)
            x += 6 * scale

    def png(self, path):
        raw = b''.join(b'\x00' + bytes(self.px[3 * self.w * y:3 * self.w * (y + 1)]) for y in range(self.h))
        def chunk(t, d):
            return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
        with open(path, 'wb') as f:
            f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', self.w, self.h, 8, 2, 0, 0, 0)) +
                    chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))


def panel(cv, top, height, series, title, log):
    left, right = 110, cv.w - 20
    values = [v for _, ys in series for v in ys if v > 0 or not log]
    lo, hi = min(values), max(values)
    if log:
        lo, hi = 10 ** math.floor(math.log10(lo)), 10 ** math.ceil(math.log10(hi))
        f = lambda v: (math.log10(max(v, lo)) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        ticks = [10 ** e for e in range(int(math.log10(lo)), int(math.log10(hi)) + 1)]
    else:
        lo, hi = 0, hi * 1.1
        f = lambda v: (v - lo) / (hi - lo)
        step = 10 ** math.floor(math.log10(hi / 4))
        step *= 2 if hi / step > 8 else 1
        ticks = [k * step for k in range(int(hi / step) + 1)]
    y_of = lambda v: int(top + height - f(v) * height)
    cv.line(left, top, left, top + height, (0, 0, 0))
    cv.line(left, top + height, right, top + height, (0, 0, 0))
    for t in ticks:
        y = y_of(t)
        cv.line(left - 6, y, left, y, (0, 0, 0))
        cv.line(left + 1, y, right, y, (225, 225, 225))
        label = ('%.0e' % t).replace('e+0', 'e') if log and t >= 1e4 else ('%g' % t)
        cv.text(left - 12 - 12 * len(label), y - 7, label)
    cv.text(left + 10, top - 24, title)
    n = max(len(ys) for _, ys in series)
    for mode, ys in series:
        pts = [(left + (right - left) * k / max(n - 1, 1), y_of(v)) for k, v in enumerate(ys)]
        for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
            cv.line(x0, y0, x1, y1, COLOURS.get(mode, (0, 0, 0)), 2)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    p = 1.0
    if '--pixel-error' in args:
        p = float(args[args.index('--pixel-error') + 1])
    rows = list(csv.DictReader(open(args[0])))
    modes = [m for m in ('full', 'rt', 'rt-shared', 'rt-cache', 'chain') if any(r['mode'] == m for r in rows)]
    def pick(mode, field):
        return [float(r[field]) for r in rows
                if r['mode'] == mode and (mode == 'full' or abs(float(r['pixel_error']) - p) < 1e-6)]
    cv = Canvas(1400, 900)
    panel(cv, 60, 330, [(m, pick(m, 'triangles')) for m in modes], 'triangles drawn per frame (log)', True)
    panel(cv, 470, 330, [(m, pick(m, 'frame_ms')) for m in modes], 'frame ms (draw + read back, log)', True)
    cv.text(110, 840, 'frame along the path (P = %g px)' % p)
    x = 720
    for m in modes:
        cv.line(x, 847, x + 30, 847, COLOURS[m], 4)
        cv.text(x + 36, 840, m)
        x += 40 + 12 * len(m) + 24
    cv.png(args[1])


if __name__ == '__main__':
    main()
