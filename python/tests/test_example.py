"""python/example.py (the README's example) runs, stays within ten lines,
and writes a PNG whose pixels are the frame's normals."""
import os
import pathlib
import struct
import subprocess
import sys
import zlib

import numpy as np

import tessera
from conftest import SOURCE_DIR

EXAMPLE = SOURCE_DIR / "python" / "example.py"


def read_png_rgb8(path):
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert crc == zlib.crc32(kind + body), kind
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    w, h, depth, colour, _, _, _ = header
    assert (depth, colour) == (8, 2)
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + 3 * w)
    assert (raw[:, 0] == 0).all()  # filter "none" on every row
    return raw[:, 1:].reshape(h, w, 3)


def test_example_writes_the_normals(tmp_path):
    code = [line for line in EXAMPLE.read_text().splitlines() if line.strip()]
    assert len(code) <= 10, f"the example has {len(code)} lines"
    (tmp_path / "assets").symlink_to(SOURCE_DIR / "assets")
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.abspath(tessera.__file__)))
    p = subprocess.run([sys.executable, str(EXAMPLE)], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120, env=env)
    assert p.returncode == 0, p.stderr
    assert "wrote normals.png" in p.stdout
    png = read_png_rgb8(tmp_path / "normals.png")
    frame = tessera.Renderer(2).render(tessera.load(str(SOURCE_DIR / "assets/default/room.gltf")),
                                       width=640, height=360)
    expected = np.round((frame.aov("normal") * 0.5 + 0.5) * 255).astype(np.uint8)
    assert png.shape == (360, 640, 3)
    assert np.array_equal(png, expected)
    assert len(np.unique(png.reshape(-1, 3), axis=0)) > 100  # a picture, not a flat colour
