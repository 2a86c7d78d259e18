"""The GIL is released while a frame renders: other Python threads run, a
render can be cancelled from another thread, and a scene being rendered
refuses edits instead of racing with the render."""
import threading
import time

import numpy as np
import pytest

import tessera


@pytest.fixture(scope="module")
def heavy_scene(default_scene_path):
    """The default scene with 10,000 more point lights: with culling="none"
    every pixel evaluates all of them (0.5-1 s at 960x540 on two cores)."""
    s = tessera.load(default_scene_path)
    rng = np.random.default_rng(0)
    s.add_lights("point", rng.uniform(-4, 4, (10_000, 3)) + [0, 3, 0], intensities=0.001)
    return s


def render_in_thread(renderer, scene, result, **kw):
    def run():
        result["start"] = time.perf_counter()
        try:
            result["frame"] = renderer.render(scene, **kw)
        except Exception as e:  # noqa: BLE001 - handed to the test
            result["error"] = e
        result["end"] = time.perf_counter()
    t = threading.Thread(target=run)
    t.start()
    return t


def test_another_thread_runs_while_a_frame_renders(heavy_scene):
    renderer = tessera.Renderer(2)
    result = {}
    t = render_in_thread(renderer, heavy_scene, result, width=960, height=540, culling="none")
    ticks = []
    while t.is_alive():
        ticks.append(time.perf_counter())
        x = 0
        for i in range(1000):  # pure Python work: needs the GIL
            x += i
    t.join()
    assert "error" not in result, result.get("error")
    start, end = result["start"], result["end"]
    assert end - start > 0.1, "the render was too short to tell"
    # Ticks strictly inside the render (the GIL held by render() would allow none).
    inside = [x for x in ticks if start + 0.02 < x < end - 0.02]
    assert len(inside) > 20, f"{len(inside)} ticks of the main thread during a {end - start:.2f} s render"
    assert result["frame"].render_ms > 100


def test_a_render_can_be_cancelled_and_edits_wait_for_it(heavy_scene):
    renderer = tessera.Renderer(2)
    result = {}
    # Two lit variants: the renderer looks at the cancel flag between stages
    # (today not inside the lighting pass), so the cancel during the first
    # variant stops the frame before the second.
    # 1920x1080: the first variant takes seconds, so the cancel lands in it.
    t = render_in_thread(renderer, heavy_scene, result, width=1920, height=1080, culling="none",
                         variants=("phong", "toon"))
    time.sleep(0.3)
    assert t.is_alive(), "the render finished before it could be cancelled"
    # The scene is being read: an edit is refused, not raced.
    with pytest.raises(tessera.UsageError, match="being rendered"):
        heavy_scene.ambient = (1, 1, 1)
    with pytest.raises(tessera.UsageError, match="being rendered"):
        heavy_scene.add_lights("point", np.zeros((1, 3)))
    with pytest.raises(tessera.UsageError, match="being rendered"):
        heavy_scene.lights[0].diffuse = (1, 0, 0)
    renderer.cancel()
    t.join(timeout=60)
    assert not t.is_alive()
    assert isinstance(result.get("error"), tessera.CancelledError), result
    # Edits work again, and the renderer renders after a cancel.
    old = heavy_scene.ambient
    heavy_scene.ambient = old
    f = renderer.render(heavy_scene, width=32, height=32)
    assert f.width == 32


def test_threads_render_one_scene_at_once_with_their_own_cameras(default_scene_path):
    scene = tessera.load(default_scene_path)
    other = tessera.Camera.look_at(eye=(3, 2, 6), target=(0, 1, 0), yfov=0.9)
    expected = {
        "scene": tessera.Renderer(1).render(scene, width=120, height=80).beauty,
        "other": tessera.Renderer(1).render(scene, width=120, height=80, camera=other).beauty,
        "default": tessera.Renderer(1).render(scene, width=120, height=80, camera="default").beauty,
    }
    assert not np.array_equal(expected["scene"], expected["other"])
    cams = {"scene": None, "other": other, "default": "default"}
    results, errors = {}, []

    def run(key, n):
        r = tessera.Renderer(1)
        try:
            for i in range(n):
                results[(key, i)] = r.render(scene, width=120, height=80, camera=cams[key]).beauty
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=run, args=(k, 4)) for k in cams]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for (key, i), image in results.items():
        assert np.array_equal(image, expected[key]), (key, i)
    assert scene.camera.name == "MainCamera"  # the scene's own camera is back in place
