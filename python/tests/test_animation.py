"""render(time=...) poses an animated scene: a box sliding from x = 0 to 2
over 2 s renders, at 0.5 s and 2 s, the image of the same box placed there in
a static file; a scene without animations is the same at every time."""
import numpy as np
import pytest

import tessera
from conftest import assert_bit_equal, light_matrix, write_test_gltf

LIGHTS = [dict(type="point", intensity=8.0, range=20.0, matrix=light_matrix((0.5, 3.0, 2.0), (0, 0, -1)))]


def render(scene, **kw):
    return tessera.Renderer(2).render(scene, width=160, height=96, **kw)


@pytest.fixture
def animated(tmp_path):
    return tessera.load(write_test_gltf(tmp_path / "anim.gltf", lights=LIGHTS,
                                        box_animation=([0.0, 2.0], [(0, 0, 0), (2, 0, 0)])))


def test_animation_metadata(animated):
    assert animated.animations == ["Slide"]
    assert animated.animation_time_range() == (0.0, 2.0)
    assert animated.animation_time_range("Slide") == (0.0, 2.0)
    assert animated.animation_time_range(0) == (0.0, 2.0)
    with pytest.raises(tessera.UsageError):
        animated.animation_time_range("Nope")


@pytest.mark.parametrize("time,x", [(0.0, 0.0), (0.5, 0.5), (2.0, 2.0), (5.0, 2.0), (-1.0, 0.0)])
def test_time_poses_the_scene(animated, tmp_path, time, x):
    static = tessera.load(write_test_gltf(tmp_path / "static.gltf", lights=LIGHTS, box_translation=(x, 0, 0)))
    a = render(animated, time=time, aovs=("depth",))
    b = render(static, aovs=("depth",))
    assert_bit_equal(a.beauty, b.beauty, f"beauty at {time} s")
    assert_bit_equal(a.aov("depth"), b.aov("depth"), f"depth at {time} s")


def test_times_differ_and_the_selection_counts(animated):
    assert not np.array_equal(render(animated, time=0.0).beauty, render(animated, time=1.0).beauty)
    assert np.array_equal(render(animated, time=1.0, animation="Slide").beauty,
                          render(animated, time=1.0, animation=0).beauty)
    with pytest.raises(tessera.UsageError):
        render(animated, time=1.0, animation="Nope")


def test_a_static_scene_is_the_same_at_every_time(tmp_path):
    static = tessera.load(write_test_gltf(tmp_path / "static.gltf", lights=LIGHTS))
    assert static.animations == [] and static.animation_time_range() is None
    assert np.array_equal(render(static, time=0.0).beauty, render(static, time=3.0).beauty)
