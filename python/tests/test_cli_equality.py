"""The module's arrays are, bit for bit, what `tessera render` writes.

The CLI's EXR is read back with OpenEXR itself (_tessera_test_exr, a test-only
binding of the OpenEXR library, not of Tessera), channel by channel, and
compared with frame.channel(...), frame.beauty, frame.aov(...) and
frame.gbuffer. Then tessera.write_exr must write the CLI's file byte for byte."""
import json

import numpy as np
import pytest

import _tessera_test_exr as exr
import tessera
from conftest import assert_bit_equal, run_cli

W, H = 160, 90
ALL_AOVS = ("depth", "normal", "position", "albedo", "lightcount")

CASES = {
    "phong-tiles": dict(cli=[], py={}),
    "blinn-clusters": dict(cli=["--specular", "blinn", "--culling", "clusters"],
                           py=dict(specular="blinn", culling="clusters")),
    "none-gl-ambient": dict(cli=["--culling", "none", "--ambient", "gl", "--tile", "16"],
                            py=dict(culling="none", ambient="gl", tile_size=16)),
}


def cli_render(cli, scene, out, extra, variants="phong"):
    run_cli(cli, "render", scene, "-o", out, "--width", W, "--height", H, "--quiet", "--threads", 2,
            "--shading", variants, "--aov", "z,normal,position,albedo,lightcount", *extra)


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_channel_equals_the_cli_exr(cli, default_scene_path, tmp_path, case):
    out = tmp_path / "cli.exr"
    cli_render(cli, default_scene_path, out, CASES[case]["cli"])
    channels = exr.read(str(out))
    scene = tessera.load(default_scene_path)
    frame = tessera.Renderer(2).render(scene, width=W, height=H, aovs=ALL_AOVS, **CASES[case]["py"])
    assert sorted(channels) == sorted(frame.channels)
    for name, plane in channels.items():
        assert_bit_equal(frame.channel(name), plane, name)
    # The interleaved arrays hold the same bits.
    rgba = np.stack([channels[c] for c in "RGBA"], axis=-1)
    assert_bit_equal(frame.beauty, rgba, "beauty")
    assert_bit_equal(frame.variant("phong"), rgba, "variant('phong')")
    assert_bit_equal(frame.aov("depth"), channels["Z"], "aov depth")
    assert_bit_equal(frame.aov("lightcount"), channels["lightcount.Y"], "aov lightcount")
    for aov, names in (("normal", ("N.X", "N.Y", "N.Z")), ("position", ("P.X", "P.Y", "P.Z")),
                       ("albedo", ("albedo.R", "albedo.G", "albedo.B"))):
        assert_bit_equal(frame.aov(aov), np.stack([channels[n] for n in names], axis=-1), aov)
    g = frame.gbuffer
    assert_bit_equal(g["view_depth"], channels["Z"], "gbuffer view_depth")
    assert_bit_equal(g["normal.y"], channels["N.Y"], "gbuffer normal.y")
    assert_bit_equal(g["kd.g"], channels["albedo.G"], "gbuffer kd.g")
    # Not a degenerate picture: geometry and light.
    assert np.count_nonzero(channels["A"]) > W * H // 2
    assert float(channels["R"].max()) > 0.05


def test_several_variants_equal_the_cli_files(cli, default_scene_path, tmp_path):
    out = tmp_path / "cli.exr"
    cli_render(cli, default_scene_path, out, [], variants="phong,gouraud,flat,toon")
    scene = tessera.load(default_scene_path)
    frame = tessera.Renderer(2).render(scene, width=W, height=H, aovs=ALL_AOVS,
                                       variants=("phong", "gouraud", "flat", "toon"))
    assert frame.variants == ("phong", "gouraud", "flat", "toon")
    images = {}
    for v in frame.variants:
        channels = exr.read(str(tmp_path / f"cli.{v}.exr"))
        rgba = np.stack([channels[c] for c in "RGBA"], axis=-1)
        assert_bit_equal(frame.variant(v), rgba, v)
        for c in "RGBA":
            assert_bit_equal(frame.channel(c, variant=v), channels[c], f"{v} {c}")
        images[v] = rgba
    # The variants really differ (a variant() that returned the beauty would fail above).
    assert not np.array_equal(images["phong"], images["toon"])
    assert "gouraud.r" in frame.gbuffer


def test_write_exr_writes_the_cli_file_byte_for_byte(cli, default_scene_path, tmp_path):
    cli_out = tmp_path / "cli.exr"
    cli_render(cli, default_scene_path, cli_out, [])
    scene = tessera.load(default_scene_path)
    frame = tessera.Renderer(2).render(scene, width=W, height=H, aovs=ALL_AOVS)
    py_out = tmp_path / "py.exr"
    tessera.write_exr(str(py_out), frame)
    assert exr.compression(str(py_out)) == 0  # none, as the CLI's (the default)
    assert py_out.read_bytes() == cli_out.read_bytes()
    # Only the beauty when asked for no AOV.
    tessera.write_exr(str(py_out), frame, aovs=())
    assert sorted(exr.read(str(py_out))) == ["A", "B", "G", "R"]


def test_stats_are_the_cli_stats(cli, default_scene_path, tmp_path):
    stats_path = tmp_path / "stats.json"
    run_cli(cli, "render", default_scene_path, "-o", tmp_path / "o.exr", "--width", W, "--height", H,
            "--quiet", "--threads", 2, "--stats", stats_path)
    cli_stats = json.loads(stats_path.read_text())
    scene = tessera.load(default_scene_path)
    frame = tessera.Renderer(2).render(scene, width=W, height=H)
    stats = frame.stats
    assert isinstance(stats, dict)
    # The same document less what only the CLI does (writing files, the display
    # settings of its PNG).
    cli_keys = set(cli_stats) - {"display"}
    assert set(stats) == cli_keys
    for key in ("scene", "width", "height", "threads", "tile_size", "triangles_in", "triangles_drawn",
                "triangles_culled", "lights", "lighting_kernel", "light_pixel_evaluations",
                "lights_per_pixel"):
        assert stats[key] == cli_stats[key], key
    assert set(stats["timings_ms"]) == set(cli_stats["timings_ms"])
    assert stats["timings_ms"]["gbuffer"] > 0 and stats["timings_ms"]["load"] > 0
    assert stats is frame.stats  # parsed once
