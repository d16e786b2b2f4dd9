"""Records are zero-copy, read-only NumPy views of the file; decoded copies match the spec."""

import gc

import numpy as np
import overcast

from conftest import QUICK, SAMPLE


def section(level, name):
    return next(s for s in level.inspect()["sections"] if s["name"] == name)


def test_views_are_the_file_bytes_without_a_copy(baked):
    level = overcast.open(str(baked))
    raw = baked.read_bytes()
    layout = section(level, "probe_layout")
    assert layout["compression"] == "none"
    # spec/container.md: a 64-byte layout header, then 16-byte ProbePosition records (3 floats, flags).
    records = np.frombuffer(raw, np.dtype([("p", "<f4", 3), ("flags", "<u4")]), layout["records"], layout["offset"] + 64)
    positions = level.probe_positions
    np.testing.assert_array_equal(positions, records["p"])
    np.testing.assert_array_equal(level.probe_flags, records["flags"])
    vertices = section(level, "vertex_luminance")
    np.testing.assert_array_equal(level.vertex_records,
                                  np.frombuffer(raw, "<u4", vertices["records"], vertices["offset"]))
    occlusion = section(level, "probe_occlusion")
    np.testing.assert_array_equal(level.occlusion_records,
                                  np.frombuffer(raw, "<u8", occlusion["records"], occlusion["offset"]))
    sh = section(level, "probe_sh")
    np.testing.assert_array_equal(level.probe_sh_records.reshape(-1),
                                  np.frombuffer(raw, "u1", sh["records"] * 24, sh["offset"]))
    # No copy: each access is a view at the same address, owned by the Level (the mapping), read-only.
    assert positions.base is level and not positions.flags.owndata and not positions.flags.writeable
    assert level.probe_positions.ctypes.data == positions.ctypes.data
    assert level.probe_flags.ctypes.data == positions.ctypes.data + 12  # the flags word of the first record
    try:
        positions[0, 0] = 1.0
        raise AssertionError("a view of the mapping was writable")
    except ValueError:
        pass


def test_a_view_keeps_its_level_alive(baked):
    positions = overcast.open(str(baked)).probe_positions
    gc.collect()
    assert positions.shape[1] == 3 and np.isfinite(positions).all()
    assert positions[:, 1].min() == -1.0  # the grid starts one spacing below the ground


def test_vertex_luminance_decodes_by_the_spec(baked):
    level = overcast.open(str(baked))
    bits = level.vertex_records.astype(np.int64)
    # spec/records/vertex_luminance.md: two 16-bit log codes, base in bits 0-15; 0 is 0, else 2^((c - 32768) / 2048).
    def decode(code):
        return np.where(code == 0, 0.0, np.exp2((code - 32768) / 2048.0))
    expected = np.stack([decode(bits & 0xFFFF), decode(bits >> 16)], axis=1)
    np.testing.assert_allclose(level.vertex_luminance(), expected, rtol=1e-6)
    meshes = level.meshes
    assert [m["vertex_count"] for m in meshes] == [6, 36]  # the ground quad and the flat box
    assert sum(m["vertex_count"] for m in meshes) == len(bits)
    assert all(m["lighting"] in ("vertex", "probes") for m in meshes)


def test_probe_sh_decodes_what_convert_encoded(tmp_path):
    rng = np.random.default_rng(11)
    n = 30
    positions = rng.uniform(-10, 10, (n, 3)).astype(np.float32)
    sh = np.zeros((n, 9, 3), np.float32)
    sh[:, 0, :] = rng.uniform(0.5, 2.0, (n, 3))
    sh[:, 1:4, :] = rng.uniform(-0.2, 0.2, (n, 3, 3))
    out = tmp_path / "probes.ovc"
    overcast.convert(str(out), positions, sh)
    level = overcast.open(str(out))
    # Stored in streaming-cell order: match each stored probe to its input by position.
    order = [int(np.flatnonzero((positions == p).all(axis=1))[0]) for p in level.probe_positions]
    assert sorted(order) == list(range(n))
    decoded = level.probe_sh()
    assert decoded.shape == (n, 9, 3)
    # The 24-byte record keeps L0 to a fraction of a percent and the linear band to a few percent of L0.
    np.testing.assert_allclose(decoded[:, 0, :], sh[order, 0, :], rtol=0.01)
    assert np.abs(decoded[:, 1:4, :] - sh[order, 1:4, :]).max() < 0.05 * sh[:, 0, :].min()
    assert level.layout["kind"] == "explicit" and level.layout["probe_count"] == n


def test_a_level_without_meshes_or_occlusion_has_empty_views(tmp_path):
    out = tmp_path / "bare.ovc"
    overcast.convert(str(out), np.zeros((2, 3), np.float32) + [[0, 0, 0], [1, 0, 0]], np.ones((2, 9, 3), np.float32))
    level = overcast.open(str(out))
    assert level.occlusion_records.shape == (0,) and level.vertex_records.shape == (0,) and level.meshes == []
    assert level.probe_positions.shape == (2, 3)
