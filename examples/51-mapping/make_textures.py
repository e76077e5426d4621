#!/usr/bin/env python3
"""Writes the textures of this example (pure Python, no dependencies): a brick height map,
a dimpled normal map, a wavy displacement map and a six-face sky cube map.
Run from this directory: python3 make_textures.py"""
import math, struct, zlib


def write_png(path, w, h, rows, channels):
    """rows: list of h byte rows, TOP row first (as the PNG file stores them)."""
    color_type = {1: 0, 3: 2}[channels]
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def q(v):
    return max(0, min(255, int(round(v * 255))))


def bricks(s, t):
    """Height in [0, 1]: 4 x 8 bricks per tile with bevelled edges and mortar at 0."""
    rows, cols = 8, 4
    y = t * rows
    row = int(math.floor(y))
    x = s * cols + (0.5 if row % 2 else 0.0)
    fx, fy = x - math.floor(x), y - row
    d = min(fx, 1 - fx, (fy) * cols / rows * 2, (1 - fy) * cols / rows * 2)  # distance to the mortar
    return max(0.0, min(1.0, (d - 0.02) / 0.12))


def height_map(n=256):
    rows = []
    for j in range(n):
        t = 1 - (j + 0.5) / n  # file row 0 is the top (t = 1)
        rows.append([q(bricks((i + 0.5) / n, t)) for i in range(n)])
    write_png("height.png", n, n, rows, 1)


def normal_map(n=256):
    """Hemispherical dimples on a 6 x 6 grid, as a tangent-space normal map (+z out)."""
    rows = []
    for j in range(n):
        t = 1 - (j + 0.5) / n
        row = []
        for i in range(n):
            s = (i + 0.5) / n
            u, v = (s * 6) % 1 - 0.5, (t * 6) % 1 - 0.5
            r2 = u * u + v * v
            nx, ny, nz = 0.0, 0.0, 1.0
            if r2 < 0.16:  # inside a dimple of radius 0.4: the inside of a sphere
                z = math.sqrt(0.16 - r2)
                nx, ny, nz = -u, -v, z  # concave: tilted toward the dimple centre
                l = math.sqrt(nx * nx + ny * ny + nz * nz)
                nx, ny, nz = nx / l, ny / l, nz / l
            row += [q(nx * 0.5 + 0.5), q(ny * 0.5 + 0.5), q(nz * 0.5 + 0.5)]
        rows.append(row)
    write_png("normal.png", n, n, rows, 3)


def waves(n=256):
    rows = []
    for j in range(n):
        t = 1 - (j + 0.5) / n
        rows.append([q(0.5 + 0.5 * math.sin(2 * math.pi * 6 * (i + 0.5) / n) * math.cos(2 * math.pi * 3 * t))
                     for i in range(n)])
    write_png("waves.png", n, n, rows, 1)


def sky(d):
    x, y, z = d
    l = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / l, y / l, z / l
    if y >= 0:  # sky: horizon haze to deep blue, a sun
        c = [0.75 - 0.55 * y, 0.82 - 0.45 * y, 0.95 - 0.2 * y]
        sun = (x * 0.48 + y * 0.6 + z * -0.64)
        if sun > 0.995:
            c = [6.0, 5.6, 4.8]
        elif sun > 0.97:
            k = (sun - 0.97) / 0.025
            c = [a + k * (b - a) for a, b in zip(c, [1.0, 0.95, 0.8])]
    else:  # ground: a checkerboard fading to the horizon
        tt = -1.0 / y
        gx, gz = x * tt, z * tt
        check = (math.floor(gx) + math.floor(gz)) % 2
        base = [0.35, 0.3, 0.22] if check else [0.55, 0.5, 0.4]
        fade = min(1.0, -y * 4)
        c = [b * fade + h * (1 - fade) for b, h in zip(base, [0.7, 0.75, 0.8])]
    return [min(1.0, v) for v in c]


def cube(n=256):
    # OpenGL table 8.19: face -> direction from (sc, tc) in [-1, 1]; t = 0 is the file's top row.
    faces = {
        "px": lambda sc, tc: (1, -tc, -sc), "nx": lambda sc, tc: (-1, -tc, sc),
        "py": lambda sc, tc: (sc, 1, tc), "ny": lambda sc, tc: (sc, -1, -tc),
        "pz": lambda sc, tc: (sc, -tc, 1), "nz": lambda sc, tc: (-sc, -tc, -1),
    }
    for name, f in faces.items():
        rows = []
        for j in range(n):
            tc = 2 * (j + 0.5) / n - 1
            row = []
            for i in range(n):
                sc = 2 * (i + 0.5) / n - 1
                row += [q(v) for v in sky(f(sc, tc))]
            rows.append(row)
        write_png(f"sky_{name}.png", n, n, rows, 3)


height_map()
normal_map()
waves()
cube()
