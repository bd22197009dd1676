#!/usr/bin/env python3
"""png_halves.py IMAGE.png: checks that a screenshot of a report is not blank. Decodes the PNG with
zlib and struct only (8-bit RGB or RGBA, non-interlaced, as Chromium writes them) and requires each
of the two halves (source view, target view) to have at least 2 % of the pixels in its middle far
from the page's background colour #f4f4f2 (the shapes drawn, not only the page's panels). Exit 0 if so, 1 otherwise."""
import struct
import sys
import zlib


def decode(path):
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError(f'{path}: not a PNG file')
    pos, idat, header = 8, b'', None
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b'IHDR':
            header = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f'{path}: unsupported PNG (depth {depth}, colour type {colour}, interlace {interlace})')
    bpp = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * bpp
    rows, prev, at = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[at], bytearray(raw[at + 1:at + 1 + stride])
        at += 1 + stride
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def main():
    width, height, bpp, rows = decode(sys.argv[1])
    background = (0xf4, 0xf4, 0xf2)
    # Only the middle of each view: the title, buttons, labels and the curve panel lie outside it.
    counts, total = [0, 0], [0, 0]
    half_width = width // 2
    columns = [x for x in range(width) if 0.2 <= (x % half_width) / half_width <= 0.8]
    for line in rows[int(0.15 * height):int(0.65 * height)]:
        for x in columns:
            half = 0 if x < half_width else 1
            r, g, b = line[x * bpp:x * bpp + 3]
            total[half] += 1
            if abs(r - background[0]) + abs(g - background[1]) + abs(b - background[2]) > 40:
                counts[half] += 1
    shares = [c / t for c, t in zip(counts, total)]
    print(f'{sys.argv[1]}: {width}x{height}, drawn pixels: left {100 * shares[0]:.1f} %, right {100 * shares[1]:.1f} %')
    return 0 if min(shares) >= 0.02 else 1


if __name__ == '__main__':
    sys.exit(main())
