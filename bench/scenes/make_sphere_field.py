#!/usr/bin/env python3
"""Writes the ~250k-triangle sphere field as glTF 2.0 (OUT.gltf + OUT.bin).

The scene of bench/bench_scenes.h's sphereField(20, 25), the SphereField240k
of bench/bench_frame.cpp, as a file both tessera and tessera_llvmpipe load:
400 UV spheres of 25 x 12 quads (600 triangles each, the poles' degenerate
ones included: 240,000 triangles), radius 0.4 on a 20 x 20 grid one unit
apart, one Phong material (kd 0.7, ks 0.3, shininess 32, ka 0.7), the camera
at (0, 6, 6) looking at (0, 0, -8) with a 0.9 rad vertical field of view,
no lights (both renderers then use SCENES.md's default rig).

    python3 bench/scenes/make_sphere_field.py out/field.gltf [--spheres 20] [--segments 25]

Only the standard library; the output is not committed (bench/compare_llvmpipe.sh
makes it).
"""
import argparse
import json
import math
import os
import struct
import sys


def sphere(segments):
    """Positions (= normals) and indices of bench_scenes.h's unit UV sphere."""
    rings = segments // 2
    positions = []
    for r in range(rings + 1):
        for g in range(segments + 1):
            theta = math.pi * r / rings
            phi = 2.0 * math.pi * g / segments
            positions.append((math.sin(theta) * math.cos(phi), math.cos(theta),
                              math.sin(theta) * math.sin(phi)))
    indices = []
    for r in range(rings):
        for g in range(segments):
            a = r * (segments + 1) + g
            b = a + segments + 1
            indices += [a, a + 1, b, a + 1, b + 1, b]
    return positions, indices


def look_at_camera_to_world(eye, target, up):
    """The inverse of glm::lookAt(eye, target, up), column-major (glTF's matrix)."""
    def sub(a, b): return [a[i] - b[i] for i in range(3)]
    def norm(a):
        length = math.sqrt(sum(x * x for x in a))
        return [x / length for x in a]
    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    f = norm(sub(target, eye))
    s = norm(cross(f, up))
    u = cross(s, f)
    back = [-x for x in f]
    return s + [0.0] + u + [0.0] + back + [0.0] + list(eye) + [1.0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="OUT.gltf (OUT.bin is written beside it)")
    parser.add_argument("--spheres", type=int, default=20, help="spheres per side (default 20)")
    parser.add_argument("--segments", type=int, default=25, help="segments per ring (default 25)")
    args = parser.parse_args()
    if args.spheres < 1 or args.segments < 3:
        sys.exit("make_sphere_field.py: --spheres must be >= 1 and --segments >= 3")
    out = args.out
    if not out.endswith(".gltf"):
        sys.exit("make_sphere_field.py: the output must end in .gltf, got " + out)
    bin_path = out[:-5] + ".bin"

    positions, indices = sphere(args.segments)
    vertex_bytes = b"".join(struct.pack("<3f", *p) for p in positions)
    index_bytes = struct.pack("<%dI" % len(indices), *indices)
    data = vertex_bytes + index_bytes
    lo = [min(p[i] for p in positions) for i in range(3)]
    hi = [max(p[i] for p in positions) for i in range(3)]

    n = args.spheres
    nodes = [{"name": "Camera", "camera": 0,
              "matrix": look_at_camera_to_world([0.0, 6.0, 6.0], [0.0, 0.0, -8.0], [0.0, 1.0, 0.0])}]
    for i in range(n):
        for j in range(n):
            nodes.append({"name": "Sphere_%d_%d" % (i, j), "mesh": 0,
                          "translation": [float(i) - n / 2.0, 0.4, -float(j)],
                          "scale": [0.4, 0.4, 0.4]})
    gltf = {
        "asset": {"version": "2.0", "generator": "Tessera bench/scenes/make_sphere_field.py"},
        "scene": 0,
        "scenes": [{"name": "SphereField", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.1}}],
        "meshes": [{"name": "UVSphere", "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 0}, "indices": 1, "material": 0, "mode": 4}]}],
        "materials": [{
            "name": "Grey",
            "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1.0],
                                     "metallicFactor": 0.0, "roughnessFactor": 0.5},
            "extras": {"phong": {"ambient": [0.7, 0.7, 0.7], "diffuse": [0.7, 0.7, 0.7],
                                 "specular": [0.3, 0.3, 0.3], "shininess": 32.0,
                                 "emission": [0.0, 0.0, 0.0]}}}],
        "buffers": [{"uri": os.path.basename(bin_path), "byteLength": len(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(vertex_bytes), "target": 34962},
            {"buffer": 0, "byteOffset": len(vertex_bytes), "byteLength": len(index_bytes),
             "target": 34963}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"}],
    }
    folder = os.path.dirname(out)
    if folder:
        os.makedirs(folder, exist_ok=True)
    with open(bin_path, "wb") as f:
        f.write(data)
    with open(out, "w") as f:
        json.dump(gltf, f, indent=1)
    triangles = n * n * len(indices) // 3
    print("%s: %d spheres, %d triangles" % (out, n * n, triangles))


if __name__ == "__main__":
    main()
