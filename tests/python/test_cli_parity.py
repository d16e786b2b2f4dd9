"""The module and the CLI give the same numbers and the same bytes for the same queries."""

import json

import numpy as np
import overcast

from conftest import QUICK, SAMPLE, cli_json, run_cli


def cli_quick_bake(out, *extra):
    """The sample scene baked by the CLI with QUICK settings and `extra` flags into `out`."""
    flags = []
    for key, value in QUICK.items():
        flags += ["--" + key.replace("_", "-"), str(value)]
    run_cli("bake", SAMPLE, "-o", out, *extra, *flags)
    return out


def test_bake_writes_the_bytes_the_cli_writes(baked, tmp_path):
    out = tmp_path / "py.ovc"
    report = overcast.bake(str(SAMPLE), str(out), **QUICK)
    assert out.read_bytes() == baked.read_bytes()
    cli = cli_json("inspect", baked)
    assert report["probes"] == next(s["records"] for s in cli["sections"] if s["name"] == "probe_layout")
    assert report["meshes"] == 2 and report["vertices"] == 42


def test_box_occlusion_bake_is_the_cli_bake(tmp_path):
    """occlusion_model="box" is bake's --occlusion-model box: the same bytes, record version 2."""
    out = tmp_path / "py_box.ovc"
    overcast.bake(str(SAMPLE), str(out), occlusion_model="box", **QUICK)
    assert out.read_bytes() == cli_quick_bake(tmp_path / "cli_box.ovc", "--occlusion-model", "box").read_bytes()
    sections = cli_json("inspect", out)["sections"]
    assert next(s["record_version"] for s in sections if s["name"] == "probe_occlusion") == 2


def test_bounce_cache_off_is_the_cli_bake(tmp_path):
    """bounce_cache="off" is bake's --bounce-cache off: the same bytes, other than the default's."""
    out = tmp_path / "py_paths.ovc"
    overcast.bake(str(SAMPLE), str(out), bounce_cache="off", **QUICK)
    assert out.read_bytes() == cli_quick_bake(tmp_path / "cli_paths.ovc", "--bounce-cache", "off").read_bytes()
    on = tmp_path / "py_cache.ovc"
    overcast.bake(str(SAMPLE), str(on), **QUICK)
    assert on.read_bytes() != out.read_bytes()


def test_sample_is_the_cli_sample_at_every_point(baked, tmp_path):
    rng = np.random.default_rng(7)
    n = 64
    points = np.zeros((n, 6), np.float32)
    points[:, 0:3] = rng.uniform([-4, 0.02, -4], [4, 3, 4], (n, 3))
    normals = rng.normal(size=(n, 3))
    points[:, 3:6] = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    csv = tmp_path / "points.csv"
    csv.write_text("".join(",".join(repr(float(v)) for v in row) + "\n" for row in points))
    level = overcast.open(str(baked))
    for at in ("surface", "point"):
        for occlusion in (True, False):
            args = ["sample", baked, "--points", csv, "--at", at] + ([] if occlusion else ["--no-occlusion"])
            cli = np.array(json.loads(run_cli(*args, "--json")[1]), np.float32)
            ours = level.sample(points, at=at, occlusion=occlusion)
            assert ours.shape == (n, 3) and ours.dtype == np.float32
            np.testing.assert_array_equal(ours, cli)
    # The up-facing ground away from the box sees most of the overcast sky: a sanity bound, not a copy.
    ground = level.sample(np.array([[3.5, 0.0, 3.5, 0, 1, 0]], np.float32))[0]
    assert 1.0 < ground.mean() < 4.0


def test_audit_is_the_cli_audit(baked, tmp_path):
    path = tmp_path / "fly.csv"
    path.write_text("x,y,z\n" + "".join(f"{x},1.5,0\n" for x in range(-40, 41, 4)))
    for kwargs, args in [({}, []), ({"budget": "1MiB"}, ["--budget", "1MiB"]),
                         ({"camera_path": str(path), "radius": 8.0}, ["--camera-path", path, "--radius", "8"]),
                         ({"radius": 4.0, "budget": "ps4:gpu=64MiB"}, ["--radius", "4", "--budget", "ps4:gpu=64MiB"])]:
        code, out, _ = run_cli("audit", baked, *args, "--json", check=False)
        assert code in (0, 3)
        ours = overcast.audit(str(baked), **kwargs)
        assert ours == json.loads(out)
        assert ours["fits"] == (code == 0)
    # A camera path as an array is the same path as its CSV file.
    xs = np.array([[x, 1.5, 0] for x in range(-40, 41, 4)], np.float32)
    assert overcast.open(str(baked)).audit(camera_path=xs, radius=8.0) == overcast.audit(
        str(baked), camera_path=str(path), radius=8.0)


def test_inspect_and_validate_are_the_cli_json(baked, tmp_path):
    assert overcast.inspect(str(baked)) == cli_json("inspect", baked)
    assert overcast.open(str(baked)).inspect() == cli_json("inspect", baked)
    assert overcast.validate(str(baked)) == cli_json("validate", baked)
    broken = tmp_path / "broken.ovc"
    data = bytearray(baked.read_bytes())
    data[-100] ^= 0xFF  # inside the last section: its hash no longer matches
    broken.write_bytes(bytes(data))
    code, out, _ = run_cli("validate", broken, "--json", check=False)
    ours = overcast.validate(str(broken))
    assert code == 2 and ours == json.loads(out) and not ours["valid"]


def test_convert_from_arrays_writes_what_convert_writes_from_json(tmp_path):
    rng = np.random.default_rng(3)
    n, r = 40, 32
    positions = rng.uniform(-20, 20, (n, 3)).astype(np.float32)
    sh = np.zeros((n, 9, 3), np.float32)
    sh[:, 0, :] = rng.uniform(0.5, 1.5, (n, 3))
    sh[:, 1:4, :] = rng.uniform(-0.3, 0.3, (n, 3, 3))
    dirs = rng.normal(size=(n, r, 3))
    dirs = (dirs / np.linalg.norm(dirs, axis=2, keepdims=True)).astype(np.float32)
    dist = rng.uniform(0.2, 9.0, (n, r)).astype(np.float32)  # past 8 m: clamped to it, both ways
    dist[:, :3] = np.inf  # escaped: null in the JSON
    doc = {"occlusion_max_distance": 8.0,
           "probes": [{"position": positions[i].tolist(), "sh": sh[i].reshape(27).tolist(),
                       "rays": {"directions": dirs[i].tolist(),
                                "distances": [None if np.isinf(v) else float(v) for v in dist[i]]}}
                      for i in range(n)]}
    src = tmp_path / "probes.json"
    src.write_text(json.dumps(doc))
    cli_out = tmp_path / "cli.ovc"
    cli = cli_json("convert", src, "-o", cli_out, "--cell", "8")
    py_out = tmp_path / "py.ovc"
    ours = overcast.convert(str(py_out), positions, sh, ray_directions=dirs, ray_distances=dist,
                            occlusion_max_distance=8.0, cell=8.0)
    assert py_out.read_bytes() == cli_out.read_bytes()
    assert ours["probes"] == n == cli["probes"]
    assert ours["quality"] == cli["quality"]
    assert {q["kind"] for q in ours["quality"]} == {"probe_sh", "occlusion"}
