"""The `triax` package's compiled module, built by the project's CMake (pyproject.toml has the
rest). TRIAX_CMAKE_BUILD_DIR names a build tree configured already: only its module target is
built there, its options untouched; otherwise a tree of its own under build/python-package."""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        tree = os.environ.get("TRIAX_CMAKE_BUILD_DIR")
        if not tree:
            tree = os.path.join(ROOT, "build", "python-package", "cmake")
            subprocess.run(["cmake", "-S", ROOT, "-B", tree, "-DCMAKE_BUILD_TYPE=Release", "-DTRIAX_BUILD_TESTS=OFF",
                            "-DTRIAX_BUILD_BENCHMARKS=OFF", "-DTRIAX_PYTHON=ON",
                            f"-DPython3_EXECUTABLE={sys.executable}"], check=True)
        subprocess.run(["cmake", "--build", tree, "--target", "_triax", "-j", str(os.cpu_count() or 1)], check=True)
        built = os.path.join(tree, "python", "triax")
        module = next((f for f in os.listdir(built) if f.startswith("_triax") and f.endswith(".so")), None)
        if module is None:
            raise RuntimeError(f"{built}: cmake built no _triax module")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(built, module), target)


setup(ext_modules=[CMakeExtension("triax._triax")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": os.path.join("build", "python-package")},
               "egg_info": {"egg_base": os.path.join("build", "python-package")}})
