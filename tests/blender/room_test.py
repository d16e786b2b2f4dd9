"""Headless test of the Blender add-on (blender/overcast_blender), run by tests/blender/run.sh:

    blender -b --factory-startup --python-exit-code 1 --python room_test.py -- ZIP MODULE_DIR OVERCAST WORK

It installs the add-on from its zip, builds a room with one window (walls, floor and ceiling of 0.1 m slabs) in Blender, bakes it
through the add-on's operator, and checks what came back against the command line on the same
files: the colour attribute against `overcast export` (vertex lighting) and `overcast sample`
(probes) at the same corners, the probe object against the level's probes, the audit against
`overcast audit --json`; and that light comes in by the window: the floor before it is brighter
than the floor in the far corners.
"""

import json
import os
import subprocess
import sys
import zipfile

import addon_utils
import bpy
import numpy as np

zip_path, module_dir, cli, work = sys.argv[sys.argv.index("--") + 1:]
os.makedirs(work, exist_ok=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    if p.returncode not in (0, 3):
        raise SystemExit(f"overcast {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p.stdout


# --- install and enable the add-on, as a user does from Preferences > Add-ons > Install ---------
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
addon_utils.enable("overcast_blender", default_set=True)
check(zipfile.is_zipfile(zip_path) and "overcast_blender" in bpy.context.preferences.addons, "the add-on installs and enables")
import overcast_blender as addon  # noqa: E402 - only importable once installed

# --- a 4 x 4 x 3 m room of 0.1 m slabs, one 1.2 x 1.2 m window in the +X wall ------------------
bpy.ops.wm.read_factory_settings(use_empty=True)
addon_utils.enable("overcast_blender", default_set=True)
# The module as built, not installed: the add-on's preference for a module outside sys.path.
bpy.context.preferences.addons["overcast_blender"].preferences.module_path = os.path.abspath(module_dir)


def slab(name, lo, hi):
    lo, hi = np.array(lo, float), np.array(hi, float)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=tuple((lo + hi) / 2))
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = tuple(hi - lo)
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    return obj


t = 0.1
# The floor the checks read: a 4 x 4 m grid of 0.25 m quads at z = 0, inside the walls; a slab
# below it closes the room.
bpy.ops.mesh.primitive_grid_add(x_subdivisions=17, y_subdivisions=17, size=4.0, location=(0, 0, 0))
bpy.context.active_object.name = "floor"
slab("floor_base", (-2 - t, -2 - t, -2 * t), (2 + t, 2 + t, -t))
slab("ceiling", (-2 - t, -2 - t, 3), (2 + t, 2 + t, 3 + t))
slab("wall_west", (-2 - t, -2, -t), (-2, 2, 3))
slab("wall_south", (-2, -2 - t, -t), (2, -2, 3))
slab("wall_north", (-2, 2, -t), (2, 2 + t, 3))
# +X wall around the window: x in [2, 2.1], window y in [-0.6, 0.6], z in [0.9, 2.1]
slab("wall_east_low", (2, -2, -t), (2 + t, 2, 0.9))
slab("wall_east_high", (2, -2, 2.1), (2 + t, 2, 3))
slab("wall_east_left", (2, -2, 0.9), (2 + t, -0.6, 2.1))
slab("wall_east_right", (2, 0.6, 0.9), (2 + t, 2, 2.1))

settings = bpy.context.scene.overcast
settings.output = os.path.join(work, "room.ovc")
settings.spacing = 0.5
settings.rays = 128
settings.occlusion_rays = 64
settings.threads = 2
settings.budget = "ps4"
# The panel's bounce cache is overcast.bake's keyword, on by default.
check(addon.bake_keywords(settings)["bounce_cache"] == "on", "the bounce cache is on by default, as overcast bake's")
settings.bounce_cache = False
check(addon.bake_keywords(settings)["bounce_cache"] == "off", "the panel's switch turns the bounce cache off")
settings.bounce_cache = True

# --- a cancelled bake writes nothing ---------------------------------------------------------------
ovc = os.path.join(work, "room.ovc")
cancelled = False
try:
    addon.bake(bpy.context, progress=lambda phase, f: phase == "estimate")
except Exception as e:  # overcast.Cancelled
    cancelled = type(e).__name__ == "Cancelled"
check(cancelled and not os.path.exists(ovc), "a bake whose progress callback returns False is cancelled and writes nothing")

# --- bake through the operator ---------------------------------------------------------------------
result = bpy.ops.overcast.bake()
glb_path = os.path.join(work, "room.glb")
check(result == {"FINISHED"} and os.path.exists(ovc) and os.path.exists(glb_path), "the bake operator writes the level")
sys.path.insert(0, module_dir)
import overcast  # noqa: E402

level = overcast.open(ovc)
rooms = [o for o in bpy.context.scene.objects if o.type == "MESH" and o.name != addon.PROBES_OBJECT]
check(len(rooms) == 10, "the floor and nine slabs")


def colours(obj):
    attr = obj.data.color_attributes[addon.ATTRIBUTE]
    rgba = np.empty(4 * len(attr.data), np.float32)
    attr.data.foreach_get("color", rgba)
    return rgba.reshape(-1, 4)[:, :3] * np.pi  # back to irradiance


# --- vertex lighting: the attribute is what `overcast export` writes for the same vertices --------
lit = os.path.join(work, "lit.glb")
run("export", ovc, "--scene", glb_path, "-o", lit)
exported = addon.glb.Glb(lit)
names = exported.node_names()
worst = 0.0
for obj in rooms:
    node = exported.doc["nodes"][names.index(obj.name)]
    prims = exported.doc["meshes"][node["mesh"]]["primitives"]
    pos = np.concatenate([exported.attribute(node["mesh"], i, "POSITION") for i in range(len(prims))])
    nrm = np.concatenate([exported.attribute(node["mesh"], i, "NORMAL") for i in range(len(prims))])
    c = np.concatenate([exported.attribute(node["mesh"], i, "COLOR_0")[:, :3] for i in range(len(prims))])
    e = np.pi * c / (1.0 - c)  # export's COLOR_0 is x / (1 + x) of E / pi (spec/interchange.md)
    points = addon.corner_points(obj)
    want = e[addon.match_vertices(points, pos, nrm)]
    got = colours(obj)
    err = float(np.max(np.abs(got - want) / np.maximum(want, 1e-3)))
    if err > 1e-3:
        print("  mismatch on", obj.name, err)
    worst = max(worst, err)
check(worst < 1e-3, f"vertex colours equal overcast export's at every corner (worst relative {worst:.2e})")

# --- light comes in by the window ------------------------------------------------------------------
floor = bpy.data.objects["floor"]
pts = addon.corner_points(floor)
lum = colours(floor) @ np.array([0.2126, 0.7152, 0.0722])
top = pts[:, 4] > 0.5  # corners of the floor's top face (glTF +Y normal)
x, z = pts[:, 0], pts[:, 2]  # glTF x = Blender x, glTF z = -Blender y
before = top & (x > 1.0) & (x < 1.8) & (np.abs(z) < 1.0)
far = top & (x < -1.0) & (x > -1.8) & (np.abs(z) > 1.0)
# (1.2x with paths to 16 bounces, the default: the room's interreflections even the floor out;
# more than 1.5x when the bake stopped at 3.)
check(before.any() and far.any() and lum[before].mean() > 1.15 * lum[far].mean() > 0,
      f"the floor before the window ({lum[before].mean():.3f}) is brighter than the far side ({lum[far].mean():.3f})")

# --- probes: the attribute is what `overcast sample` gives at the same corners ---------------------
result = bpy.ops.overcast.load(colour_from="PROBES")
csv = os.path.join(work, "corners.csv")
worst = 0.0
for obj in rooms:
    points = addon.corner_points(obj)
    with open(csv, "w") as f:
        f.writelines(",".join(repr(float(v)) for v in row) + "\n" for row in points)
    want = np.array(json.loads(run("sample", ovc, "--points", csv, "--json")), np.float32)
    got = colours(obj)
    worst = max(worst, float(np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-3))))
check(result == {"FINISHED"} and worst < 1e-5, f"probe colours equal overcast sample's at every corner (worst {worst:.2e})")

# --- the probe object and the audit ----------------------------------------------------------------
probes = bpy.data.objects[addon.PROBES_OBJECT]
up = np.empty(4 * len(probes.data.vertices), np.float32)
probes.data.attributes["irradiance"].data.foreach_get("color", up)
co = np.empty(3 * len(probes.data.vertices), np.float32)
probes.data.vertices.foreach_get("co", co)
check(len(probes.data.vertices) == len(level.probe_positions) and
      np.allclose(addon.to_gltf(co.reshape(-1, 3)), level.probe_positions, atol=1e-5) and
      np.allclose(up.reshape(-1, 4)[:, :3] * np.pi, np.maximum(level.probe_irradiance([0, 1, 0]), 0), rtol=1e-6, atol=1e-7),
      "the probe object holds every probe where it is, with its upward irradiance")
cli_audit = json.loads(run("audit", ovc, "--budget", "ps4", "--json"))
check(json.loads(settings.audit_json) == cli_audit, "the panel's audit is overcast audit's")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
