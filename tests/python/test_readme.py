"""The README's Python example runs as shown and prints what the README says it prints."""

import re
import shutil
import subprocess
import sys

from conftest import SAMPLE, SOURCE


def test_the_readme_example_prints_what_the_readme_shows(tmp_path):
    readme = (SOURCE / "README.md").read_text()
    section = readme[readme.index("## Python and Blender"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    shown = re.search(r"```python\n.*?```\n\n```text\n(.*?)```", section, re.S).group(1)
    shutil.copy(SAMPLE, tmp_path / "box_on_ground.gltf")
    (tmp_path / "example.py").write_text(code)
    p = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout == shown
