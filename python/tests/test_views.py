"""The arrays are views of the frame's memory (no copy), read-only, based on
the Frame, and outlive the Python Frame object safely; the renderer reuses
buffers nothing holds, and never draws over a frame still held."""
import gc

import numpy as np
import pytest

import tessera


def address(a):
    return a.__array_interface__["data"][0]


@pytest.fixture(scope="module")
def scene(default_scene_path):
    return tessera.load(default_scene_path)


def render(renderer, scene, **kw):
    return renderer.render(scene, width=96, height=64, aovs=("depth", "lightcount"), **kw)


def test_planes_are_views_based_on_the_frame(scene):
    frame = render(tessera.Renderer(2), scene)
    views = {name: frame.channel(name) for name in frame.channels}
    views.update({f"gbuffer {k}": v for k, v in frame.gbuffer.items()})
    views["aov depth"] = frame.aov("depth")
    views["aov lightcount"] = frame.aov("lightcount")
    views["light_count"] = frame.light_count
    for name, v in views.items():
        assert v.base is frame, name
        assert not v.flags.owndata and not v.flags.writeable, name
        assert v.shape == (64, 96) and v.flags.c_contiguous, name
    # The same memory each time: nothing is copied per access.
    assert address(frame.channel("R")) == address(frame.channel("R"))
    assert address(frame.aov("depth")) == address(frame.gbuffer["view_depth"]) == address(frame.channel("Z"))
    assert address(frame.gbuffer["kd.r"]) == address(frame.channel("albedo.R"))
    assert frame.gbuffer["visibility"].dtype == np.uint32
    # Distinct planes are distinct memory.
    assert not np.shares_memory(frame.channel("R"), frame.channel("G"))


def test_material_plane_indexes_the_scenes_materials(scene):
    # The default scene has no textures: the coefficient planes are the
    # materials' own, expanded by the material plane.
    frame = render(tessera.Renderer(2), scene)
    g = frame.gbuffer
    material, visibility = g["material"], g["visibility"]
    assert material.dtype == np.uint32
    empty = visibility == tessera.NO_PRIMITIVE  # none, in the room; see below
    assert (~empty).any()
    assert np.all(material[empty] == tessera.NO_MATERIAL)
    assert np.all(g["kd.r"][empty] == 0) and np.all(g["shininess"][empty] == 0)
    used = np.unique(material[~empty])
    assert len(used) >= 2
    for m in used:
        mat = scene.materials[int(m)]
        here = material == m
        for k, channel in enumerate("rgb"):
            assert np.all(g[f"kd.{channel}"][here] == np.float32(mat.diffuse[k])), (m, channel)
            assert np.all(g[f"ka.{channel}"][here] == np.float32(mat.ambient[k])), (m, channel)
        assert np.all(g["shininess"][here] == np.float32(mat.shininess)), m
    # Expanded once per frame: the same memory on every access.
    assert address(frame.gbuffer["ks.b"]) == address(g["ks.b"])
    # Seen from outside, the room leaves background pixels.
    outside = tessera.Renderer(2).render(scene, width=96, height=64, camera="default")
    g = outside.gbuffer
    empty = g["visibility"] == tessera.NO_PRIMITIVE
    assert empty.any()
    assert np.all(g["material"][empty] == tessera.NO_MATERIAL)
    assert np.all(g["kd.r"][empty] == 0) and np.all(g["shininess"][empty] == 0)


def test_views_are_read_only(scene):
    frame = render(tessera.Renderer(2), scene)
    with pytest.raises(ValueError):
        frame.channel("R")[0, 0] = 1.0
    with pytest.raises(ValueError):
        frame.gbuffer["depth"][:] = 0
    with pytest.raises(ValueError):
        frame.beauty[0, 0, 0] = 1.0


def test_interleaved_arrays_are_made_once(scene):
    frame = render(tessera.Renderer(2), scene)
    b = frame.beauty
    assert b.shape == (64, 96, 4) and b.dtype == np.float32
    assert frame.beauty is b  # cached on the frame
    assert frame.aov("normal") is frame.aov("normal")
    assert np.array_equal(b[..., 1], frame.channel("G"))
    assert frame.aov("normal").shape == (64, 96, 3)


def test_arrays_outlive_the_frame_object(scene):
    renderer = tessera.Renderer(2)
    frame = render(renderer, scene)
    depth = frame.aov("depth")
    kd = frame.gbuffer["kd.g"]
    beauty = frame.beauty
    expected = (depth.copy(), kd.copy(), beauty.copy())
    ptr = address(depth)
    del frame
    gc.collect()
    # Frames of other scenes and sizes from the same renderer: none may draw
    # into the memory the arrays still hold.
    other = tessera.load(str(__import__("conftest").DEFAULT_SCENE))
    other.lights.clear()
    other.ambient = (0.3, 0.3, 0.3)
    for _ in range(4):
        f = render(renderer, other, culling="none")
        assert address(f.aov("depth")) != ptr
        f2 = renderer.render(other, width=96, height=64, camera="default")
        assert address(f2.aov("depth")) != ptr
        del f, f2
    assert np.array_equal(depth, expected[0], equal_nan=True)
    assert np.array_equal(kd, expected[1])
    assert np.array_equal(beauty, expected[2])
    assert depth.base.width == 96  # the frame, alive through its array
    # Dropping the last array frees the frame for reuse.
    del depth, kd, beauty
    gc.collect()


def test_renderer_reuses_the_buffers_of_dropped_frames(scene):
    renderer = tessera.Renderer(2)
    a = render(renderer, scene)
    b = render(renderer, scene)  # a is still held: b gets other buffers
    pa, pb = address(a.channel("R")), address(b.channel("R"))
    assert pa != pb
    del a
    c = render(renderer, scene)  # a's buffers, now free
    assert address(c.channel("R")) == pa
    del b
    d = render(renderer, scene)
    assert address(d.channel("R")) == pb
    # The typical loop alternates between two frames' buffers.
    seen = set()
    frame = d
    del c, d
    for _ in range(6):
        frame = render(renderer, scene)
        seen.add(address(frame.channel("R")))
    assert seen == {pa, pb}
    # And the images of a reused frame are those of a fresh one.
    fresh = render(tessera.Renderer(2), scene)
    assert np.array_equal(frame.beauty, fresh.beauty)


def test_a_frame_used_every_way_is_freed_when_dropped(scene):
    """No reference cycle keeps a frame alive: after every accessor, dropping
    the Frame and its arrays frees its buffers for the next render."""
    renderer = tessera.Renderer(2)
    a = render(renderer, scene)
    b = render(renderer, scene)
    pa = address(a.channel("R"))
    for use in (lambda f: f.gbuffer, lambda f: f.beauty, lambda f: f.aov("normal"), lambda f: f.aov("depth"),
                lambda f: f.stats, lambda f: f.channel("Z"), lambda f: f.variant("phong"),
                lambda f: f.light_count, lambda f: f.primitive_id(), lambda f: f.camera,
                lambda f: f.warnings):
        use(a)
    del a
    gc.collect()
    c = render(renderer, scene)
    assert address(c.channel("R")) == pa
    assert b.width == 96
