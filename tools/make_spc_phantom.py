#!/usr/bin/python3
"""Writes the piecewise-constant SPC test image scenes/spc/shapes-64.png (8-bit grayscale):
a dark background (0.1), a bright disc (0.9), a mid-grey rectangle (0.5) and a triangle (0.7).
Usage: tools/make_spc_phantom.py OUT.png [SIZE]"""
import struct
import sys
import zlib

import numpy as np


def phantom(n):
    y, x = np.mgrid[0:n, 0:n] / n
    img = np.full((n, n), 0.1)
    img[(x - 0.32) ** 2 + (y - 0.34) ** 2 < 0.2 ** 2] = 0.9
    img[(x > 0.55) & (x < 0.9) & (y > 0.15) & (y < 0.45)] = 0.5
    img[(y > 0.55) & (y < 0.9) & (x > 0.5) & (x - 0.5 < (y - 0.55) * 1.1)] = 0.7
    return img


def write_png_gray8(path, img):
    data = np.clip(np.round(img * 255), 0, 255).astype(np.uint8)
    raw = b"".join(b"\x00" + row.tobytes() for row in data)
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    h, w = data.shape
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


if __name__ == "__main__":
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 64
    write_png_gray8(sys.argv[1], phantom(n))
