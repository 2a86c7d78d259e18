#!/usr/bin/env python3
"""Generate Tessera's default scene: assets/default/room.gltf + room.bin.

The scene is a 10 x 6 x 10 room (x in [-5, 5], y in [0, 6], z in [-5, 5],
Y up) open toward +Z, where the camera stands, looking in slightly from above.
Floor, ceiling, back wall and the two side walls are subdivided quads (so
Gouraud shading looks reasonable too) whose normals face into the room;
they are single-sided.

Inside the room:
  * a large glossy red plastic sphere, a gold sphere (coloured specular),
    a small blue rubber ball (low shininess);
  * a pedestal group (parent node rotated about Y, with a plaster box and a
    white ceramic sphere with a tight highlight as children);
  * two blue rubber crates, the same mesh instanced by two nodes, stacked
    and rotated differently about Y;
  * a gold cube balanced on one corner (rotation quaternion that turns its
    body diagonal vertical);
  * two hanging lamps: a point light node with children for an emissive
    bulb sphere and a thin brass cord (the cord mesh is instanced twice),
    one warm and one cool.

Lights (KHR_lights_punctual, Phong parameters in extras.phong): the two lamp
point lights (with range), a spot light from the ceiling aimed at the middle
of the floor, and a cool directional "sky" light coming in through the open
side. The scene ambient is small ([0.04, 0.04, 0.05]).

All spheres share one 64 x 32 UV-sphere geometry (unit radius, normals
(p - c) / r); each sphere mesh references the same accessors with its own
material and the nodes scale it uniformly.

The animated version, assets/default/room_animated.gltf + room_animated.bin
(issue 14), is the same room (it reads room.bin for the geometry) with one
2 s animation "Shot" keyed at 24 fps:
  * the camera orbits the room's centre from -15 to +15 degrees, rising a
    little (translation and rotation, LINEAR, a key per frame);
  * the warm lamp swings on its cord like a pendulum about its ceiling point
    (its light, bulb and cord move with it; LINEAR, a key per frame);
  * the blue rubber ball bounces twice (translation, CUBICSPLINE with the
    parabola's velocities as tangents);
  * the gold corner cube turns once about Y (rotation, LINEAR, keys every
    90 degrees).
room.gltf and room.bin are written exactly as before.

Deterministic: running it twice writes identical bytes. Run from anywhere:
    python3 assets/make_default_scene.py
Outputs go to default/ next to this script. Python 3 standard library only.
"""

import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT_DIR = os.path.join(HERE, "default")
GLTF_NAME = "room.gltf"
BIN_NAME = "room.bin"
ANIMATED_GLTF_NAME = "room_animated.gltf"
ANIMATED_BIN_NAME = "room_animated.bin"
FPS = 24
DURATION = 2.0  # seconds: frames 0..48

FLOAT = 5126
UNSIGNED_SHORT = 5123
UNSIGNED_INT = 5125
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963


# --------------------------------------------------------------------------
# Small vector / quaternion helpers
# --------------------------------------------------------------------------

def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def scale(a, s):
    return [a[0] * s, a[1] * s, a[2] * s]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    n = math.sqrt(dot(a, a))
    return [a[0] / n, a[1] / n, a[2] / n]


def quat_axis_angle(axis, degrees):
    """Unit quaternion [x, y, z, w] for a rotation about axis."""
    ax = normalize(axis)
    h = math.radians(degrees) * 0.5
    s = math.sin(h)
    return [ax[0] * s, ax[1] * s, ax[2] * s, math.cos(h)]


def quat_mul(a, b):
    """Hamilton product a * b (apply b first, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def quat_from_basis(x, y, z):
    """Quaternion of the rotation whose matrix has columns x, y, z."""
    m00, m10, m20 = x
    m01, m11, m21 = y
    m02, m12, m22 = z
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    if q[3] < 0.0:
        q = [-c for c in q]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def quat_look_along(direction, up=(0.0, 1.0, 0.0)):
    """Rotation that turns local -Z to `direction` (local +Y toward `up`)."""
    f = normalize(direction)
    if abs(dot(f, normalize(list(up)))) > 0.999:
        up = (0.0, 0.0, -1.0)
    r = normalize(cross(f, list(up)))
    u = cross(r, f)
    return quat_from_basis(r, u, scale(f, -1.0))


def quat_rotate(q, v):
    qv = [q[0], q[1], q[2]]
    t = scale(cross(qv, v), 2.0)
    return add(add(v, scale(t, q[3])), cross(qv, t))


def r6(values):
    """Round for JSON so the text is tidy (the binary keeps float32)."""
    out = []
    for v in values:
        v = round(float(v), 6)
        out.append(0.0 if v == 0.0 else v)  # no "-0.0"
    return out


# --------------------------------------------------------------------------
# Geometry (positions, normals, triangle indices)
# --------------------------------------------------------------------------

class Geometry:
    def __init__(self, name):
        self.name = name
        self.positions = []
        self.normals = []
        self.indices = []

    def add_grid(self, origin, u, v, nu, nv):
        """Quad grid origin + s*u + t*v, s,t in [0,1]; front face is u x v."""
        n = normalize(cross(u, v))
        base = len(self.positions)
        for j in range(nv + 1):
            for i in range(nu + 1):
                p = add(origin, add(scale(u, i / nu), scale(v, j / nv)))
                self.positions.append(p)
                self.normals.append(n)
        row = nu + 1
        for j in range(nv):
            for i in range(nu):
                a = base + j * row + i
                b = a + 1
                c = a + row + 1
                d = a + row
                self.indices += [a, b, c, a, c, d]

    def triangle_count(self):
        return len(self.indices) // 3


def make_uv_sphere(segments, rings):
    """Unit sphere at the origin; normals equal positions."""
    g = Geometry("UnitSphere")
    for j in range(rings + 1):
        theta = math.pi * j / rings
        st, ct = math.sin(theta), math.cos(theta)
        for i in range(segments + 1):
            phi = 2.0 * math.pi * i / segments
            p = [st * math.sin(phi), ct, st * math.cos(phi)]
            if j == 0:
                p = [0.0, 1.0, 0.0]
            elif j == rings:
                p = [0.0, -1.0, 0.0]
            elif i == segments:
                p = list(g.positions[j * (segments + 1)])  # exact seam
            g.positions.append(p)
            g.normals.append(p)
    row = segments + 1
    for j in range(rings):
        for i in range(segments):
            a = j * row + i          # (i, j)
            b = a + row              # (i, j+1)
            c = b + 1                # (i+1, j+1)
            d = a + 1                # (i+1, j)
            if j != rings - 1:
                g.indices += [a, b, c]   # d(theta) x d(phi): outward
            if j != 0:
                g.indices += [a, c, d]
    return g


def make_box(name, sx, sy, sz):
    """Axis-aligned box centred at the origin, 24 vertices, flat normals."""
    g = Geometry(name)
    hx, hy, hz = sx * 0.5, sy * 0.5, sz * 0.5
    X, Y, Z = [sx, 0.0, 0.0], [0.0, sy, 0.0], [0.0, 0.0, sz]
    nX, nY, nZ = scale(X, -1.0), scale(Y, -1.0), scale(Z, -1.0)
    g.add_grid([hx, -hy, hz], nZ, Y, 1, 1)     # +X: (-Z) x Y = +X
    g.add_grid([-hx, -hy, -hz], Z, Y, 1, 1)    # -X: Z x Y = -X
    g.add_grid([-hx, hy, hz], X, nZ, 1, 1)     # +Y: X x (-Z) = +Y
    g.add_grid([-hx, -hy, -hz], X, Z, 1, 1)    # -Y: X x Z = -Y
    g.add_grid([-hx, -hy, hz], X, Y, 1, 1)     # +Z: X x Y = +Z
    g.add_grid([hx, -hy, -hz], nX, Y, 1, 1)    # -Z: (-X) x Y = -Z
    return g


ROOM_W, ROOM_H, ROOM_D = 10.0, 6.0, 10.0


def make_room():
    """Floor (first) and walls + ceiling (second), normals into the room."""
    hw, hd = ROOM_W * 0.5, ROOM_D * 0.5
    floor = Geometry("RoomFloor")
    # +Y: X x (-Z)
    floor.add_grid([-hw, 0.0, hd], [ROOM_W, 0, 0], [0, 0, -ROOM_D], 20, 20)
    walls = Geometry("RoomWalls")
    # back wall z = -hd, normal +Z: X x Y
    walls.add_grid([-hw, 0.0, -hd], [ROOM_W, 0, 0], [0, ROOM_H, 0], 20, 12)
    # left wall x = -hw, normal +X: (-Z) x Y
    walls.add_grid([-hw, 0.0, hd], [0, 0, -ROOM_D], [0, ROOM_H, 0], 20, 12)
    # right wall x = +hw, normal -X: Z x Y
    walls.add_grid([hw, 0.0, -hd], [0, 0, ROOM_D], [0, ROOM_H, 0], 20, 12)
    # ceiling y = H, normal -Y: X x Z
    walls.add_grid([-hw, ROOM_H, -hd], [ROOM_W, 0, 0], [0, 0, ROOM_D], 20, 20)
    return floor, walls


# --------------------------------------------------------------------------
# Buffer writer
# --------------------------------------------------------------------------

class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.buffer_views = []
        self.accessors = []

    def _view(self, data, target):
        while len(self.bin) % 4:
            self.bin.append(0)
        offset = len(self.bin)
        self.bin += data
        self.buffer_views.append({
            "buffer": 0,
            "byteOffset": offset,
            "byteLength": len(data),
            "target": target,
        })
        return len(self.buffer_views) - 1

    def vec3(self, values, name, with_bounds):
        data = bytearray()
        f32 = []
        for v in values:
            packed = struct.pack("<3f", *v)
            data += packed
            f32.append(struct.unpack("<3f", packed))
        view = self._view(bytes(data), ARRAY_BUFFER)
        acc = {
            "bufferView": view,
            "byteOffset": 0,
            "componentType": FLOAT,
            "count": len(values),
            "type": "VEC3",
            "name": name,
        }
        if with_bounds:
            acc["min"] = [min(p[k] for p in f32) for k in range(3)]
            acc["max"] = [max(p[k] for p in f32) for k in range(3)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def indices(self, values, vertex_count, name):
        if vertex_count <= 65535 and len(values) < 256:
            ctype, fmt = UNSIGNED_SHORT, "<%dH"
        else:
            ctype, fmt = UNSIGNED_INT, "<%dI"
        data = struct.pack(fmt % len(values), *values)
        view = self._view(data, ELEMENT_ARRAY_BUFFER)
        self.accessors.append({
            "bufferView": view,
            "byteOffset": 0,
            "componentType": ctype,
            "count": len(values),
            "type": "SCALAR",
            "name": name,
        })
        return len(self.accessors) - 1

    def geometry(self, g):
        """Returns the attributes + indices dict part of a primitive."""
        pos = self.vec3(g.positions, g.name + "_POSITION", True)
        nrm = self.vec3(g.normals, g.name + "_NORMAL", False)
        idx = self.indices(g.indices, len(g.positions), g.name + "_indices")
        return {"attributes": {"POSITION": pos, "NORMAL": nrm},
                "indices": idx, "mode": 4}


# --------------------------------------------------------------------------
# Materials
# --------------------------------------------------------------------------

def material(name, diffuse, specular, shininess, emission=(0.0, 0.0, 0.0),
             ambient=None, base=None, metallic=0.0, roughness=0.5):
    phong = {
        "ambient": r6(ambient if ambient is not None else diffuse),
        "diffuse": r6(diffuse),
        "specular": r6(specular),
        "shininess": float(shininess),
        "emission": r6(emission),
    }
    m = {
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": r6(list(base if base is not None else diffuse)
                                  + [1.0]),
            "metallicFactor": float(metallic),
            "roughnessFactor": float(roughness),
        },
        "doubleSided": False,
        "extras": {"phong": phong},
    }
    if any(e > 0.0 for e in emission):
        # glTF emissiveFactor is limited to [0, 1]: give the normalized
        # colour plus KHR_materials_emissive_strength for other viewers.
        peak = max(emission)
        m["emissiveFactor"] = r6([e / peak for e in emission])
        m["extensions"] = {
            "KHR_materials_emissive_strength": {"emissiveStrength": peak}}
    return m


MATERIALS = [
    material("Plaster", [0.56, 0.54, 0.50], [0.04, 0.04, 0.04], 6.0,
             roughness=0.95),
    material("FloorTile", [0.42, 0.38, 0.34], [0.30, 0.30, 0.30], 48.0,
             roughness=0.35),
    material("RedPlastic", [0.62, 0.05, 0.04], [0.60, 0.60, 0.60], 64.0,
             roughness=0.3),
    material("Gold", [0.36, 0.25, 0.08], [0.95, 0.76, 0.36], 80.0,
             base=[1.0, 0.77, 0.34], metallic=1.0, roughness=0.25),
    material("BlueRubber", [0.08, 0.20, 0.55], [0.10, 0.10, 0.12], 5.0,
             roughness=0.85),
    material("WhiteCeramic", [0.78, 0.78, 0.75], [0.80, 0.80, 0.80], 320.0,
             roughness=0.15),
    material("LampWarm", [0.10, 0.09, 0.08], [0.0, 0.0, 0.0], 1.0,
             emission=[3.0, 2.4, 1.6], base=[1.0, 0.9, 0.8], roughness=1.0),
    material("LampCool", [0.08, 0.09, 0.10], [0.0, 0.0, 0.0], 1.0,
             emission=[1.8, 2.3, 3.0], base=[0.8, 0.9, 1.0], roughness=1.0),
]
MAT = {m["name"]: i for i, m in enumerate(MATERIALS)}


# --------------------------------------------------------------------------
# Lights
# --------------------------------------------------------------------------

def light(name, ltype, color, intensity, attenuation=None, rng=None,
          spot=None, ambient=(0.0, 0.0, 0.0)):
    ld = r6([c * intensity for c in color])
    phong = {"ambient": r6(ambient), "diffuse": ld, "specular": ld}
    if attenuation is not None:
        phong["attenuation"] = r6(attenuation)
    out = {"name": name, "type": ltype, "color": r6(color),
           "intensity": float(intensity)}
    if rng is not None:
        out["range"] = float(rng)
    if spot is not None:
        inner, outer, exponent = spot
        out["spot"] = {"innerConeAngle": round(inner, 6),
                       "outerConeAngle": round(outer, 6)}
        phong["spotExponent"] = float(exponent)
    out["extras"] = {"phong": phong}
    return out


LAMP_HEIGHT = 3.8
WARM_POS = [-2.3, LAMP_HEIGHT, -0.2]
COOL_POS = [2.3, LAMP_HEIGHT, 0.4]
SPOT_POS = [0.6, 5.85, 2.6]
SPOT_TARGET = [-0.2, 0.0, -0.6]
SUN_DIR = [0.35, -0.62, -0.70]        # direction the light travels

LIGHTS = [
    light("WarmLamp", "point", [1.0, 0.80, 0.58], 1.5,
          attenuation=[1.0, 0.09, 0.032], rng=14.0),
    light("CoolLamp", "point", [0.62, 0.76, 1.0], 1.2,
          attenuation=[1.0, 0.09, 0.032], rng=14.0),
    light("CeilingSpot", "spot", [1.0, 0.96, 0.90], 2.4,
          attenuation=[1.0, 0.045, 0.0075], rng=18.0,
          spot=(math.radians(16.0), math.radians(27.0), 2.0)),
    light("SkyFill", "directional", [0.72, 0.80, 1.0], 0.22),
]


# --------------------------------------------------------------------------
# Scene assembly
# --------------------------------------------------------------------------

def build():
    b = Builder()
    sphere = make_uv_sphere(64, 32)
    floor, walls = make_room()
    crate = make_box("Crate", 1.0, 1.0, 1.0)
    pedestal = make_box("PedestalBox", 0.9, 1.3, 0.9)
    corner_cube = make_box("CornerCube", 0.9, 0.9, 0.9)
    cord = make_box("LampCord", 0.025, ROOM_H - LAMP_HEIGHT, 0.025)

    sphere_prim = b.geometry(sphere)
    floor_prim = b.geometry(floor)
    walls_prim = b.geometry(walls)
    crate_prim = b.geometry(crate)
    pedestal_prim = b.geometry(pedestal)
    corner_prim = b.geometry(corner_cube)
    cord_prim = b.geometry(cord)

    meshes = []
    mesh_tris = []

    def mesh(name, parts):
        prims = []
        tris = 0
        for prim, geom, mat in parts:
            p = dict(prim)
            p["attributes"] = dict(prim["attributes"])
            p["material"] = MAT[mat]
            prims.append(p)
            tris += geom.triangle_count()
        meshes.append({"name": name, "primitives": prims})
        mesh_tris.append(tris)
        return len(meshes) - 1

    m_room = mesh("Room", [(floor_prim, floor, "FloorTile"),
                           (walls_prim, walls, "Plaster")])
    m_red = mesh("RedSphere", [(sphere_prim, sphere, "RedPlastic")])
    m_gold = mesh("GoldSphere", [(sphere_prim, sphere, "Gold")])
    m_ceramic = mesh("CeramicSphere", [(sphere_prim, sphere, "WhiteCeramic")])
    m_ball = mesh("RubberBall", [(sphere_prim, sphere, "BlueRubber")])
    m_bulb_w = mesh("BulbWarm", [(sphere_prim, sphere, "LampWarm")])
    m_bulb_c = mesh("BulbCool", [(sphere_prim, sphere, "LampCool")])
    m_crate = mesh("Crate", [(crate_prim, crate, "BlueRubber")])
    m_pedestal = mesh("Pedestal", [(pedestal_prim, pedestal, "Plaster")])
    m_corner = mesh("CornerCube", [(corner_prim, corner_cube, "Gold")])
    m_cord = mesh("LampCord", [(cord_prim, cord, "Gold")])

    nodes = []

    def node(name, **kw):
        n = {"name": name}
        for key in ("mesh", "camera", "children"):
            if key in kw:
                n[key] = kw[key]
        for key in ("translation", "rotation", "scale"):
            if key in kw:
                n[key] = r6(kw[key])
        if "light" in kw:
            n["extensions"] = {"KHR_lights_punctual": {"light": kw["light"]}}
        nodes.append(n)
        return len(nodes) - 1

    # Camera: outside the open side, slightly above, looking at the centre.
    cam_pos = [0.0, 2.8, 7.4]
    cam_target = [0.0, 1.1, -1.0]
    cam_rot = quat_look_along(sub(cam_target, cam_pos))
    n_cam = node("MainCamera", camera=0, translation=cam_pos,
                 rotation=cam_rot)

    n_room = node("Room", mesh=m_room)
    n_red = node("RedSphere", mesh=m_red, translation=[-1.4, 1.1, -1.4],
                 scale=[1.1, 1.1, 1.1])
    n_gold = node("GoldSphere", mesh=m_gold, translation=[1.35, 0.85, 0.5],
                  scale=[0.85, 0.85, 0.85])
    n_ball = node("RubberBall", mesh=m_ball, translation=[-0.3, 0.45, 1.6],
                  scale=[0.45, 0.45, 0.45])

    # Pedestal hierarchy: the parent carries the placement and rotation.
    n_ped_box = node("PedestalBox", mesh=m_pedestal,
                     translation=[0.0, 0.65, 0.0])
    n_ped_ball = node("CeramicSphere", mesh=m_ceramic,
                      translation=[0.0, 1.3 + 0.5, 0.0],
                      scale=[0.5, 0.5, 0.5])
    n_pedestal = node("PedestalGroup", children=[n_ped_box, n_ped_ball],
                      translation=[2.9, 0.0, -2.0],
                      rotation=quat_axis_angle([0, 1, 0], 30.0))

    # One crate mesh, two nodes.
    n_crate_a = node("CrateBottom", mesh=m_crate,
                     translation=[-3.0, 0.5, 0.4],
                     rotation=quat_axis_angle([0, 1, 0], 22.0))
    n_crate_b = node("CrateTop", mesh=m_crate,
                     translation=[-2.95, 1.5, 0.35],
                     rotation=quat_axis_angle([0, 1, 0], -14.0))

    # Cube balanced on a corner: turn the body diagonal (1,1,1) onto +Y,
    # then spin about Y.
    diag = normalize([1.0, 1.0, 1.0])
    axis = cross(diag, [0.0, 1.0, 0.0])
    angle = math.degrees(math.acos(dot(diag, [0.0, 1.0, 0.0])))
    q_corner = quat_mul(quat_axis_angle([0, 1, 0], 15.0),
                        quat_axis_angle(axis, angle))
    corner_h = 0.9 * math.sqrt(3.0) * 0.5
    n_corner = node("CornerCube", mesh=m_corner,
                    translation=[0.4, corner_h, -2.8], rotation=q_corner)

    # Hanging lamps: light on the parent, bulb and cord as children.
    cord_len = ROOM_H - LAMP_HEIGHT
    lamp_nodes = []
    for lname, pos, bulb_mesh, li in (("WarmLamp", WARM_POS, m_bulb_w, 0),
                                      ("CoolLamp", COOL_POS, m_bulb_c, 1)):
        n_bulb = node(lname + "Bulb", mesh=bulb_mesh,
                      scale=[0.13, 0.13, 0.13])
        n_cord = node(lname + "Cord", mesh=m_cord,
                      translation=[0.0, cord_len * 0.5, 0.0])
        lamp_nodes.append(node(lname, light=li, translation=pos,
                               children=[n_bulb, n_cord]))

    n_spot = node("CeilingSpot", light=2, translation=SPOT_POS,
                  rotation=quat_look_along(sub(SPOT_TARGET, SPOT_POS)))
    n_sun = node("SkyFill", light=3, translation=[0.0, 8.0, 9.0],
                 rotation=quat_look_along(SUN_DIR))

    roots = [n_cam, n_room, n_red, n_gold, n_ball, n_pedestal, n_crate_a,
             n_crate_b, n_corner] + lamp_nodes + [n_spot, n_sun]

    gltf = {
        "asset": {"version": "2.0",
                  "generator": "Tessera assets/make_default_scene.py"},
        "extensionsUsed": ["KHR_lights_punctual",
                           "KHR_materials_emissive_strength"],
        "extensions": {"KHR_lights_punctual": {"lights": LIGHTS}},
        "scene": 0,
        "scenes": [{
            "name": "DefaultRoom",
            "nodes": roots,
            "extras": {"phong": {"ambient": [0.04, 0.04, 0.05]}},
        }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": MATERIALS,
        "cameras": [{
            "name": "MainCamera",
            "type": "perspective",
            "perspective": {
                "yfov": round(math.radians(50.0), 6),
                "aspectRatio": round(16.0 / 9.0, 6),
                "znear": 0.1,
                "zfar": 100.0,
            },
        }],
        "buffers": [{"uri": BIN_NAME, "byteLength": 0}],
        "bufferViews": b.buffer_views,
        "accessors": b.accessors,
    }
    while len(b.bin) % 4:
        b.bin.append(0)
    gltf["buffers"][0]["byteLength"] = len(b.bin)

    # Triangles drawn, counting instances (walk the hierarchy).
    drawn = 0
    stack = list(roots)
    while stack:
        n = nodes[stack.pop()]
        if "mesh" in n:
            drawn += mesh_tris[n["mesh"]]
        stack.extend(n.get("children", []))

    # Sanity: the spot and sky lights point where intended.
    for ni, target_dir in ((n_spot, sub(SPOT_TARGET, SPOT_POS)),
                           (n_sun, SUN_DIR)):
        fwd = quat_rotate(nodes[ni]["rotation"], [0.0, 0.0, -1.0])
        assert dot(fwd, normalize(target_dir)) > 0.99999

    return gltf, bytes(b.bin), drawn, mesh_tris


# --------------------------------------------------------------------------
# The animated version
# --------------------------------------------------------------------------

def build_animated(gltf):
    """room_animated.gltf: gltf (not changed) plus buffer 1 and "Shot"."""
    anim = json.loads(json.dumps(gltf))  # a deep copy
    anim["buffers"][0]["byteLength"] = gltf["buffers"][0]["byteLength"]
    data = bytearray()
    views = anim["bufferViews"]
    accessors = anim["accessors"]

    def accessor(values, width, type_name, name, bounds=False):
        while len(data) % 4:
            data.append(0)
        offset = len(data)
        flat = [float(c) for v in values for c in (v if width > 1 else [v])]
        data.extend(struct.pack("<%df" % len(flat), *flat))
        views.append({"buffer": 1, "byteOffset": offset,
                      "byteLength": len(flat) * 4})
        acc = {"bufferView": len(views) - 1, "componentType": FLOAT,
               "count": len(flat) // width, "type": type_name, "name": name}
        if bounds:  # glTF requires min/max on sampler inputs
            f32 = struct.unpack("<%df" % len(flat), struct.pack("<%df" % len(flat), *flat))
            acc["min"] = [min(f32)]
            acc["max"] = [max(f32)]
        accessors.append(acc)
        return len(accessors) - 1

    def node_index(name):
        return [n["name"] for n in anim["nodes"]].index(name)

    def continuous(quats):
        """Each quaternion on the same hemisphere as the one before."""
        out = [quats[0]]
        for q in quats[1:]:
            out.append([-c for c in q] if dot4(q, out[-1]) < 0.0 else q)
        return out

    frames = int(round(DURATION * FPS))
    times = [f / FPS for f in range(frames + 1)]
    t_frames = accessor(times, 1, "SCALAR", "ShotFrameTimes", bounds=True)
    samplers = []
    channels = []

    def channel(node, path, input_acc, output_acc, interpolation="LINEAR"):
        samplers.append({"input": input_acc, "output": output_acc,
                         "interpolation": interpolation})
        channels.append({"sampler": len(samplers) - 1,
                         "target": {"node": node, "path": path}})

    # Camera: orbit about the room's centre, from -15 to +15 degrees, eased,
    # rising 0.4 m and back; always looking at the centre.
    target = [0.0, 1.1, -1.0]
    offset = [0.0, 2.8 - 1.1, 7.4 + 1.0]  # the still camera's, from target
    radius = math.hypot(offset[0], offset[2])
    cam_t, cam_r = [], []
    for t in times:
        u = t / DURATION
        ease = u * u * (3.0 - 2.0 * u)
        a = math.radians(-15.0 + 30.0 * ease)
        pos = [target[0] + radius * math.sin(a),
               target[1] + offset[1] + 0.4 * math.sin(math.pi * u),
               target[2] + radius * math.cos(a)]
        cam_t.append(pos)
        cam_r.append(quat_look_along(sub(target, pos)))
    n_cam = node_index("MainCamera")
    channel(n_cam, "translation", t_frames,
            accessor(cam_t, 3, "VEC3", "CameraTranslation"))
    channel(n_cam, "rotation", t_frames,
            accessor(continuous(cam_r), 4, "VEC4", "CameraRotation"))

    # Warm lamp: a pendulum about its ceiling point, 18 degrees either way
    # about z, one period per shot.
    cord_len = ROOM_H - LAMP_HEIGHT
    pivot = [WARM_POS[0], ROOM_H, WARM_POS[2]]
    lamp_t, lamp_r = [], []
    for t in times:
        theta = math.radians(18.0) * math.sin(2.0 * math.pi * t / DURATION)
        lamp_t.append([pivot[0] + cord_len * math.sin(theta),
                       pivot[1] - cord_len * math.cos(theta), pivot[2]])
        lamp_r.append(quat_axis_angle([0, 0, 1], math.degrees(theta)))
    n_lamp = node_index("WarmLamp")
    channel(n_lamp, "translation", t_frames,
            accessor(lamp_t, 3, "VEC3", "LampTranslation"))
    channel(n_lamp, "rotation", t_frames,
            accessor(continuous(lamp_r), 4, "VEC4", "LampRotation"))

    # Rubber ball: two bounces; the parabola's velocity at each key as the
    # tangents (in-tangent, value, out-tangent per key).
    n_ball = node_index("RubberBall")
    rest = anim["nodes"][n_ball]["translation"]
    low, high = rest[1], rest[1] + 0.95
    half = DURATION / 4.0
    speed = 2.0 * (high - low) / half  # at the floor, for a fall of half s
    bounce_times = [k * half for k in range(5)]
    keys = []
    for k in range(5):
        top = k % 2 == 0
        y = high if top else low
        v_in = 0.0 if top else -speed
        v_out = 0.0 if top else speed
        keys += [[0.0, v_in, 0.0], [rest[0], y, rest[2]], [0.0, v_out, 0.0]]
    channel(n_ball, "translation",
            accessor(bounce_times, 1, "SCALAR", "BounceTimes", bounds=True),
            accessor(keys, 3, "VEC3", "BallTranslation"), "CUBICSPLINE")

    # Corner cube: one turn about Y, keys every 90 degrees, after its tilt.
    n_cube = node_index("CornerCube")
    tilt = anim["nodes"][n_cube]["rotation"]
    spin = [quat_mul(quat_axis_angle([0, 1, 0], 90.0 * k), tilt) for k in range(5)]
    channel(n_cube, "rotation",
            accessor([k * DURATION / 4.0 for k in range(5)], 1, "SCALAR",
                     "SpinTimes", bounds=True),
            accessor(continuous(spin), 4, "VEC4", "CubeRotation"))

    while len(data) % 4:
        data.append(0)
    anim["buffers"].append({"uri": ANIMATED_BIN_NAME, "byteLength": len(data)})
    anim["animations"] = [{"name": "Shot", "samplers": samplers,
                           "channels": channels}]
    anim["scenes"][0]["name"] = "DefaultRoomAnimated"
    return anim, bytes(data)


def dot4(a, b):
    return sum(x * y for x, y in zip(a, b))


def to_json(value, indent=0):
    """json.dumps(indent=2), except that lists of numbers stay on one line."""
    pad = "  " * (indent + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = ["%s%s: %s" % (pad, json.dumps(k), to_json(v, indent + 1))
                 for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(value, list):
        if all(isinstance(v, (int, float)) for v in value):
            return "[" + ", ".join(json.dumps(v) for v in value) + "]"
        items = [pad + to_json(v, indent + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + "  " * indent + "]"
    return json.dumps(value)


def main():
    gltf, blob, drawn, mesh_tris = build()
    os.makedirs(OUT_DIR, exist_ok=True)
    text = to_json(gltf) + "\n"
    with open(os.path.join(OUT_DIR, GLTF_NAME), "w", encoding="utf-8",
              newline="\n") as f:
        f.write(text)
    with open(os.path.join(OUT_DIR, BIN_NAME), "wb") as f:
        f.write(blob)
    animated, animated_blob = build_animated(gltf)
    animated_text = to_json(animated) + "\n"
    with open(os.path.join(OUT_DIR, ANIMATED_GLTF_NAME), "w", encoding="utf-8",
              newline="\n") as f:
        f.write(animated_text)
    with open(os.path.join(OUT_DIR, ANIMATED_BIN_NAME), "wb") as f:
        f.write(animated_blob)

    kinds = {}
    for li in gltf["extensions"]["KHR_lights_punctual"]["lights"]:
        kinds[li["type"]] = kinds.get(li["type"], 0) + 1
    prims = sum(len(m["primitives"]) for m in gltf["meshes"])
    print("wrote %s (%d bytes) and %s (%d bytes)"
          % (os.path.join(OUT_DIR, GLTF_NAME), len(text.encode()),
             os.path.join(OUT_DIR, BIN_NAME), len(blob)))
    print("meshes: %d  primitives: %d  materials: %d  nodes: %d"
          % (len(gltf["meshes"]), prims, len(gltf["materials"]),
             len(gltf["nodes"])))
    print("lights: %d point, %d spot, %d directional  cameras: %d"
          % (kinds.get("point", 0), kinds.get("spot", 0),
             kinds.get("directional", 0), len(gltf["cameras"])))
    print("triangles: %d drawn (counting instances), %d in meshes"
          % (drawn, sum(mesh_tris)))
    print("wrote %s (%d bytes) and %s (%d bytes): %d channels, %g s at %d fps"
          % (os.path.join(OUT_DIR, ANIMATED_GLTF_NAME),
             len(animated_text.encode()),
             os.path.join(OUT_DIR, ANIMATED_BIN_NAME), len(animated_blob),
             len(animated["animations"][0]["channels"]), DURATION, FPS))


if __name__ == "__main__":
    main()
