#!/usr/bin/env python3
"""Writes the fuzz seeds that need no hcsl writer: PNG colour types and bit depths hcsl's
writer does not make (palette with transparency, gray + alpha, RGBA 16, 1/2/4-bit gray,
Adam7-interlaced), IDX datasets (plain and gzip, in fuzz_idx's two-files-in-one layout) and CSV
datasets (with and without a header, gzip). Usage: tests/fuzz/make_seeds.py tests/fuzz/corpus"""
import gzip
import os
import struct
import sys
import zlib


def png(width, height, bit_depth, color_type, rows, extra_chunks=(), interlace=0):
    """rows: raw scanline bytes (without the filter byte) per row; interlace=1 writes Adam7
    passes from the full-size rows (bit depths of 8 and up only)."""

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    raw = b""
    if interlace:
        channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[color_type]
        bpp = channels * bit_depth // 8
        passes = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4),
                  (1, 0, 2, 2), (0, 1, 1, 2)]
        for x0, y0, dx, dy in passes:
            for y in range(y0, height, dy):
                line = b"".join(rows[y][x * bpp:(x + 1) * bpp] for x in range(x0, width, dx))
                if line:
                    raw += b"\x00" + line
    else:
        for r in rows:
            raw += b"\x00" + r
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, interlace)
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
    for kind, data in extra_chunks:
        out += chunk(kind, data)
    return out + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def idx_pair(images, labels, rows, cols, compress=False):
    count = len(labels)
    img = struct.pack(">IIII", 0x803, count, rows, cols) + bytes(images)
    lab = struct.pack(">II", 0x801, count) + bytes(labels)
    if compress:
        img, lab = gzip.compress(img, mtime=0), gzip.compress(lab, mtime=0)
    return struct.pack("<H", len(lab)) + lab + img


def main():
    root = sys.argv[1]
    for sub in ("png", "idx", "csv"):
        os.makedirs(os.path.join(root, sub), exist_ok=True)

    def put(sub, name, data):
        with open(os.path.join(root, sub, name), "wb") as f:
            f.write(data)

    w, h = 5, 4
    put("png", "palette-trns.png",
        png(w, h, 8, 3, [bytes((x + y) % 3 for x in range(w)) for y in range(h)],
            [(b"PLTE", bytes([0, 0, 0, 128, 128, 128, 255, 255, 255])), (b"tRNS", b"\x00\xff")]))
    put("png", "gray-alpha8.png",
        png(w, h, 8, 4, [b"".join(bytes([x * 40, 200]) for x in range(w)) for _ in range(h)]))
    put("png", "rgba16.png", png(2, 2, 16, 6, [bytes(range(16)), bytes(range(16, 32))]))
    put("png", "gray1.png", png(9, 2, 1, 0, [b"\xaa\x80", b"\x55\x00"]))
    put("png", "gray2.png", png(4, 2, 2, 0, [b"\x1b", b"\xe4"]))
    put("png", "gray4.png", png(3, 2, 4, 0, [b"\x12\x30", b"\xfe\xd0"]))
    put("png", "gray8-adam7.png",
        png(9, 9, 8, 0, [bytes((x * 9 + y) % 256 for x in range(9)) for y in range(9)],
            interlace=1))
    put("png", "gray16-adam7.png",
        png(3, 3, 16, 0, [bytes(range(y * 6, y * 6 + 6)) for y in range(3)], interlace=1))

    images = [(i * 37) % 256 for i in range(3 * 4 * 4)]
    put("idx", "three-4x4.idx", idx_pair(images, [0, 2, 1], 4, 4))
    put("idx", "three-4x4-gzip.idx", idx_pair(images, [0, 2, 1], 4, 4, compress=True))
    put("idx", "one-2x3.idx", idx_pair([1, 2, 3, 4, 5, 6], [9], 2, 3))

    put("csv", "header-4px.csv", b"p0,p1,p2,p3,label\n0,1,2,3,a\n4,5,6,7,b\n8,9,10,11,a\n")
    put("csv", "no-header-3px.csv", b"0.5, 1e2 ,3,7\r\n-1,2,3.25,7\n\n4,4,4,8\n")
    put("csv", "gzip-4px.csv", gzip.compress(b"1,2,3,4,x\n5,6,7,8,y\n", mtime=0))


if __name__ == "__main__":
    main()
