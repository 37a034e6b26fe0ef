#!/usr/bin/env python3
"""Writes the bundled robots' visual meshes, assets/meshes/*.stl (binary STL, metres), which
urdf/cart_pendulum.urdf, urdf/two_wheel_pendulum.urdf and urdf/three_rrr.urdf reference as
package://loopsim/assets/meshes/NAME.stl (the package is the repository: package.xml at its
root). Deterministic: running it again rewrites the same bytes. Only visuals: each link's
<collision> stays the primitive the physics has always used.

    python3 scripts/make_assets.py
"""
import math
import pathlib
import struct

OUT = pathlib.Path(__file__).resolve().parent.parent / "assets" / "meshes"


def box(lo, hi):
    """The 12 outward-wound triangles of an axis-aligned box."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    c = [(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return [t for a, b, cc, d in quads for t in ((c[a], c[b], c[cc]), (c[a], c[cc], c[d]))]


def ring(r_in, r_out, z0, z1, n=48):
    """A tube about z between radii r_in and r_out (r_in = 0: a solid cylinder)."""
    tris = []
    for k in range(n):
        a, b = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        o = [(r_out * math.cos(t), r_out * math.sin(t)) for t in (a, b)]
        i = [(r_in * math.cos(t), r_in * math.sin(t)) for t in (a, b)]

        def p(xy, z):
            return (xy[0], xy[1], z)

        tris += [(p(o[0], z0), p(o[1], z0), p(o[1], z1)), (p(o[0], z0), p(o[1], z1), p(o[0], z1))]
        for z, up in ((z1, True), (z0, False)):
            if r_in == 0:
                f = ((0.0, 0.0, z), p(o[0], z), p(o[1], z))
                tris.append(f if up else (f[0], f[2], f[1]))
            else:
                f1 = (p(i[0], z), p(o[0], z), p(o[1], z))
                f2 = (p(i[0], z), p(o[1], z), p(i[1], z))
                tris += [f1, f2] if up else [(f1[0], f1[2], f1[1]), (f2[0], f2[2], f2[1])]
        if r_in > 0:
            tris += [(p(i[1], z0), p(i[0], z0), p(i[0], z1)), (p(i[1], z0), p(i[0], z1), p(i[1], z1))]
    return tris


def moved(tris, dx=0.0, dy=0.0, dz=0.0):
    return [tuple((x + dx, y + dy, z + dz) for x, y, z in t) for t in tris]


def about_y(tris):
    """z-axis geometry turned to lie along y (a wheel on an axle along y)."""
    return [tuple((x, -z, y) for x, y, z in t) for t in tris]


def stadium(half_length, radius, z0, z1, n=24):
    """A bar along x with rounded ends: a box between two discs."""
    tris = box((-half_length, -radius, z0), (half_length, radius, z1))
    for cx in (-half_length, half_length):
        tris += moved(ring(0.0, radius, z0, z1, n), dx=cx)
    return tris


def write(name, tris):
    def normal(t):
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
        u, v = (bx - ax, by - ay, bz - az), (cx - ax, cy - ay, cz - az)
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        m = math.sqrt(sum(c * c for c in n)) or 1.0
        return tuple(c / m for c in n)

    data = bytearray(b"loopsim " + name.encode() + b" (scripts/make_assets.py)")
    data = data.ljust(80, b" ")
    data += struct.pack("<I", len(tris))
    for t in tris:
        data += struct.pack("<3f", *normal(t))
        for v in t:
            data += struct.pack("<3f", *v)
        data += b"\0\0"
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{name}.stl").write_bytes(bytes(data))
    print(f"assets/meshes/{name}.stl: {len(tris)} triangles, {len(data)} bytes")


def cart():
    """The cart-pendulum's cart, inside its 0.3 x 0.2 x 0.1 m collision box: a body on four
    wheels, an axle along y at each end."""
    tris = box((-0.15, -0.08, -0.01), (0.15, 0.08, 0.05))
    for x in (-0.1, 0.1):
        for y in (-0.09, 0.09):
            tris += moved(about_y(ring(0.0, 0.03, -0.01, 0.01)), dx=x, dy=y, dz=-0.02)
    return tris


def wheel():
    """The two-wheel pendulum's wheel in its cylinder's frame (axis z; radius 0.0331 m, 15 mm
    wide): a tyre, a hub and five spokes, so that its turning shows."""
    tris = ring(0.026, 0.0331, -0.0075, 0.0075)
    tris += ring(0.0, 0.008, -0.0075, 0.0075, n=24)
    for k in range(5):
        a = 2 * math.pi * k / 5
        spoke = box((0.006, -0.0025, -0.003), (0.027, 0.0025, 0.003))
        c, s = math.cos(a), math.sin(a)
        tris += [tuple((c * x - s * y, s * x + c * y, z) for x, y, z in t) for t in spoke]
    return tris


def rrr_link():
    """A 3-RRR leg link in its box's frame: 0.265 m between joint centres, 3 cm wide, 2 cm
    thick, rounded at both joints."""
    return stadium(0.1325, 0.015, -0.01, 0.01)


if __name__ == "__main__":
    write("cart", cart())
    write("wheel", wheel())
    write("rrr_link", rrr_link())
