"""Scenes read and edited from Python: cameras, lights, materials, ambient;
edits reach the next render, copies stay apart."""
import math

import numpy as np
import pytest

import tessera


@pytest.fixture
def scene(default_scene_path):
    return tessera.load(default_scene_path)


def render(scene, **kw):
    return tessera.Renderer(2).render(scene, width=96, height=54, **kw)


def test_reading_the_default_scene(scene):
    assert scene.mesh_count > 0 and scene.triangle_count == 26920
    assert [l.name for l in scene.lights] == ["WarmLamp", "CoolLamp", "CeilingSpot", "SkyFill"]
    assert [l.kind for l in scene.lights] == ["point", "point", "spot", "distant"]
    spot = scene.lights[2]
    assert spot.inner_cone == pytest.approx(0.279253) and spot.outer_cone == pytest.approx(0.471239)
    assert spot.spot_exponent == 2.0 and spot.attenuation == pytest.approx((1.0, 0.045, 0.0075))
    assert scene.lights[0].range == pytest.approx(14.0) and scene.lights[3].range == math.inf
    assert scene.camera.name == "MainCamera" and len(scene.cameras) == 1
    assert scene.camera.yfov == pytest.approx(0.872665)
    assert scene.camera.eye == pytest.approx((0.0, 2.8, 7.4))
    m = scene.camera.camera_to_world
    assert m.shape == (4, 4) and m[3].tolist() == [0, 0, 0, 1] and m[:3, 3] == pytest.approx([0, 2.8, 7.4])
    assert "Plaster" in [mat.name for mat in scene.materials]
    assert scene.ambient == pytest.approx((0.04, 0.04, 0.05))
    assert scene.path.endswith("room.gltf") and scene.load_ms > 0
    assert all(isinstance(l, tessera.Light) and l.in_scene for l in scene.lights)


def test_light_edits_reach_the_render(scene):
    before = render(scene).beauty
    scene.lights[0].diffuse = (5.0, 0.0, 0.0)
    after = render(scene).beauty
    assert after[..., 0].sum() > before[..., 0].sum()
    assert np.array_equal(after[..., 3], before[..., 3])
    scene.lights.clear()
    scene.ambient = (0, 0, 0)
    dark = render(scene, default_lights=False)
    # No light, no ambient: what is left is the emission (the lamps' bulbs).
    assert np.array_equal(dark.channel("R"), dark.gbuffer["ke.r"])
    assert float(dark.channel("R").max()) > 0 and dark.channel("G")[dark.gbuffer["ke.g"] == 0].max() == 0


def test_lists_append_copy_and_delete(scene):
    lamp = tessera.Light(kind="point", position=(0, 3, 0), diffuse=(1, 1, 1), attenuation=(1, 0.1, 0.01))
    assert not lamp.in_scene
    scene.lights.append(lamp)
    assert len(scene.lights) == 5 and scene.lights[-1].position == (0.0, 3.0, 0.0)
    lamp.position = (9, 9, 9)  # a copy went in
    assert scene.lights[-1].position == (0.0, 3.0, 0.0)
    scene.lights[0] = lamp
    assert scene.lights[0].position == (9.0, 9.0, 9.0)
    del scene.lights[0]
    assert len(scene.lights) == 4 and scene.lights[0].name == "CoolLamp"
    assert [l.name for l in scene.lights][-1] == ""
    free = scene.lights[0].copy()
    free.name = "x"
    assert scene.lights[0].name == "CoolLamp"


def test_material_edit_changes_the_albedo(scene):
    frame = render(scene, aovs=("albedo",))
    kd = frame.gbuffer["kd.r"].copy()
    for mat in scene.materials:
        mat.diffuse = (0.25, 0.5, 0.75)
    albedo = render(scene).aov("albedo")
    covered = render(scene).channel("A") > 0
    assert np.all(albedo[covered] == np.float32([0.25, 0.5, 0.75]))
    assert not np.array_equal(kd, albedo[..., 0])


def test_cameras_select_and_override(scene):
    cam = tessera.Camera.look_at(eye=(4, 3, 6), target=(0, 1, 0), yfov=1.0)
    assert cam.forward == pytest.approx(tuple(np.array([-4, -2, -6]) / np.linalg.norm([-4, -2, -6])), abs=1e-6)
    a = render(scene)
    b = render(scene, camera=cam)
    assert not np.array_equal(a.beauty, b.beauty)
    assert b.camera.eye == pytest.approx((4, 3, 6))
    assert scene.camera.name == "MainCamera"  # an override leaves the scene as it was
    scene.camera = cam
    c = render(scene)
    assert np.array_equal(b.beauty, c.beauty)
    assert scene.select_camera(0).name == "MainCamera"
    assert np.array_equal(render(scene).beauty, a.beauty)
    assert np.array_equal(render(scene, camera="MainCamera").beauty, a.beauty)
    scene.camera = None
    d = render(scene)
    assert np.array_equal(d.beauty, render(scene, camera="default").beauty)
    scene.cameras[0].yfov = 0.5
    assert scene.cameras[0].yfov == 0.5


def test_copy_is_independent(scene):
    other = scene.copy()
    other.lights[0].diffuse = (0, 0, 0)
    other.add_lights("point", np.zeros((3, 3)))
    assert len(scene.lights) == 4 and scene.lights[0].diffuse != (0.0, 0.0, 0.0)
    assert len(other.lights) == 7


def test_empty_scene_renders(scene):
    empty = tessera.Scene()
    frame = tessera.Renderer(1).render(empty, width=16, height=8)
    assert frame.warnings[-1] == "scene has no meshes"
    assert frame.beauty.shape == (8, 16, 4) and not frame.beauty.any()


def test_frame_metadata(scene):
    frame = render(scene, variants="toon", aovs=["depth"])
    assert frame.variants == ("toon",) and frame.aovs == ("depth",)
    assert (frame.width, frame.height) == (96, 54)
    assert frame.world_to_clip == pytest.approx(frame.view_to_clip @ frame.world_to_view, abs=1e-5)
    pid = frame.primitive_id()
    covered = frame.channel("A") > 0
    assert (pid[~covered] == -1).all() and (pid[covered] >= 0).all()
    vis = frame.gbuffer["visibility"]
    assert np.array_equal(frame.back_face(), (vis != tessera.NO_PRIMITIVE) & ((vis & tessera.BACK_FACE_BIT) != 0))
    assert frame.render_ms > 0
    assert "Frame" in repr(frame) and tessera.Frame.__doc__ and tessera.Renderer.render.__doc__


def test_region_renders_the_full_frames_pixels(scene):
    full = render(scene, aovs=("depth",))
    part = render(scene, region=(10, 5, 50, 40), aovs=("depth",))
    assert full.region == (0, 0, 96, 54) and part.region == (10, 5, 50, 40)
    assert part.beauty.shape == full.beauty.shape
    assert np.array_equal(part.beauty[5:40, 10:50], full.beauty[5:40, 10:50])
    assert np.array_equal(part.aov("depth")[5:40, 10:50], full.aov("depth")[5:40, 10:50])
    with pytest.raises(tessera.UsageError):
        render(scene, region=(0, 0, 200, 10))  # outside the image
    with pytest.raises(tessera.UsageError):
        render(scene, region=(1, 2, 3))
