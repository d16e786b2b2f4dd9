"""Failures raise overcast.Error with the command line's code names and exit codes."""

import re

import numpy as np
import overcast
import pytest

from conftest import SAMPLE, run_cli


def cli_failure(*args):
    code, _, err = run_cli(*args, check=False)
    assert code != 0, err
    return code, err


def test_an_unreadable_container_is_the_cli_error(tmp_path):
    garbage = tmp_path / "garbage.ovc"
    garbage.write_bytes(b"not a container at all" * 100)
    points = tmp_path / "p.csv"
    points.write_text("0,0,0,0,1,0\n")
    for path in (garbage, tmp_path / "missing.ovc"):
        code, err = cli_failure("sample", path, "--points", points)
        with pytest.raises(overcast.Error) as info:
            overcast.open(str(path))
        e = info.value
        assert e.module == "format" and e.exit_code == code == 2
        assert str(path) in str(e) and e.ovc is not None and re.fullmatch(r"OVC\d{4}", e.ovc)
        assert e.code in ("bad_magic", "io", "truncated")


def test_a_truncated_container_is_refused_like_the_cli(baked, tmp_path):
    cut = tmp_path / "cut.ovc"
    cut.write_bytes(baked.read_bytes()[:5000])
    code, err = cli_failure("audit", cut)
    with pytest.raises(overcast.Error) as info:
        overcast.audit(str(cut))
    assert info.value.exit_code == code
    with pytest.raises(overcast.Error):
        overcast.open(str(cut))
    # validate answers instead of raising, as `validate` exits 2 with its diagnostics.
    assert overcast.validate(str(cut))["valid"] is False


def test_bad_arguments_are_bad_input(baked):
    level = overcast.open(str(baked))
    for points, why in [(np.zeros((3, 5), np.float32), "shape"),
                        (np.array([[0, 1, 0, 0, 0, 0]], np.float32), "zero normal"),
                        (np.array([[np.nan, 1, 0, 0, 1, 0]], np.float32), "nan")]:
        with pytest.raises(overcast.Error) as info:
            level.sample(points)
        assert info.value.exit_code == 2 and info.value.code == "invalid_argument", why
    with pytest.raises(overcast.Error) as info:
        level.sample(np.zeros((1, 6), np.float32) + [0, 1, 0, 0, 1, 0], at="nowhere")
    assert "at:" in str(info.value)


def test_bake_failures_are_the_cli_failures(tmp_path):
    out = tmp_path / "x.ovc"
    cases = [(["bake", tmp_path / "missing.gltf", "-o", out], dict(scene=str(tmp_path / "missing.gltf"))),
             (["bake", SAMPLE, "-o", out, "--sky", "overcast"], dict(scene=str(SAMPLE), sky="overcast")),
             (["bake", SAMPLE, "-o", out, "--max-memory", "1K"], dict(scene=str(SAMPLE), max_memory="1K")),
             (["bake", SAMPLE, "-o", out, "--bounce-cache", "maybe"], dict(scene=str(SAMPLE), bounce_cache="maybe"))]
    for args, kwargs in cases:
        code, err = cli_failure(*args)
        scene = kwargs.pop("scene")
        with pytest.raises(overcast.Error) as info:
            overcast.bake(scene, str(out), **kwargs)
        assert info.value.exit_code == code, (args, str(info.value))
        assert not out.exists()


def test_a_bad_budget_is_the_cli_error(baked):
    code, err = cli_failure("audit", baked, "--budget", "ps5")
    with pytest.raises(overcast.Error) as info:
        overcast.audit(str(baked), budget="ps5")
    assert info.value.exit_code == code == 2
    assert str(info.value) in err
