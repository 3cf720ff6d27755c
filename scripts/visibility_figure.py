#!/usr/bin/env python3
"""Side-by-side figure of a KITTI frame: ground evidence | raster A | raster B (docs/visibility.md).

Usage: scripts/visibility_figure.py CLOUD.bin A/visibility.yaml B/visibility.yaml OUT.png

CLOUD.bin is a KITTI .bin (sensor frame, sensor ~1.73 m above the road); A and B are map_server
rasters as `srq visibility` writes them with the identity cloud pose. Ground evidence: 0.2 m
raster cells holding returns with z < -1.4 m and no return above that in them or their 8
neighbours, within 45 m (white). Standard library only (no numpy / PIL on the target system).
"""
import math
import struct
import sys
import zlib


def read_yaml(path):
    vals = {}
    for line in open(path):
        if ":" in line:
            k, v = line.split(":", 1)
            vals[k.strip()] = v.strip()
    origin = [float(x) for x in vals["origin"].strip("[]").split(",")]
    return vals["image"], float(vals["resolution"]), origin


def read_pgm(path):
    data = open(path, "rb").read()
    fields = []
    pos = 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        fields.append(data[start:pos])
    w, h = int(fields[1]), int(fields[2])
    return w, h, data[pos + 1:pos + 1 + w * h]


COLOURS = {0: (0, 0, 0), 205: (128, 128, 128), 254: (200, 240, 200)}


def raster_rgb(yaml_path):
    import os
    image, res, origin = read_yaml(yaml_path)
    w, h, pix = read_pgm(os.path.join(os.path.dirname(yaml_path), image))
    rgb = bytearray()
    for p in pix:
        rgb += bytes(COLOURS.get(p, (255, 0, 0)))
    return w, h, res, origin, rgb


def evidence_rgb(cloud_path, w, h, res, origin):
    raw = open(cloud_path, "rb").read()
    n = len(raw) // 16
    ground = bytearray(w * h)
    above = bytearray(w * h)
    for i in range(n):
        x, y, z, _ = struct.unpack_from("<4f", raw, 16 * i)
        cx = int(math.floor((x - origin[0]) / res))
        cy = int(math.floor((y - origin[1]) / res))
        if 0 <= cx < w and 0 <= cy < h:
            (ground if z < -1.4 else above)[cy * w + cx] = 1
    rgb = bytearray(b"\x3c" * (w * h * 3))
    for row in range(h):  # image row 0 = largest y
        cy = h - 1 - row
        for cx in range(w):
            if not ground[cy * w + cx] or cx in (0, w - 1) or cy in (0, h - 1):
                continue
            px = origin[0] + (cx + 0.5) * res
            py = origin[1] + (cy + 0.5) * res
            if px * px + py * py > 45.0 * 45.0:
                continue
            if any(above[(cy + dy) * w + cx + dx] for dy in (-1, 0, 1) for dx in (-1, 0, 1)):
                continue
            o = 3 * (row * w + cx)
            rgb[o:o + 3] = b"\xff\xff\xff"
    return rgb


def write_png(path, w, h, rgb):
    rows = b"".join(b"\x00" + bytes(rgb[3 * w * r:3 * w * (r + 1)]) for r in range(h))

    def chunk(tag, body):
        c = struct.pack(">I", len(body)) + tag + body
        return c + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    cloud, yaml_a, yaml_b, out = sys.argv[1:]
    w, h, res, origin, a = raster_rgb(yaml_a)
    wb, hb, _, _, b = raster_rgb(yaml_b)
    if (wb, hb) != (w, h):
        sys.exit("rasters differ in size")
    e = evidence_rgb(cloud, w, h, res, origin)
    gap = 8
    total_w = 3 * w + 2 * gap
    img = bytearray(b"\xff" * (total_w * h * 3))
    for r in range(h):
        for k, panel in enumerate((e, a, b)):
            dst = 3 * (r * total_w + k * (w + gap))
            img[dst:dst + 3 * w] = panel[3 * w * r:3 * w * (r + 1)]
    write_png(out, total_w, h, img)


if __name__ == "__main__":
    main()
