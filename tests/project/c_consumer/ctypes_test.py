"""The C interface from Python's ctypes (tests/project/c_consumer.sh): the irradiance at the same
points as `overcast sample`, to the printed digit, and a bad file's code name and message.

Usage: python3 ctypes_test.py LIBOVERCAST_C.so LEVEL.ovc POINTS.csv SURFACE.txt POINT.txt
(SURFACE.txt and POINT.txt: what `overcast sample` printed, without and with --at point)."""
import ctypes
import sys

lib_path, level, points, surface_out, point_out = sys.argv[1:6]
lib = ctypes.CDLL(lib_path)


class Options(ctypes.Structure):
    _fields_ = [("struct_size", ctypes.c_uint32), ("atlas_blocks", ctypes.c_uint32),
                ("budget_bytes", ctypes.c_uint64), ("worker_thread", ctypes.c_int32)]


Vec3 = ctypes.c_float * 3
lib.ovc_api_version.restype = ctypes.c_uint32
lib.ovc_status_name.restype = ctypes.c_char_p
lib.ovc_status_name.argtypes = [ctypes.c_int]
lib.ovc_last_error.restype = ctypes.c_char_p
lib.ovc_world_options_init.argtypes = [ctypes.POINTER(Options)]
lib.ovc_world_open.argtypes = [ctypes.c_char_p, ctypes.POINTER(Options), ctypes.POINTER(ctypes.c_void_p)]
lib.ovc_world_close.argtypes = [ctypes.c_void_p]
lib.ovc_world_update_all.argtypes = [ctypes.c_void_p]
lib.ovc_world_wait_idle.argtypes = [ctypes.c_void_p]
for name in ("ovc_world_irradiance", "ovc_world_static_irradiance"):
    getattr(lib, name).argtypes = [ctypes.c_void_p, Vec3, Vec3, ctypes.c_int32, Vec3]

assert lib.ovc_api_version() == 1, lib.ovc_api_version()

# A file that is not there: the runtime's code name and a message naming it.
world = ctypes.c_void_p()
status = lib.ovc_world_open(b"/nonexistent/level.ovc", None, ctypes.byref(world))
assert lib.ovc_status_name(status) == b"bad_container", lib.ovc_status_name(status)
assert b"/nonexistent/level.ovc" in lib.ovc_last_error(), lib.ovc_last_error()

options = Options()
lib.ovc_world_options_init(ctypes.byref(options))
options.worker_thread = 0
assert lib.ovc_world_open(level.encode(), ctypes.byref(options), ctypes.byref(world)) == 0, lib.ovc_last_error()
assert lib.ovc_world_update_all(world) == 0 and lib.ovc_world_wait_idle(world) == 0


def query(fn):
    lines = []
    with open(points) as f:
        for row in f:
            v = [float(x) for x in row.split(",")]
            out = Vec3()
            status = fn(world, Vec3(*v[:3]), Vec3(*v[3:]), 1, out)
            assert status == 0, lib.ovc_last_error()
            # %.9g of the float, as the CLI prints it
            lines.append(",".join("%.9g" % x for x in out))
    return lines


for fn, expected_file in ((lib.ovc_world_static_irradiance, surface_out), (lib.ovc_world_irradiance, point_out)):
    with open(expected_file) as f:
        expected = f.read().split()
    got = query(fn)
    assert got == expected, (fn.__name__, got[:3], expected[:3])
lib.ovc_world_close(world)
print("ctypes: %d points each way, the CLI's numbers" % len(expected))
