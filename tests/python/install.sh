#!/usr/bin/env bash
# python.install: `cmake --install --component python` into a fresh prefix, then the system Python
# imports that package (not the build tree's) and uses it; and the default prefix's folder is one
# the system Python searches, so a plain `cmake --install` needs no PYTHONPATH.
# Usage: install.sh BUILD_DIR PYTHON INSTALL_SUBDIR WORK_DIR
set -euo pipefail
build=$1 python=$2 subdir=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --component python --prefix "$work/prefix" >/dev/null
site="$work/prefix/$subdir"
test -f "$site/overcast/__init__.py"
test -f "$site/overcast/__init__.pyi"
ls "$site"/overcast/_overcast*.so >/dev/null
cd "$work"
env -u PYTHONPATH "$python" - "$subdir" <<'PY'
import sys
subdir = sys.argv[1]
want = "/usr/local/" + subdir
assert want in sys.path, f"{want} is not on the system Python's path: {sys.path}"
PY
PYTHONPATH="$site" "$python" - "$site" <<'PY'
import sys, pydoc
import numpy as np
import overcast
site = sys.argv[1]
assert overcast.__file__.startswith(site), overcast.__file__
doc = pydoc.render_doc(overcast.bake, renderer=pydoc.plaintext)
assert "progress(phase, fraction)" in doc, doc
out = "installed.ovc"
sh = np.zeros((2, 9, 3), np.float32)
sh[:, 0, :] = 1.0  # uniform radiance L = Y00: irradiance pi * Y00 on any normal
overcast.convert(out, np.array([[0, 0, 0], [2, 0, 0]], np.float32), sh)
level = overcast.open(out)
e = level.sample(np.array([[1, 0, 0, 0, 1, 0]], np.float32), at="point")
assert e.shape == (1, 3) and np.allclose(e, np.pi * 0.28209479, rtol=0.01), e
print("installed overcast", overcast.__version__, "from", site)
PY
