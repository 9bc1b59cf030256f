#!/usr/bin/env python3
"""Writes a membrane sleeve as a Gmsh mesh (format 2.2, ASCII) for `FE membrane/mesh file`.

The sleeve is a cylinder of radius R from z = 0 to z = L with `segments` nodes on each ring.
--pattern rectangles (default): rings aligned, row spacing about the chord a, each rectangle split
along alternating diagonals, so every triangle contains a generator and its normal is horizontal
(as the generated sleeve of membrane_fe/make_sleeve). --pattern staggered: each ring turned by half
a segment, row spacing a*sqrt(3)/2, nearly equilateral triangles; their facets tilt by about
(pi/n)^2 R / (2 b) out of the vertical, so normal contact forces on them carry vertical load
(docs/membrane.md measures the effect). Usage:

    scripts/sleeve_mesh.py --radius 0.008 --length 0.032 --segments 34 meshes/sleeve_d16_h32.msh
"""
import argparse
import math
import sys


def sleeve(radius, length, segments, staggered):
    chord = 2.0 * radius * math.sin(math.pi / segments)
    rows = max(1, round(length / (chord * (math.sqrt(3.0) / 2.0 if staggered else 1.0))))
    nodes = []
    for k in range(rows + 1):
        for i in range(segments):
            phi = 2.0 * math.pi * (i + (0.5 * (k % 2) if staggered else 0.0)) / segments
            nodes.append((radius * math.cos(phi), radius * math.sin(phi), length * k / rows))
    def node(i, k):
        return k * segments + i % segments
    triangles = []
    for k in range(rows):
        for i in range(segments):
            a, b, c, d = node(i, k), node(i + 1, k), node(i + 1, k + 1), node(i, k + 1)
            if not staggered:
                # Counter-clockwise seen from outside, diagonals alternating as in make_sleeve.
                triangles += [(a, b, c), (a, c, d)] if (i + k) % 2 == 0 else [(a, b, d), (b, c, d)]
                continue
            # Row k+1 sits half a segment ahead (k even) or behind (k odd) of row k.
            if k % 2 == 0:
                triangles.append((node(i, k), node(i + 1, k), node(i, k + 1)))
                triangles.append((node(i + 1, k), node(i + 1, k + 1), node(i, k + 1)))
            else:
                triangles.append((node(i, k), node(i + 1, k), node(i + 1, k + 1)))
                triangles.append((node(i, k), node(i + 1, k + 1), node(i, k + 1)))
    return nodes, triangles


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--radius", type=float, required=True, help="sleeve radius [m]")
    parser.add_argument("--length", type=float, required=True, help="sleeve length [m]")
    parser.add_argument("--segments", type=int, required=True, help="nodes around the circumference")
    parser.add_argument("--pattern", choices=["rectangles", "staggered"], default="rectangles",
                        help="triangulation (default rectangles)")
    parser.add_argument("output", help="the .msh file to write")
    args = parser.parse_args()
    if not (args.radius > 0 and args.length > 0 and args.segments >= 8):
        sys.exit("sleeve_mesh.py: radius and length must be positive and segments at least 8")
    nodes, triangles = sleeve(args.radius, args.length, args.segments, args.pattern == "staggered")
    with open(args.output, "w") as out:
        out.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n" % len(nodes))
        for n, (x, y, z) in enumerate(nodes, start=1):
            out.write("%d %.17g %.17g %.17g\n" % (n, x, y, z))
        out.write("$EndNodes\n$Elements\n%d\n" % len(triangles))
        for e, (a, b, c) in enumerate(triangles, start=1):
            out.write("%d 2 2 1 1 %d %d %d\n" % (e, a + 1, b + 1, c + 1))
        out.write("$EndElements\n")


if __name__ == "__main__":
    main()
