"""Terrain running under a sealed house (the terrain is its floor): auto lights it by the probes,
and the house's inside stays black; lit by its vertices, as auto chose before it looked for walls,
its 2 m quads carry the outside's light in along the walls (spec/lighting.md 10)."""

import base64
import json
import struct

import numpy as np
import overcast


def write_house_on_terrain(path, quad=2.0):
    meshes, views, accessors, nodes, data = [], [], [], [], bytearray()

    def add(positions, indices):
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": 12 * len(positions)})
        data.extend(b"".join(struct.pack("<3f", *p) for p in positions))
        lo = [min(p[i] for p in positions) for i in range(3)]
        hi = [max(p[i] for p in positions) for i in range(3)]
        accessors.append({"bufferView": len(views) - 1, "componentType": 5126, "count": len(positions), "type": "VEC3",
                          "min": lo, "max": hi})
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": 4 * len(indices)})
        data.extend(struct.pack(f"<{len(indices)}I", *indices))
        accessors.append({"bufferView": len(views) - 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"})
        meshes.append({"primitives": [{"attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1}]})
        nodes.append({"mesh": len(meshes) - 1})

    n = int(round(24 / quad))
    grid = [(-12 + i * quad, 0.0, -12 + j * quad) for j in range(n + 1) for i in range(n + 1)]
    tris = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            tris += [a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2]  # facing up
    add(grid, tris)

    def box(lo, hi):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        c = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
        faces = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 4, 7, 3), (1, 2, 6, 5), (0, 1, 5, 4), (3, 7, 6, 2)]
        pos, idx = [], []
        for f in faces:
            base = len(pos)
            pos += [c[k] for k in f]
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
        add(pos, idx)

    # A sealed 6 x 3 x 6 m house of 0.1 m walls and a roof, standing on the terrain.
    box((-3.1, 0, -3.1), (3.1, 3, -3.0))
    box((-3.1, 0, 3.0), (3.1, 3, 3.1))
    box((-3.1, 0, -3.0), (-3.0, 3, 3.0))
    box((3.0, 0, -3.0), (3.1, 3, 3.0))
    box((-3.1, 3, -3.1), (3.1, 3.1, 3.1))
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes,
           "meshes": meshes, "accessors": accessors, "bufferViews": views,
           "buffers": [{"byteLength": len(data),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}]}
    path.write_text(json.dumps(doc))


def inside_floor(level, scene):
    """The floor inside the house as it is shaded, relative to the lit ground outside: per pixel
    by the probes (sample at the surface), or interpolated from the terrain's own vertices."""
    xs = np.linspace(-2.9, 2.9, 30)
    points = np.array([[x, 0.0, z, 0, 1, 0] for x in xs for z in xs], np.float32)
    lit = level.sample(np.array([[10, 0, 10, 0, 1, 0]], np.float32)).mean()
    if level.meshes[0]["lighting"] == "probes":
        e = level.sample(points).mean(axis=1)
    else:
        terrain = level.vertex_lighting(str(scene))[0]
        tri = terrain["positions"][:, [0, 2]].reshape(-1, 3, 2).astype(float)  # no NORMAL: 3 vertices a triangle
        val = terrain["irradiance"].mean(axis=1).reshape(-1, 3)
        e = []
        for p in points[:, [0, 2]]:
            a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
            v0, v1, v2 = b - a, c - a, p - a
            den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
            u = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
            v = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
            k = np.flatnonzero((u >= -1e-6) & (v >= -1e-6) & (u + v <= 1 + 1e-6))[0]
            e.append(val[k, 0] * (1 - u[k] - v[k]) + val[k, 1] * u[k] + val[k, 2] * v[k])
        e = np.array(e)
    return e.mean() / lit, e.max() / lit


def test_terrain_under_a_house_is_lit_by_the_probes_and_the_inside_stays_black(tmp_path):
    scene = tmp_path / "house.gltf"
    write_house_on_terrain(scene)
    auto, vertex = tmp_path / "auto.ovc", tmp_path / "vertex.ovc"
    settings = dict(rays=64, occlusion_rays=32, threads=2)
    overcast.bake(str(scene), str(auto), **settings)
    overcast.bake(str(scene), str(vertex), mesh_lighting="vertex", **settings)
    level = overcast.open(str(auto))
    assert level.meshes[0]["node"] == 0 and level.meshes[0]["lighting"] == "probes"
    mean, peak = inside_floor(level, scene)
    assert mean <= 0.01, (mean, peak)
    # What auto avoided: the terrain's vertices outside the walls light the floor inside.
    mean_v, peak_v = inside_floor(overcast.open(str(vertex)), scene)
    assert mean_v > 0.05 and peak_v > 0.5, (mean_v, peak_v)
