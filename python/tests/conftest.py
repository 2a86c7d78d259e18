"""Shared fixtures: where the CLI and the default scene are, and a small
glTF writer for scenes the tests make (geometry, camera and
KHR_lights_punctual lights, buffers as a data URI)."""
import base64
import json
import os
import pathlib
import struct
import subprocess

import numpy as np
import pytest

import tessera

SOURCE_DIR = pathlib.Path(os.environ.get("TESSERA_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
DEFAULT_SCENE = SOURCE_DIR / "assets" / "default" / "room.gltf"


@pytest.fixture(scope="session")
def cli():
    """The tessera CLI built beside the module (TESSERA_CLI, set by ctest)."""
    path = os.environ.get("TESSERA_CLI", "")
    if not path or not os.path.exists(path):
        pytest.fail("TESSERA_CLI does not name the built tessera CLI (run the tests through ctest)")
    return path


def run_cli(cli_path, *args, check=True):
    """Runs `tessera ARGS...`; returns the CompletedProcess (text)."""
    p = subprocess.run([cli_path, *map(str, args)], capture_output=True, text=True, timeout=240)
    if check and p.returncode != 0:
        raise AssertionError(f"tessera {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def default_scene_path():
    assert DEFAULT_SCENE.exists(), DEFAULT_SCENE
    return str(DEFAULT_SCENE)


def bits(a):
    """The array's float32 values as their bit patterns (NaN-safe equality)."""
    a = np.ascontiguousarray(a, dtype=np.float32)
    return a.view(np.uint32)


def assert_bit_equal(a, b, what=""):
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    diff = np.count_nonzero(bits(a) != bits(b))
    assert diff == 0, f"{what}: {diff} of {a.size} values differ"


def write_test_gltf(path, lights=(), camera=True, box_translation=(0.0, 0.0, 0.0), box_animation=None):
    """A floor quad and a box on it (phong materials), a camera looking at
    them, and `lights`: dicts with type (point, spot, directional), colour,
    intensity, range, inner/outer cone, and a node `matrix` (column-major,
    16 numbers) placing the light. The box node sits at `box_translation`;
    `box_animation` = (times, translations) adds a LINEAR translation
    animation of it named "Slide". Returns the path."""
    floor_p = [(-4, 0, 4), (4, 0, 4), (4, 0, -4), (-4, 0, -4)]
    floor_n = [(0, 1, 0)] * 4
    floor_i = [0, 1, 2, 0, 2, 3]
    box_p, box_n, box_i = [], [], []
    for axis in range(3):
        for sign in (-1, 1):
            n = [0, 0, 0]
            n[axis] = sign
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            base = len(box_p)
            for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = sign * 0.75
                p[u] = du * 0.75
                p[v] = dv * 0.75
                p[1] += 0.75
                box_p.append(tuple(p))
                box_n.append(tuple(n))
            quad = [base, base + 1, base + 2, base, base + 2, base + 3]
            if sign < 0:
                quad = [base, base + 2, base + 1, base, base + 3, base + 2]
            box_i += quad
    blob = b""
    views, accessors = [], []

    def add(data, fmt, count, type_, component, target, minmax=None):
        nonlocal blob
        raw = struct.pack("<" + fmt * (len(data)), *data)
        while len(blob) % 4:
            blob += b"\0"
        view = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(raw)}
        if target:
            view["target"] = target
        views.append(view)
        blob += raw
        acc = {"bufferView": len(views) - 1, "componentType": component, "count": count, "type": type_}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    def mesh(ps, ns, idx, material):
        flat_p = [c for p in ps for c in p]
        lo = [min(p[k] for p in ps) for k in range(3)]
        hi = [max(p[k] for p in ps) for k in range(3)]
        a_p = add(flat_p, "f", len(ps), "VEC3", 5126, 34962, (lo, hi))
        a_n = add([c for n in ns for c in n], "f", len(ns), "VEC3", 5126, 34962)
        a_i = add(idx, "I", len(idx), "SCALAR", 5125, 34963)
        return {"primitives": [{"attributes": {"POSITION": a_p, "NORMAL": a_n}, "indices": a_i,
                                "material": material}]}

    meshes = [mesh(floor_p, floor_n, floor_i, 0), mesh(box_p, box_n, box_i, 1)]
    materials = [
        {"name": "Floor", "extras": {"phong": {"ambient": [0.5, 0.5, 0.5], "diffuse": [0.6, 0.6, 0.55],
                                               "specular": [0.2, 0.2, 0.2], "shininess": 16.0}}},
        {"name": "Box", "extras": {"phong": {"ambient": [0.6, 0.2, 0.1], "diffuse": [0.7, 0.25, 0.1],
                                             "specular": [0.5, 0.5, 0.5], "shininess": 48.0}}},
    ]
    nodes = [{"name": "Floor", "mesh": 0}, {"name": "Box", "mesh": 1, "translation": list(map(float, box_translation))}]
    animations = []
    if box_animation:
        times, moves = box_animation
        a_in = add(list(map(float, times)), "f", len(times), "SCALAR", 5126, None, ([min(times)], [max(times)]))
        a_out = add([float(c) for m in moves for c in m], "f", len(moves), "VEC3", 5126, None)
        animations.append({"name": "Slide", "samplers": [{"input": a_in, "output": a_out, "interpolation": "LINEAR"}],
                           "channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}]})
    gltf = {"asset": {"version": "2.0"}, "scene": 0, "meshes": meshes, "materials": materials,
            "buffers": [{"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
            "bufferViews": views, "accessors": accessors}
    if camera:
        gltf["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.1, "zfar": 50.0}}]
        # At (0, 3, 7), looking down 0.4 rad about X.
        c, s = np.cos(-0.2), np.sin(-0.2)
        nodes.append({"name": "Cam", "camera": 0, "translation": [0.0, 3.0, 7.0],
                      "rotation": [float(s), 0.0, 0.0, float(c)]})
    if lights:
        gl = []
        for i, L in enumerate(lights):
            d = {"type": L["type"], "color": list(L.get("colour", (1, 1, 1))),
                 "intensity": L.get("intensity", 1.0)}
            if "range" in L:
                d["range"] = L["range"]
            if L["type"] == "spot":
                d["spot"] = {"innerConeAngle": L.get("inner", 0.0), "outerConeAngle": L.get("outer", np.pi / 4)}
            gl.append(d)
            nodes.append({"name": f"Light{i}", "matrix": list(map(float, L["matrix"])),
                          "extensions": {"KHR_lights_punctual": {"light": i}}})
        gltf["extensionsUsed"] = ["KHR_lights_punctual"]
        gltf["extensions"] = {"KHR_lights_punctual": {"lights": gl}}
    if animations:
        gltf["animations"] = animations
    gltf["nodes"] = nodes
    gltf["scenes"] = [{"nodes": list(range(len(nodes)))}]
    pathlib.Path(path).write_text(json.dumps(gltf))
    return str(path)


def light_matrix(position, axis):
    """A node matrix (column-major) at `position` whose local -Z is `axis`
    (not normalized: the loader normalizes it), with X and Y columns chosen
    exactly representable."""
    ax = np.asarray(axis, dtype=np.float64)
    z = -ax
    # Any two columns completing a basis; their lengths do not matter to a light.
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.5 * np.linalg.norm(z) else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, position
    return m.T.reshape(-1)  # column-major
