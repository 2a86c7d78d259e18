"""Bad paths, bad arguments and bad arrays raise the right tessera.Error
subclass, with the CLI's one-line message, and crash nothing."""
import math

import numpy as np
import pytest

import tessera
from conftest import run_cli, write_test_gltf


def cli_message(cli, *args):
    p = run_cli(cli, *args, check=False)
    assert p.returncode != 0
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("tessera: ")
    return p.returncode, line[len("tessera: "):]


def test_exception_hierarchy():
    for cls in (tessera.UsageError, tessera.SceneError, tessera.OutputError, tessera.ResourceError,
                tessera.CancelledError):
        assert issubclass(cls, tessera.Error) and cls is not tessera.Error
    assert issubclass(tessera.UsageError, ValueError)
    assert issubclass(tessera.Error, Exception)
    assert tessera.SceneError.__doc__


def test_missing_file_is_a_scene_error_with_the_cli_message(cli, tmp_path):
    missing = str(tmp_path / "nope.gltf")
    code, message = cli_message(cli, "render", missing, "-o", tmp_path / "o.exr")
    assert code == 3
    with pytest.raises(tessera.SceneError) as e:
        tessera.load(missing)
    assert str(e.value) == message
    assert missing in str(e.value)


def test_invalid_file_is_a_scene_error_with_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}],'
                   ' "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}')
    code, message = cli_message(cli, "render", bad, "-o", tmp_path / "o.exr")
    assert code == 3
    with pytest.raises(tessera.SceneError) as e:
        tessera.load(str(bad))
    assert str(e.value) == message


def test_outside_path_names_the_keyword(cli, tmp_path):
    sub = tmp_path / "scene"
    sub.mkdir()
    (tmp_path / "outside.bin").write_bytes(b"\0" * 64)
    path = sub / "s.gltf"
    path.write_text('{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 64, "uri": "../outside.bin"}]}')
    code, message = cli_message(cli, "render", path, "-o", tmp_path / "o.exr")
    with pytest.raises(tessera.Error) as e:
        tessera.load(str(path))
    assert type(e.value) is {3: tessera.SceneError, 5: tessera.ResourceError}[code]
    # The CLI names its flag, the module its keyword; the rest is the same line.
    assert message.endswith("(allow it with --allow-path DIR)")
    assert str(e.value) == message.replace("--allow-path DIR", "allow_paths=[DIR]")
    tessera.load(str(path), allow_paths=[str(tmp_path)])  # allowed: loads


def test_memory_budget_is_a_resource_error(cli, default_scene_path, tmp_path):
    code, message = cli_message(cli, "render", default_scene_path, "-o", tmp_path / "o.exr",
                                "--memory-budget", "1", "--quiet")
    assert code == 5
    assert message.endswith("(set it with --memory-budget MB)")
    scene = tessera.load(default_scene_path)
    with pytest.raises(tessera.ResourceError) as e:
        tessera.Renderer(1).render(scene, memory_budget_mb=1)
    # The CLI's line, the keyword in place of the flag.
    assert str(e.value) == message.replace("--memory-budget MB", "memory_budget_mb=")
    with pytest.raises(tessera.UsageError):
        tessera.load(default_scene_path, memory_budget_mb=0)


def test_bad_render_arguments_are_usage_errors(default_scene_path):
    scene = tessera.load(default_scene_path)
    r = tessera.Renderer(1)
    bad = [dict(variants=("phong", "nope")), dict(variants=()), dict(variants=("toon", "toon")),
           dict(specular="cook-torrance"), dict(culling="bvh"), dict(aovs=("depth", "colour")),
           dict(width=0), dict(height=-3), dict(time=math.nan), dict(time=math.inf), dict(threads=0), dict(tile_size=3),
           dict(camera="NoSuchCamera"), dict(camera=7), dict(camera=3.5), dict(ambient="pbr"),
           dict(look_from=(0, math.nan, 0)), dict(fov=math.inf), dict(animation="NoSuchAnimation"),
           dict(animation=-1), dict(animation=3.5)]
    for kw in bad:
        with pytest.raises(tessera.UsageError):
            r.render(scene, width=kw.pop("width", 32), height=kw.pop("height", 32), **kw)
    with pytest.raises(tessera.UsageError, match="time"):
        r.render(scene, width=8, height=8, time=math.nan)
    # The renderer still works after every error.
    assert r.render(scene, width=32, height=32, time=0.0).beauty.shape == (32, 32, 4)


def test_bad_frame_queries_are_usage_errors(default_scene_path):
    frame = tessera.Renderer(1).render(tessera.load(default_scene_path), width=16, height=16)
    for call in (lambda: frame.variant("toon"), lambda: frame.aov("lightcount"), lambda: frame.aov("zz"),
                 lambda: frame.channel("lightcount.Y"), lambda: frame.channel("Q"),
                 lambda: frame.variant("nope")):
        with pytest.raises(tessera.UsageError):
            call()
    assert frame.light_count is None


BAD_ARRAYS = [
    ("point", dict(positions=np.zeros((4, 2)))),                       # not N x 3
    ("point", dict(positions=np.zeros((4, 3, 1)))),                    # 3-D
    ("point", dict(positions=np.zeros(3))),                            # 1-D
    ("point", dict(positions=[[0, 0, 0], [math.nan, 0, 0]])),          # NaN
    ("point", dict(positions=[[0, 0, math.inf]])),                     # inf
    ("point", dict(positions=np.array([["a", "b", "c"]]))),            # strings
    ("point", dict(positions=np.zeros((2, 3), dtype=complex))),        # complex
    ("point", dict(positions=np.zeros((2, 3), dtype=bool))),           # bool
    ("point", dict(positions=np.array([[object(), 1, 2]], dtype=object))),
    ("point", dict(positions=np.zeros((2, 3)), colours=np.zeros((3, 3)))),   # N mismatch
    ("point", dict(positions=np.zeros((2, 3)), colours=np.zeros((2, 4)))),
    ("point", dict(positions=np.zeros((2, 3)), intensities=[1.0, -1.0])),
    ("point", dict(positions=np.zeros((2, 3)), intensities=[1.0, math.nan])),
    ("point", dict(positions=np.zeros((2, 3)), ranges=[1.0, 0.0])),
    ("point", dict(positions=np.zeros((2, 3)), ranges=[1.0, math.nan])),
    ("point", dict(positions=np.zeros((2, 3)), ranges=[1.0, -math.inf])),
    ("point", dict(positions=np.zeros((2, 3)), attenuation=(0, 0, 0))),
    ("point", dict(positions=np.zeros((2, 3)), attenuation=[[1, 0, 0], [-1, 0, 1]])),
    ("point", dict(positions=np.zeros((1, 3)), directions=[[0, -1, 0]])),   # points have none
    ("spot", dict(positions=np.zeros((1, 3)))),                             # no directions
    ("spot", dict(positions=np.zeros((1, 3)), directions=[[0, 0, 0]])),     # zero direction
    ("spot", dict(positions=np.zeros((1, 3)), directions=[[0, -1, 0]], outer_cones=[2.0])),
    ("spot", dict(positions=np.zeros((1, 3)), directions=[[0, -1, 0]], inner_cones=-0.1)),
    ("distant", dict(positions=np.zeros((1, 3)), directions=[[0, -1, 0]])),
    ("distant", dict()),
    ("distant", dict(directions=[[0, -1, 0]], ranges=[3.0])),
    ("ambient", dict(positions=np.zeros((1, 3)))),
    ("laser", dict(positions=np.zeros((1, 3)))),
    ("point", dict(positions="not an array")),
]


@pytest.mark.parametrize("kind,kw", BAD_ARRAYS, ids=[str(i) for i in range(len(BAD_ARRAYS))])
def test_bad_arrays_raise_usage_errors_and_add_nothing(kind, kw):
    s = tessera.Scene()
    s.add_lights("point", np.ones((2, 3)))
    with pytest.raises(tessera.UsageError):
        s.add_lights(kind, **kw)
    assert len(s.lights) == 2  # all or nothing


def test_nan_message_names_the_argument_and_light():
    s = tessera.Scene()
    with pytest.raises(tessera.UsageError, match=r"positions\[1\] is not finite"):
        s.add_lights("point", [[0, 0, 0], [0, math.nan, 0]])
    with pytest.raises(tessera.UsageError, match=r"colours has shape \(2, 4\)"):
        s.add_lights("point", np.zeros((2, 3)), np.zeros((2, 4)))


def test_bad_edits_are_usage_errors(default_scene_path):
    scene = tessera.load(default_scene_path)
    light = scene.lights[0]
    for field, value in (("diffuse", (1, 2)), ("diffuse", (math.nan, 0, 0)), ("range", 0.0),
                         ("attenuation", (0, 0, 0)), ("outer_cone", 3.0), ("kind", "laser"),
                         ("direction", (0, 0, 0)), ("spot_exponent", -1)):
        with pytest.raises(tessera.UsageError):
            setattr(light, field, value)
    cam = scene.camera
    for field, value in (("yfov", 0.0), ("yfov", 4.0), ("znear", -1.0), ("projection", "fisheye"),
                         ("camera_to_world", np.eye(3))):
        with pytest.raises(tessera.UsageError):
            setattr(cam, field, value)
    with pytest.raises(tessera.UsageError):
        scene.materials[0].shininess = -2
    with pytest.raises(tessera.UsageError):
        tessera.Light(kind="point", colour=(1, 1, 1))  # unknown keyword
    with pytest.raises(IndexError):
        scene.lights[99]
    with pytest.raises(tessera.UsageError):
        scene.select_camera("NoSuchCamera")


def test_element_of_a_removed_light_raises_index_error():
    s = tessera.Scene()
    s.add_lights("point", np.zeros((2, 3)))
    last = s.lights[1]
    del s.lights[1]
    with pytest.raises(IndexError):
        last.diffuse


def test_output_errors(default_scene_path, tmp_path):
    frame = tessera.Renderer(1).render(tessera.load(default_scene_path), width=16, height=16)
    missing = tmp_path / "no" / "such" / "folder"
    with pytest.raises(tessera.OutputError):
        tessera.write_exr(str(missing / "a.exr"), frame)
    with pytest.raises(tessera.OutputError):
        tessera.write_png(str(missing / "a.png"), frame)
    assert not missing.exists()
    with pytest.raises(tessera.UsageError):
        tessera.write_exr(str(tmp_path / "a.exr"), frame, aovs=("lightcount",))
    with pytest.raises(tessera.UsageError):
        tessera.write_png(str(tmp_path / "a.png"), np.zeros((4, 4, 2)))
    with pytest.raises(tessera.UsageError):
        tessera.write_png(str(tmp_path / "a.png"), frame, tonemap="filmic")
    with pytest.raises(tessera.UsageError):
        tessera.write_png(str(tmp_path / "a.png"), frame, bits=12)
    with pytest.raises(tessera.UsageError):
        tessera.write_exr(str(tmp_path / "a.exr"), "not a frame")
    assert not (tmp_path / "a.exr").exists() and not (tmp_path / "a.png").exists()


def test_scene_without_lights_warns_like_the_cli(tmp_path):
    scene = tessera.load(write_test_gltf(tmp_path / "dark.gltf"))
    frame = tessera.Renderer(1).render(scene, width=32, height=32)
    assert frame.warnings == ["scene has no lights: using the default light rig"]
    frame = tessera.Renderer(1).render(scene, width=32, height=32, default_lights=False)
    assert frame.warnings == ["scene has no lights and default lights are off"]
    assert float(frame.beauty[..., :3].max()) == 0.0
