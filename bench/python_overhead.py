#!/usr/bin/env python3
"""Python overhead per frame over the C++ render, and a million lights from
NumPy arrays.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--frames 20] [--lights 1048576]

1. The default scene at 1920x1080, rendered --frames times by one Renderer.
   Per frame: the wall time of renderer.render() in Python, and frame.render_ms,
   the wall time of the C++ Renderer::render call inside it (measured by the
   binding around that call alone). Their difference is the module's
   overhead: argument parsing, releasing and taking back the GIL, picking a
   buffer, making the Frame. Then the cost of reaching every plane as a view
   (frame.gbuffer, frame.channel, frame.aov('depth')), and, separately, of
   the one copy the module makes on request: frame.beauty (H x W x 4
   interleaved from the planar image).
2. --lights point lights (default 1,048,576 = 2^20) from arrays: the NumPy
   arrays are made (not counted), scene.add_lights is timed ("load"), then
   one frame at 1920x1080 with tile culling, timed as above.

Prints a Markdown report (bench/results/python.md holds one).
"""
import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np

import tessera

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ms(t0):
    return (time.perf_counter() - t0) * 1e3


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=os.path.join(ROOT, "assets", "default", "room.gltf"))
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--lights", type=int, default=1 << 20)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--range-min", type=float, default=0.08, help="light ranges: uniform in [min, max]")
    ap.add_argument("--range-max", type=float, default=0.24)
    args = ap.parse_args()

    t0 = time.perf_counter()
    scene = tessera.load(args.scene)
    load_ms = ms(t0)
    renderer = tessera.Renderer(args.threads)
    print(f"# Python module: overhead per frame and {args.lights:,} lights from arrays\n")
    print(f"`{' '.join([os.path.basename(sys.executable)] + sys.argv)}`  ")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{renderer.threads} render threads; Python {platform.python_version()}, NumPy {np.__version__}; "
          f"load average {os.getloadavg()[0]:.1f} at the start (the machine is shared)\n")

    # 1. Overhead per frame.
    size = dict(width=args.width, height=args.height)
    for _ in range(2):  # the two pooled frames' buffers, allocated once
        frame = renderer.render(scene, **size)
    walls, cpps, views, beauties = [], [], [], []
    for _ in range(args.frames):
        t0 = time.perf_counter()
        frame = renderer.render(scene, **size)
        walls.append(ms(t0))
        cpps.append(frame.render_ms)
        t0 = time.perf_counter()
        planes = frame.gbuffer
        chans = [frame.channel(c) for c in ("R", "G", "B", "A")]
        depth = frame.aov("depth")
        views.append(ms(t0))
        t0 = time.perf_counter()
        beauty = frame.beauty
        beauties.append(ms(t0))
        del planes, chans, depth, beauty
    over = [w - c for w, c in zip(walls, cpps)]
    med = statistics.median
    print(f"## Per frame, {args.width}x{args.height}, default scene ({scene.triangle_count:,} triangles, "
          f"{len(scene.lights)} lights), {args.frames} frames\n")
    print("| | median ms | min ms | max ms |")
    print("|---|---:|---:|---:|")
    for name, xs in (("renderer.render() in Python", walls), ("C++ Renderer::render (frame.render_ms)", cpps),
                     ("**overhead** (the difference)", over),
                     (f"every plane as a view ({len(frame.gbuffer) + 5} arrays)", views),
                     ("frame.beauty (the one copy, on request)", beauties)):
        print(f"| {name} | {med(xs):.3f} | {min(xs):.3f} | {max(xs):.3f} |")
    print(f"\nScene load (tessera.load): {load_ms:.1f} ms.\n")

    # 2. A million lights from arrays.
    n = args.lights
    rng = np.random.default_rng(2026)
    t0 = time.perf_counter()
    positions = rng.uniform([-4.8, 0.05, -4.8], [4.8, 5.9, 4.8], (n, 3)).astype(np.float32)
    colours = rng.uniform(0.2, 1.0, (n, 3)).astype(np.float32)
    ranges = rng.uniform(args.range_min, args.range_max, n).astype(np.float32)
    arrays_ms = ms(t0)
    lit = scene.copy()
    t0 = time.perf_counter()
    lit.add_lights("point", positions, colours, intensities=0.02, ranges=ranges)
    add_ms = ms(t0)
    t0 = time.perf_counter()
    frame = renderer.render(lit, culling="tiles", **size)
    first_wall = ms(t0)
    first_cpp = frame.render_ms
    t0 = time.perf_counter()
    frame = renderer.render(lit, culling="tiles", **size)
    wall = ms(t0)
    s = frame.stats
    print(f"## {n:,} point lights from NumPy arrays (default scene + {n:,} lights, ranges {args.range_min}-{args.range_max})\n")
    print("| step | ms |")
    print("|---|---:|")
    print(f"| make the arrays with NumPy (not the module's) | {arrays_ms:.1f} |")
    print(f"| scene.add_lights (validate + build {n:,} C++ lights) | {add_ms:.1f} |")
    print(f"| first render, 1920x1080, tiles: renderer.render() | {first_wall:.1f} |")
    print(f"| of it, C++ Renderer::render | {first_cpp:.1f} |")
    print(f"| second render: renderer.render() | {wall:.1f} |")
    print(f"| of it, C++ Renderer::render | {frame.render_ms:.1f} |")
    t = s["timings_ms"]
    print(f"\nLoad average {os.getloadavg()[0]:.1f} at the end.")
    print(f"\nSecond frame's stats: gbuffer {t['gbuffer']:.1f} ms, lighting {t['lighting']:.1f} ms "
          f"(culling {s['lighting_detail_ms']['culling']:.1f} ms), {s['lights']:,} lights, "
          f"{s['lights_per_pixel']:.2f} lights per covered pixel, kernel {s['lighting_kernel']}.")


if __name__ == "__main__":
    main()
