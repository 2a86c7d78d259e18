"""Lights from NumPy arrays (Scene.add_lights) are the lights a glTF file's
KHR_lights_punctual gives, value for value, and render the same image bit
for bit."""
import math

import numpy as np
import pytest

import tessera
from conftest import assert_bit_equal, light_matrix, write_test_gltf

# Positions and axes exactly representable in float32, so the file's double
# numbers and the arrays' float32 ones are the same values.
POINTS = [dict(position=(1.5, 2.5, 1.0), colour=(1.0, 0.8, 0.6), intensity=6.0, range=12.0),
          dict(position=(-2.0, 1.5, 0.5), colour=(0.6, 0.8, 1.0), intensity=3.0)]
SPOT = dict(position=(2.0, 4.0, 3.0), axis=(-1.0, -2.0, -2.0), colour=(1.0, 1.0, 0.9), intensity=20.0,
            inner=0.2, outer=0.45, range=15.0)
SUN = dict(axis=(1.0, -2.0, 2.0), colour=(0.7, 0.8, 1.0), intensity=0.3)


def gltf_lights():
    out = [dict(type="point", colour=p["colour"], intensity=p["intensity"],
                matrix=light_matrix(p["position"], (0, 0, -1)), **({"range": p["range"]} if "range" in p else {}))
           for p in POINTS]
    out.append(dict(type="spot", colour=SPOT["colour"], intensity=SPOT["intensity"], inner=SPOT["inner"],
                    outer=SPOT["outer"], range=SPOT["range"], matrix=light_matrix(SPOT["position"], SPOT["axis"])))
    out.append(dict(type="directional", colour=SUN["colour"], intensity=SUN["intensity"],
                    matrix=light_matrix((0.0, 0.0, 0.0), SUN["axis"])))
    return out


def add_array_lights(scene, spot_intensity=SPOT["intensity"]):
    r = scene.add_lights("point", np.array([p["position"] for p in POINTS]),
                         np.array([p["colour"] for p in POINTS]),
                         intensities=np.array([p["intensity"] for p in POINTS]),
                         ranges=np.array([p.get("range", math.inf) for p in POINTS]))
    assert r == range(0, 2)
    scene.add_lights("spot", np.array([SPOT["position"]], dtype=np.float32), np.array([SPOT["colour"]]),
                     directions=np.array([SPOT["axis"]]), intensities=spot_intensity,
                     inner_cones=SPOT["inner"], outer_cones=SPOT["outer"], ranges=[SPOT["range"]])
    r = scene.add_lights("distant", directions=[SUN["axis"]], colours=SUN["colour"], intensities=SUN["intensity"])
    assert r == range(3, 4)


FIELDS = ("kind", "ambient", "diffuse", "specular", "position", "direction", "attenuation", "range",
          "inner_cone", "outer_cone", "spot_exponent")


@pytest.fixture
def scenes(tmp_path):
    with_lights = tessera.load(write_test_gltf(tmp_path / "lit.gltf", lights=gltf_lights()))
    from_arrays = tessera.load(write_test_gltf(tmp_path / "dark.gltf", lights=()))
    assert len(with_lights.lights) == 4 and len(from_arrays.lights) == 0
    add_array_lights(from_arrays)
    return with_lights, from_arrays


def test_array_lights_equal_the_gltf_lights(scenes):
    gltf, arrays = scenes
    assert len(arrays.lights) == len(gltf.lights)
    for i, (a, b) in enumerate(zip(gltf.lights, arrays.lights)):
        for f in FIELDS:
            assert getattr(a, f) == getattr(b, f), f"light {i} {f}: {getattr(a, f)} != {getattr(b, f)}"


@pytest.mark.parametrize("culling", ["tiles", "clusters", "none"])
def test_array_lights_render_the_gltf_image(scenes, culling):
    gltf, arrays = scenes
    r = tessera.Renderer(2)
    a = r.render(gltf, width=200, height=120, culling=culling, variants=("phong", "toon"))
    b = r.render(arrays, width=200, height=120, culling=culling, variants=("phong", "toon"))
    assert a.warnings == [] and b.warnings == []
    for v in ("phong", "toon"):
        assert_bit_equal(a.variant(v), b.variant(v), v)
    assert float(a.beauty[..., :3].max()) > 0.1  # lit


def test_a_different_array_light_renders_a_different_image(tmp_path):
    gltf = tessera.load(write_test_gltf(tmp_path / "lit.gltf", lights=gltf_lights()))
    other = tessera.load(write_test_gltf(tmp_path / "dark.gltf", lights=()))
    add_array_lights(other, spot_intensity=SPOT["intensity"] * 1.01)
    r = tessera.Renderer(2)
    a = r.render(gltf, width=200, height=120).beauty
    b = r.render(other, width=200, height=120).beauty
    assert not np.array_equal(a, b)


def test_array_arguments_broadcast_and_default_like_gltf():
    s = tessera.Scene()
    s.add_lights("point", np.zeros((3, 3)))
    for light in s.lights:
        assert light.kind == "point"
        assert light.diffuse == (1.0, 1.0, 1.0) and light.specular == (1.0, 1.0, 1.0)
        assert light.ambient == (0.0, 0.0, 0.0)
        assert light.attenuation == (0.0, 0.0, 1.0)  # glTF's inverse square law
        assert light.range == math.inf
    s.add_lights("spot", [[0, 1, 0]], directions=[[0, -2, 0]], ambient=(0.1, 0.2, 0.3),
                 diffuse=[[0.5, 0.5, 0.5]], specular=(0.25, 0.25, 0.25), attenuation=(1, 0.5, 0),
                 spot_exponents=[2.0])
    spot = s.lights[-1]
    assert spot.direction == (0.0, -1.0, 0.0)
    assert spot.inner_cone == 0.0 and spot.outer_cone == pytest.approx(math.pi / 4)
    assert spot.ambient == pytest.approx((0.1, 0.2, 0.3))
    assert spot.diffuse == (0.5, 0.5, 0.5) and spot.specular == (0.25, 0.25, 0.25)
    assert spot.attenuation == (1.0, 0.5, 0.0) and spot.spot_exponent == 2.0
    # Integer arrays are numbers too.
    s.add_lights("point", np.array([[1, 2, 3]], dtype=np.int32), intensities=np.array([2], dtype=np.int64))
    assert s.lights[-1].position == (1.0, 2.0, 3.0) and s.lights[-1].diffuse == (2.0, 2.0, 2.0)


def test_many_lights_from_arrays():
    n = 100_000
    rng = np.random.default_rng(1)
    pos = rng.uniform(-5, 5, (n, 3)).astype(np.float32)
    col = rng.uniform(0, 1, (n, 3)).astype(np.float32)
    rad = rng.uniform(0.2, 1.0, n)
    s = tessera.Scene()
    assert s.add_lights("point", pos, col, ranges=rad, intensities=0.5) == range(n)
    assert len(s.lights) == n
    for i in (0, 12345, n - 1):
        light = s.lights[i]
        assert light.position == tuple(map(float, pos[i]))
        assert light.diffuse == tuple(float(np.float32(c * np.float32(0.5))) for c in col[i])
        assert light.range == float(np.float32(rad[i]))
    assert s.lights[-1].position == tuple(map(float, pos[-1]))
