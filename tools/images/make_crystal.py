#!/usr/bin/env python3
"""Writes inputs/images/hmx_crystal.png: a synthetic segmented cross-section of an HMX
grain in binder, standing in for the nano-CT slices of the paper (Fig. 4b), which are
not public.

An 8-bit indexed PNG whose index is the label (the palette only makes it viewable):
    0  binder (and everything around the grain)
    1  crystal
    2  pore (internal voids)
    3  crack (runs from inside the grain to its right edge)
The grain is an irregular polygon (jittered vertices, sharp corners), with a few
elliptical pores well inside it and a jagged crack from near its centre out through its
right edge. 320 x 320 pixels; deterministic (fixed seed), standard library only.

    python3 tools/images/make_crystal.py [OUTPUT.png]
"""

import math
import random
import struct
import sys
import zlib

SIZE = 320
SEED = 16
BINDER, CRYSTAL, PORE, CRACK = 0, 1, 2, 3
PALETTE = [(196, 160, 110), (225, 225, 232), (20, 20, 20), (40, 90, 200)]


def grain_polygon(rng):
    """Vertices of the grain: 11 corners at jittered angles and radii about the centre."""
    cx, cy, radius = 0.5 * SIZE, 0.5 * SIZE, 0.34 * SIZE
    corners = 11
    vertices = []
    for k in range(corners):
        angle = 2.0 * math.pi * (k + rng.uniform(-0.3, 0.3)) / corners
        r = radius * rng.uniform(0.75, 1.15)
        vertices.append((cx + r * math.cos(angle), cy + r * math.sin(angle)))
    return vertices


def inside_polygon(x, y, vertices):
    """Even-odd rule: a horizontal ray from (x, y) crosses the edges an odd number of times."""
    inside = False
    n = len(vertices)
    for k in range(n):
        (x0, y0), (x1, y1) = vertices[k], vertices[(k + 1) % n]
        if (y0 > y) != (y1 > y):
            if x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
                inside = not inside
    return inside


def distance_to_polygon_edges(x, y, vertices):
    best = float("inf")
    n = len(vertices)
    for k in range(n):
        best = min(best, distance_to_segment(x, y, vertices[k], vertices[(k + 1) % n]))
    return best


def distance_to_segment(x, y, a, b):
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    t = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
    t = max(0.0, min(1.0, t))
    return math.hypot(x - ax - t * dx, y - ay - t * dy)


def pores(rng, vertices):
    """A few ellipses (centre, semi-axes, angle) at least 12 pixels inside the grain."""
    found = []
    while len(found) < 7:
        cx = rng.uniform(0.25, 0.75) * SIZE
        cy = rng.uniform(0.25, 0.75) * SIZE
        a, b = rng.uniform(5.0, 14.0), rng.uniform(3.0, 8.0)
        if not inside_polygon(cx, cy, vertices):
            continue
        if distance_to_polygon_edges(cx, cy, vertices) < a + 12.0:
            continue
        if any(math.hypot(cx - p[0], cy - p[1]) < a + p[2] + 6.0 for p in found):
            continue
        found.append((cx, cy, a, b, rng.uniform(0.0, math.pi)))
    return found


def in_pore(x, y, pore):
    cx, cy, a, b, angle = pore
    u = (x - cx) * math.cos(angle) + (y - cy) * math.sin(angle)
    v = -(x - cx) * math.sin(angle) + (y - cy) * math.cos(angle)
    return (u / a) ** 2 + (v / b) ** 2 < 1.0


def crack(rng):
    """A jagged polyline from near the centre to beyond the grain's right edge, with a
    half-width that grows from 1.2 pixels at its tip to 2.5 at the edge."""
    x, y = 0.52 * SIZE, 0.47 * SIZE
    points = [(x, y)]
    heading = rng.uniform(-0.3, 0.3)
    while x < 0.95 * SIZE:
        heading = max(-0.6, min(0.6, heading + rng.uniform(-0.35, 0.35)))
        x += 6.0 * math.cos(heading)
        y += 6.0 * math.sin(heading)
        points.append((x, y))
    return points


def in_crack(x, y, points):
    n = len(points) - 1
    for k in range(n):
        half_width = 1.2 + 1.3 * k / n
        if distance_to_segment(x, y, points[k], points[k + 1]) < half_width:
            return True
    return False


def labels():
    rng = random.Random(SEED)
    vertices = grain_polygon(rng)
    holes = pores(rng, vertices)
    cracked = crack(rng)
    rows = []
    # Row 0 is the top of the picture: y runs downwards here, the image is only drawn.
    for j in range(SIZE):
        row = bytearray(SIZE)
        for i in range(SIZE):
            x, y = i + 0.5, j + 0.5
            if not inside_polygon(x, y, vertices):
                row[i] = BINDER
            elif any(in_pore(x, y, p) for p in holes):
                row[i] = PORE
            elif in_crack(x, y, cracked):
                row[i] = CRACK
            else:
                row[i] = CRYSTAL
        rows.append(bytes(row))
    return rows


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def write_png(path, rows):
    """An 8-bit indexed PNG (colour type 3), each row with filter type 0."""
    header = struct.pack(">IIBBBBB", SIZE, SIZE, 8, 3, 0, 0, 0)
    palette = b"".join(bytes(c) for c in PALETTE)
    raw = b"".join(b"\x00" + row for row in rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", header))
        f.write(chunk(b"PLTE", palette))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "inputs/images/hmx_crystal.png"
    rows = labels()
    write_png(path, rows)
    counts = [sum(row.count(bytes([k])) for row in rows) for k in range(4)]
    print(f"{path}: {SIZE} x {SIZE}, pixels per label (binder, crystal, pore, crack): {counts}")


if __name__ == "__main__":
    main()
