"""A minimal reader of binary glTF (.glb): the JSON document and float accessors.

Enough for the add-on to name the nodes Blender's exporter wrote and to read a primitive's
float attributes (POSITION, NORMAL, COLOR_0); not a general glTF loader.
"""

import json
import struct

import numpy as np

_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
_FLOAT = 5126


class Glb:
    def __init__(self, path):
        with open(path, "rb") as f:
            data = f.read()
        if len(data) < 20 or data[:4] != b"glTF":
            raise ValueError(f"{path}: not a binary glTF file")
        _, _, length = struct.unpack_from("<4sII", data, 0)
        if length > len(data):
            raise ValueError(f"{path}: truncated ({len(data)} of {length} bytes)")
        offset, self.doc, self.bin = 12, None, b""
        while offset + 8 <= length:
            size, kind = struct.unpack_from("<II", data, offset)
            chunk = data[offset + 8: offset + 8 + size]
            if kind == 0x4E4F534A:
                self.doc = json.loads(chunk.decode("utf-8"))
            elif kind == 0x004E4942:
                self.bin = chunk
            offset += 8 + size
        if self.doc is None:
            raise ValueError(f"{path}: no JSON chunk")
        self.path = path

    def node_names(self):
        return [n.get("name", "") for n in self.doc.get("nodes", [])]

    def accessor(self, index):
        """A float accessor as an (count, components) float32 array (a copy)."""
        a = self.doc["accessors"][index]
        if a["componentType"] != _FLOAT:
            raise ValueError(f"{self.path}: accessor {index} is not float")
        view = self.doc["bufferViews"][a["bufferView"]]
        if view.get("buffer", 0) != 0:
            raise ValueError(f"{self.path}: accessor {index} is not in the binary chunk")
        n = _COMPONENTS[a["type"]]
        stride = view.get("byteStride", 4 * n)
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        rows = np.lib.stride_tricks.as_strided(
            np.frombuffer(self.bin, np.uint8, offset=start, count=stride * (a["count"] - 1) + 4 * n),
            shape=(a["count"], 4 * n), strides=(stride, 1))
        return np.ascontiguousarray(rows).view("<f4").reshape(a["count"], n).astype(np.float32)

    def attribute(self, mesh, primitive, name):
        prim = self.doc["meshes"][mesh]["primitives"][primitive]
        return self.accessor(prim["attributes"][name])
