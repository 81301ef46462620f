#!/bin/sh
# ctest: `pip install --no-build-isolation .` into a fresh virtual environment (Debian's numpy
# and setuptools from the system site) gives a working triax; the module comes from this build
# tree (TRIAX_CMAKE_BUILD_DIR), so that the test costs no second build.
#   pip_install_test.sh PYTHON SOURCE_DIR BUILD_DIR WORK_DIR
set -eu
python=$1 source=$2 build=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
"$python" -m venv --system-site-packages "$work/venv"
cd "$work"
TRIAX_CMAKE_BUILD_DIR="$build" "$work/venv/bin/pip" install --quiet --no-build-isolation --no-index "$source"
"$work/venv/bin/python" - "$work/venv" <<'PY'
import importlib.resources, sys
import numpy as np
import triax, triax.fleet
venv = sys.argv[1]
assert triax.__file__.startswith(venv), f"triax imported from {triax.__file__}, not the venv {venv}"
d = np.random.default_rng(1).normal(size=(5000, 3))
cal = triax.calibrate_mag(40 * d / np.linalg.norm(d, axis=1, keepdims=True) + [10, -5, 3], method="li")
assert np.allclose(cal.b, [10, -5, 3], atol=1e-9), cal.b
status, out, _ = triax.run_command(["--version"])
assert status == 0 and out.strip() == triax.__version__, (status, out)
for package, name in (("triax", "py.typed"), ("triax", "__init__.pyi"), ("triax.fleet", "fleet.js")):
    assert (importlib.resources.files(package) / name).is_file(), f"{package}/{name} not installed"
print("pip-installed triax", triax.__version__, "works from", triax.__file__)
PY
