"""overcast for Blender: bake the scene's lighting with overcast and bring it back for preview.

The panel (View3D > Sidebar > overcast) exports the scene with Blender's own glTF exporter, bakes
it with the overcast Python module (progress in the status bar, Esc cancels), then brings the
result back: the baked lighting as a colour attribute on every mesh ("overcast", per face corner:
irradiance / pi, the exit radiance of a white surface, linear), the probes as a point object with
their irradiance, and the audit table against a chosen budget.

Coordinates: the exporter writes glTF's +Y up; Blender's (x, y, z) is glTF's (x, z, -y).
"""

bl_info = {
    "name": "overcast",
    "author": "overcast",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > overcast",
    "description": "Bake probe and vertex lighting with overcast, preview it, audit it against a budget",
    "category": "Lighting",
}

import json
import os
import sys
import threading

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty, StringProperty

from . import glb

ATTRIBUTE = "overcast"
PROBES_OBJECT = "overcast probes"
COLOUR_SOURCES = [
    ("VERTEX", "Vertex lighting", "What each vertex is shaded with (overcast export's values)"),
    ("PROBES", "Probes", "The probes looked up at each corner (overcast sample's values)"),
]


def overcast_module():
    """The overcast Python module, from sys.path or the add-on's preference."""
    prefs = bpy.context.preferences.addons.get(__package__)
    path = prefs.preferences.module_path if prefs else ""
    if path and bpy.path.abspath(path) not in sys.path:
        sys.path.insert(0, bpy.path.abspath(path))
    try:
        import overcast
    except ImportError as e:
        raise RuntimeError("the overcast Python module is not found: install it (cmake --install BUILD "
                           "--component python) or set its folder in the add-on's preferences") from e
    return overcast


def to_gltf(v):
    v = np.asarray(v, np.float64)
    return np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)


def from_gltf(v):
    v = np.asarray(v, np.float64)
    return np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)


def paths(settings):
    """(level .ovc, exported .glb) from the output setting (relative to the .blend)."""
    level = bpy.path.abspath(settings.output)
    if not level.lower().endswith(".ovc"):
        level += ".ovc"
    return level, os.path.splitext(level)[0] + ".glb"


def corner_points(obj):
    """Per face corner of a mesh object: world position and normal in the glTF frame, (L, 6) float32."""
    mesh = obj.data
    if hasattr(mesh, "calc_normals_split"):
        mesh.calc_normals_split()
    n = len(mesh.loops)
    vert_index = np.empty(n, np.int64)
    mesh.loops.foreach_get("vertex_index", vert_index)
    co = np.empty(3 * len(mesh.vertices), np.float32)
    mesh.vertices.foreach_get("co", co)
    normals = np.empty(3 * n, np.float32)
    mesh.loops.foreach_get("normal", normals)
    m = np.array(obj.matrix_world, np.float64)
    local = co.reshape(-1, 3)[vert_index].astype(np.float64)
    world = local @ m[:3, :3].T + m[:3, 3]
    normal_matrix = np.linalg.inv(m[:3, :3]).T
    wn = normals.reshape(-1, 3).astype(np.float64) @ normal_matrix.T
    wn /= np.maximum(np.linalg.norm(wn, axis=1, keepdims=True), 1e-30)
    return np.concatenate([to_gltf(world), to_gltf(wn)], axis=1).astype(np.float32)


def match_vertices(points, positions, normals):
    """For each corner (points: (L, 6)), the index of the glTF vertex at its position (within
    1e-4 m; else the nearest) with the nearest normal (the exporter splits a vertex per normal).
    Vertices the exporter wrote twice with the same normal (to within 1e-5 of the cosine, so float
    noise in the normals does not decide) go to the first of them. Vertices are binned by position
    in 1e-4 m cells, so a corner looks at the 27 cells around it, not at every vertex."""
    cell = 1e-4
    bins = {}
    for i, key in enumerate(map(tuple, np.floor(positions / cell).astype(np.int64))):
        bins.setdefault(key, []).append(i)
    offsets = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)]
    out = np.empty(len(points), np.int64)
    for i, p in enumerate(points):
        kx, ky, kz = np.floor(p[:3] / cell).astype(np.int64)
        near = sorted(j for dx, dy, dz in offsets for j in bins.get((kx + dx, ky + dy, kz + dz), ()))
        near = np.array([j for j in near if np.abs(positions[j] - p[:3]).max() <= 1e-4], np.int64)
        if len(near) == 0:
            near = np.array([int(np.argmin(np.abs(positions - p[:3]).max(axis=1)))])
        cosines = normals[near] @ p[3:]
        out[i] = near[int(np.flatnonzero(cosines >= cosines.max() - 1e-5)[0])]
    return out


def set_corner_colours(obj, irradiance):
    mesh = obj.data
    attr = mesh.color_attributes.get(ATTRIBUTE)
    if attr is not None and (attr.domain != "CORNER" or attr.data_type != "FLOAT_COLOR"):
        mesh.color_attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.color_attributes.new(name=ATTRIBUTE, type="FLOAT_COLOR", domain="CORNER")
    rgba = np.ones((len(irradiance), 4), np.float32)
    rgba[:, :3] = np.maximum(irradiance, 0.0) / np.pi
    attr.data.foreach_set("color", rgba.reshape(-1))
    mesh.color_attributes.active_color = attr
    mesh.update()


def mesh_objects(scene):
    return [o for o in scene.objects if o.type == "MESH" and o.name != PROBES_OBJECT]


def bring_back(context, colour_from=None):
    """Reads the level and the exported scene back into Blender: colour attributes, the probe
    object and the audit. Returns a one-line summary."""
    overcast = overcast_module()
    scene = context.scene
    settings = scene.overcast
    colour_from = colour_from or settings.colour_from
    level_path, glb_path = paths(settings)
    level = overcast.open(level_path)
    names = glb.Glb(glb_path).node_names()
    coloured = 0
    if colour_from == "VERTEX":
        by_node = {}
        for entry in level.vertex_lighting(glb_path):
            by_node.setdefault(entry["node"], []).append(entry)
    for obj in mesh_objects(scene):
        if obj.name not in names or len(obj.data.loops) == 0:
            continue
        points = corner_points(obj)
        if colour_from == "PROBES":
            irradiance = level.sample(points, at="surface")
        else:
            entries = by_node.get(names.index(obj.name), [])
            if not entries:
                continue
            positions = np.concatenate([e["positions"] for e in entries])
            normals = np.concatenate([e["normals"] for e in entries])
            values = np.concatenate([e["irradiance"] for e in entries])
            irradiance = values[match_vertices(points, positions, normals)]
        set_corner_colours(obj, irradiance)
        coloured += 1
    probes = make_probe_object(context, level)
    settings.audit_json = json.dumps(level.audit(budget=settings.budget))
    settings.status = f"{coloured} meshes coloured ({colour_from.lower()}), {probes} probes"
    return settings.status


def make_probe_object(context, level):
    """The probes as a point object: 'irradiance' (upward irradiance / pi) and 'valid' per point."""
    positions = from_gltf(level.probe_positions).astype(np.float32)
    old = bpy.data.objects.get(PROBES_OBJECT)
    if old is not None:
        mesh = old.data
        bpy.data.objects.remove(old)
        bpy.data.meshes.remove(mesh)
    mesh = bpy.data.meshes.new(PROBES_OBJECT)
    mesh.vertices.add(len(positions))
    mesh.vertices.foreach_set("co", positions.reshape(-1))
    up = np.ones((len(positions), 4), np.float32)
    up[:, :3] = np.maximum(level.probe_irradiance([0.0, 1.0, 0.0]), 0.0) / np.pi
    attr = mesh.attributes.new("irradiance", "FLOAT_COLOR", "POINT")
    attr.data.foreach_set("color", up.reshape(-1))
    valid = mesh.attributes.new("valid", "INT", "POINT")
    valid.data.foreach_set("value", (level.probe_flags & 1).astype(np.int32))
    mesh.update()
    obj = bpy.data.objects.new(PROBES_OBJECT, mesh)
    context.scene.collection.objects.link(obj)
    return len(positions)


def export_scene(glb_path):
    os.makedirs(os.path.dirname(glb_path) or ".", exist_ok=True)
    bpy.ops.export_scene.gltf(filepath=glb_path, export_format="GLB", use_selection=False, export_apply=True,
                              export_yup=True, export_normals=True, export_colors=False, export_extras=True)


def bake_keywords(settings):
    return dict(sky=settings.sky, spacing=settings.spacing, rays=settings.rays, occlusion_rays=settings.occlusion_rays,
                bounces=settings.bounces, bounce_cache="on" if settings.bounce_cache else "off", threads=settings.threads,
                seed=settings.seed)


def bake(context, progress=None):
    """Export, bake and bring back, on this thread. progress(phase, fraction) -> False cancels
    (overcast.Cancelled is raised and nothing is written). Returns the summary line."""
    overcast = overcast_module()
    settings = context.scene.overcast
    level_path, glb_path = paths(settings)
    export_scene(glb_path)
    overcast.bake(glb_path, level_path, progress=progress, **bake_keywords(settings))
    return bring_back(context)


class OvercastPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__
    module_path: StringProperty(name="Module folder", subtype="DIR_PATH",
                                description="Folder holding the overcast Python package, when Python does not find it")

    def draw(self, context):
        self.layout.prop(self, "module_path")


class OvercastSettings(bpy.types.PropertyGroup):
    output: StringProperty(name="Output", subtype="FILE_PATH", default="//overcast/level.ovc",
                           description="The level container to write; the exported scene goes beside it (.glb)")
    sky: StringProperty(name="Sky", default="cie-overcast:1",
                        description="uniform:R,G,B | cie-overcast:LZ | FILE.exr (as overcast bake --sky)")
    spacing: FloatProperty(name="Probe spacing", default=1.0, min=0.05, max=100.0, unit="LENGTH")
    rays: IntProperty(name="Rays", default=256, min=1, max=1 << 20, description="Rays per probe and per vertex")
    occlusion_rays: IntProperty(name="Occlusion rays", default=256, min=0, max=1 << 20)
    bounces: IntProperty(name="Bounces", default=16, min=0, max=64)  # overcast.bake's default
    bounce_cache: BoolProperty(name="Bounce cache", default=True,  # overcast.bake's default
                               description="Rays that hit a wall take the irradiance gathered once in its cell "
                                           "(as overcast bake --bounce-cache on); off: every ray its own path")
    threads: IntProperty(name="Threads", default=0, min=0, max=1024, description="0: all cores")
    seed: IntProperty(name="Seed", default=1, min=0)
    colour_from: EnumProperty(name="Colour from", default="VERTEX", items=COLOUR_SOURCES)
    budget: StringProperty(name="Budget", default="ps4",
                           description="ps4, ps4:key=size,..., a byte count or a budget JSON file (as overcast audit)")
    status: StringProperty(default="")
    audit_json: StringProperty(default="")


class OVERCAST_OT_bake(bpy.types.Operator):
    """Export the scene, bake it with overcast and show the result"""
    bl_idname = "overcast.bake"
    bl_label = "Bake lighting"

    _timer = None
    _thread = None
    _state = None

    def execute(self, context):
        # Scripts and background mode: on this thread, from start to end.
        try:
            summary = bake(context, progress=lambda phase, f: print(f"overcast: {phase} {100 * f:.0f}%") and None)
        except Exception as e:  # noqa: BLE001 - shown to the user, whatever the module raised
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, summary)
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        overcast = overcast_module()
        settings = context.scene.overcast
        level_path, glb_path = paths(settings)
        export_scene(glb_path)  # bpy on the main thread; the bake itself on a worker
        state = {"phase": "starting", "fraction": 0.0, "cancel": False, "error": None, "done": False}

        def progress(phase, fraction):
            state["phase"], state["fraction"] = phase, fraction
            return not state["cancel"]

        def work():
            try:
                overcast.bake(glb_path, level_path, progress=progress, **bake_keywords(settings))
            except Exception as e:  # noqa: BLE001 - reported on the main thread
                state["error"] = e
            state["done"] = True

        self._state = state
        self._thread = threading.Thread(target=work, daemon=True)
        self._thread.start()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        state = self._state
        if event.type == "ESC":
            state["cancel"] = True
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}
        wm = context.window_manager
        if not state["done"]:
            wm.progress_update(int(100 * state["fraction"]))
            context.workspace.status_text_set(
                f"overcast: {state['phase']} {100 * state['fraction']:.0f}%  (Esc to cancel)")
            return {"RUNNING_MODAL"}
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        if state["error"] is not None:
            self.report({"WARNING" if state["cancel"] else "ERROR"}, str(state["error"]))
            return {"CANCELLED"}
        self.report({"INFO"}, bring_back(context))
        return {"FINISHED"}


class OVERCAST_OT_load(bpy.types.Operator):
    """Bring a baked level back: colour attributes, probes and the audit"""
    bl_idname = "overcast.load"
    bl_label = "Load result"
    colour_from: EnumProperty(name="Colour from", items=COLOUR_SOURCES, default="VERTEX")

    def invoke(self, context, event):
        self.colour_from = context.scene.overcast.colour_from
        return self.execute(context)

    def execute(self, context):
        try:
            self.report({"INFO"}, bring_back(context, self.colour_from))
        except Exception as e:  # noqa: BLE001 - shown to the user
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}


class OVERCAST_OT_audit(bpy.types.Operator):
    """Audit the baked level against the budget"""
    bl_idname = "overcast.audit"
    bl_label = "Audit"

    def execute(self, context):
        settings = context.scene.overcast
        try:
            report = overcast_module().audit(paths(settings)[0], budget=settings.budget)
        except Exception as e:  # noqa: BLE001 - shown to the user
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        settings.audit_json = json.dumps(report)
        self.report({"INFO"}, "fits the budget" if report["fits"] else "OVER BUDGET")
        return {"FINISHED"}


def mib(n):
    return "-" if n is None else f"{n / 1048576:.2f} MiB"


class OVERCAST_PT_panel(bpy.types.Panel):
    bl_label = "overcast"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "overcast"

    def draw(self, context):
        settings = context.scene.overcast
        layout = self.layout
        col = layout.column()
        for name in ("output", "sky", "spacing", "rays", "occlusion_rays", "bounces", "bounce_cache", "threads",
                     "colour_from"):
            col.prop(settings, name)
        row = layout.row()
        row.operator("overcast.bake")
        row.operator("overcast.load")
        if settings.status:
            layout.label(text=settings.status)
        box = layout.box()
        row = box.row()
        row.prop(settings, "budget")
        row.operator("overcast.audit", text="", icon="FILE_REFRESH")
        if settings.audit_json:
            report = json.loads(settings.audit_json)
            grid = box.grid_flow(columns=3, even_columns=True)
            for key, c in report["categories"].items():
                grid.label(text=key)
                grid.label(text=mib(c["peak_resident_bytes"]))
                grid.label(text=("ok " if c["fits"] else "OVER ") + mib(c["budget_bytes"]))
            box.label(text=("fits " if report["fits"] else "OVER ") + report["budget_source"])


classes = (OvercastPreferences, OvercastSettings, OVERCAST_OT_bake, OVERCAST_OT_load, OVERCAST_OT_audit,
           OVERCAST_PT_panel)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.overcast = PointerProperty(type=OvercastSettings)


def unregister():
    del bpy.types.Scene.overcast
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
