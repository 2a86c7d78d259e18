"""Tessera from Python: the default scene's depth, normals and beauty; the normals saved as a PNG with NumPy (and zlib)."""
import struct, zlib, numpy as np, tessera
frame = tessera.Renderer().render(tessera.load("assets/default/room.gltf"), width=640, height=360, aovs=("depth", "normal"))
depth, normal, beauty = frame.aov("depth"), frame.aov("normal"), frame.beauty  # H x W, H x W x 3, H x W x 4 float32
rgb = np.round((normal * 0.5 + 0.5) * 255).astype(np.uint8)  # unit normals [-1, 1] -> [0, 255]
rows = np.insert(rgb.reshape(len(rgb), -1), 0, 0, axis=1).tobytes()  # each row after filter byte 0
chunk = lambda kind, data: struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
header = struct.pack(">IIBBBBB", rgb.shape[1], rgb.shape[0], 8, 2, 0, 0, 0)  # width, height, 8-bit RGB
open("normals.png", "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
print(f"depth {depth[np.isfinite(depth)].min():.2f}..{depth[np.isfinite(depth)].max():.2f}, mean beauty {beauty[..., :3].mean():.3f}; wrote normals.png")
