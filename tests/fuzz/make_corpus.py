#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus: the bad-input table of the robustness
issue (tests/test_bad_input.cpp) as files, plus a few valid scenes.

    python3 tests/fuzz/make_corpus.py      # rewrites tests/fuzz/corpus/

corpus/gltf: .gltf JSON texts, corpus/glb: .glb files (whole, with a real
header), corpus/render: byte strings for fuzz_render."""
import base64
import json
import os
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus")


def scene(positions=None, normals=None, indices=None, uri=None, light=True, camera=True,
          mesh=True):
    positions = positions if positions is not None else [-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0]
    normals = normals if normals is not None else [0, 0, 1] * (len(positions) // 3)
    indices = indices if indices is not None else [0, 1, 2, 0, 2, 3]
    pos = struct.pack("<%df" % len(positions), *positions)
    nrm = struct.pack("<%df" % len(normals), *normals)
    idx = struct.pack("<%dH" % len(indices), *indices)
    bin_ = pos + nrm + idx
    bin_ += b"\0" * (-len(bin_) % 4)
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(bin_)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos)},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(nrm)},
            {"buffer": 0, "byteOffset": len(pos) + len(nrm), "byteLength": len(idx)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(positions) // 3, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5126, "count": len(normals) // 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": len(indices), "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
                                    "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                                "metallicFactor": 0},
                       "extras": {"phong": {"shininess": 16}}}],
        "nodes": [], "scenes": [{"nodes": []}], "scene": 0,
    }
    if uri is None:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + \
            base64.b64encode(bin_).decode()
    elif uri != "":
        doc["buffers"][0]["uri"] = uri

    def root(node):
        doc["scenes"][0]["nodes"].append(len(doc["nodes"]))
        doc["nodes"].append(node)
    if mesh:
        root({"mesh": 0, "rotation": [0, 0, 0, 1]})
    if camera:
        doc["cameras"] = [{"type": "perspective", "perspective": {
            "yfov": 0.8, "znear": 0.1, "zfar": 100, "aspectRatio": 1.5}}]
        root({"camera": 0, "translation": [0, 0, 3]})
    if light:
        doc["extensionsUsed"] = ["KHR_lights_punctual"]
        doc["extensions"] = {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1, 1, 1], "intensity": 20, "range": 50},
            {"type": "spot", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
            {"type": "directional", "intensity": 2}]}}
        for i in range(3):
            root({"translation": [0, 0, 2], "extensions": {"KHR_lights_punctual": {"light": i}}})
    return doc, bin_


def glb(doc, bin_):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0].pop("uri", None)
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    bin_ += b"\0" * (-len(bin_) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + \
        struct.pack("<II", len(bin_), 0x004E4942) + bin_
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def main():
    shutil.rmtree(OUT, ignore_errors=True)
    for sub in ("gltf", "glb", "render"):
        os.makedirs(os.path.join(OUT, sub))

    def put(sub, name, data):
        if isinstance(data, dict):
            data = json.dumps(data).replace("123456.5", "1e999").replace("654321.5", "NaN")
        if isinstance(data, str):
            data = data.encode()
        with open(os.path.join(OUT, sub, name), "wb") as f:
            f.write(data)

    valid, valid_bin = scene()
    put("gltf", "valid", valid)
    put("gltf", "valid_external_bin", scene(uri="a.bin", positions=[0, 0, 0, 1, 0, 0, 0, 1, 0],
                                            normals=[0, 0, 1] * 3, indices=[0, 1, 2])[0])
    put("gltf", "no_meshes", scene(mesh=False)[0])
    put("gltf", "no_lights", scene(light=False)[0])
    put("gltf", "no_camera", scene(camera=False)[0])
    put("gltf", "degenerate", scene(positions=[0, 0, 0, 0, 0, 0, 1, 1, 0, 2, 2, 0],
                                    indices=[0, 1, 2, 1, 2, 3])[0])
    put("gltf", "not_json", "this is { not json")
    put("gltf", "json_not_gltf", '{"hello":"world","list":[1,2,3]}')
    put("gltf", "empty_object", "{}")

    d = json.loads(json.dumps(valid)); d["buffers"][0]["byteLength"] = 4096
    put("gltf", "buffer_shorter_than_declared", d)
    d = json.loads(json.dumps(valid)); d["accessors"][0]["count"] = 1000
    put("gltf", "accessor_past_buffer", d)
    d = json.loads(json.dumps(valid)); d["bufferViews"][2]["byteLength"] = 100000
    put("gltf", "view_past_buffer", d)
    put("gltf", "index_past_vertex_count", scene(indices=[0, 1, 2, 0, 2, 40])[0])
    d = json.loads(json.dumps(valid)); d["nodes"][0]["children"] = [0]
    put("gltf", "node_own_ancestor", d)
    d = json.loads(json.dumps(valid)); d["nodes"] += [{"children": [6]}, {"children": [5]}]
    put("gltf", "node_cycle", d)
    nan = float("nan")
    put("gltf", "nan_position", scene(positions=[-1, -1, 0, 1, nan, 0, 1, 1, 0, -1, 1, 0])[0])
    put("gltf", "inf_normal", scene(normals=[0, 0, float("inf")] * 4)[0])
    for field, value, name in (("color", [1, 123456.5, 1], "inf_light_colour"),
                               ("color", [1, 654321.5, 1], "nan_light_colour"),
                               ("range", 123456.5, "inf_range"),
                               ("range", -2, "negative_range"),
                               ("range", 1e39, "range_past_float")):
        d = json.loads(json.dumps(valid))
        d["extensions"]["KHR_lights_punctual"]["lights"][0][field] = value
        put("gltf", name, d)
    for field, value in (("yfov", 123456.5), ("znear", 654321.5), ("zfar", 1e39),
                         ("aspectRatio", -1)):
        d = json.loads(json.dumps(valid)); d["cameras"][0]["perspective"][field] = value
        put("gltf", "camera_" + field, d)
    for version in ("1.0", "3.0", "two"):
        d = json.loads(json.dumps(valid)); d["asset"]["version"] = version
        put("gltf", "version_" + version, d)
    for name, uri in (("uri_dotdot", "../../etc/passwd"), ("uri_absolute", "/etc/passwd"),
                      ("uri_file_scheme", "file:///etc/passwd"),
                      ("uri_percent_dotdot", "%2e%2e/%2e%2e/etc/passwd")):
        put("gltf", name, scene(uri=uri)[0])
        d = json.loads(json.dumps(valid)); d["images"] = [{"uri": uri}]
        d["textures"] = [{"source": 0}]
        put("gltf", "image_" + name, d)
    d = json.loads(json.dumps(valid)); d["images"] = [{"uri": "a.png"}]
    d["textures"] = [{"source": 0, "sampler": 0}]; d["samplers"] = [{}]
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
    put("gltf", "textured", d)
    for name, ptr, value in (("ref_mesh", ("nodes", 0, "mesh"), 4),
                             ("ref_material", ("meshes", 0, "primitives", 0, "material"), 3),
                             ("ref_buffer", ("bufferViews", 1, "buffer"), 2),
                             ("ref_camera", ("nodes", 1, "camera"), 5)):
        d = json.loads(json.dumps(valid))
        t = d
        for k in ptr[:-1]:
            t = t[k]
        t[ptr[-1]] = value
        put("gltf", name, d)

    whole = glb(valid, valid_bin)
    put("glb", "valid", whole)
    put("glb", "truncated_header", whole[:12])
    put("glb", "truncated_body", whole[:len(whole) - 5])
    put("glb", "wrong_magic", b"gLTF" + whole[4:])
    put("glb", "length_too_long", whole[:8] + struct.pack("<I", len(whole) + 64) + whole[12:])
    put("glb", "length_too_short", whole[:8] + struct.pack("<I", 24) + whole[12:])
    put("glb", "bin_chunk_too_long",
        whole[:-len(valid_bin) - 8] + struct.pack("<I", len(valid_bin) + 64) +
        whole[-len(valid_bin) - 4:])
    img = json.loads(json.dumps(valid))
    img["images"] = [{"bufferView": 0, "mimeType": "image/png"}]
    put("glb", "image_in_buffer_view", glb(img, valid_bin))
    img["images"] = [{"bufferView": 2, "mimeType": "image/png"}]
    img["bufferViews"][2]["byteLength"] = 100000
    put("glb", "image_view_past_buffer", glb(img, valid_bin))
    # The wrapped form (JSON, NUL, BIN) that fuzz_load_glb also accepts.
    text = json.dumps(dict(valid, buffers=[{"byteLength": len(valid_bin)}])).encode()
    put("glb", "wrapped_valid", text + b"\0" + valid_bin)

    # fuzz_render decodes bytes with FuzzedDataProvider: any bytes are a scene.
    put("render", "zeros", bytes(256))
    put("render", "ones", b"\xff" * 256)
    put("render", "ramp", bytes(range(256)) * 2)
    put("render", "text", b"a tile-based deferred rasterizer " * 8)


if __name__ == "__main__":
    main()
