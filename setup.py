"""Builds the `ommpc` Python package with CMake (docs/python.md, "Installation").

The extension `ommpc._ommpc` is the CMake target `_ommpc` of python/CMakeLists.txt, built in
build-pip/cmake (Release, without tests, benchmarks or the command line) for the interpreter
that runs this script; the pure-Python files come from python/ommpc/. OMMPC_CMAKE_BUILD_DIR=DIR
reuses an existing CMake build directory configured with OMMPC_BUILD_PYTHON=ON instead.
"""

import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
BUILD_BASE = os.path.join(ROOT, "build-pip")


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.environ.get("OMMPC_CMAKE_BUILD_DIR")
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 2)
        if not build:
            build = os.path.join(BUILD_BASE, "cmake")
            subprocess.check_call(
                [
                    "cmake",
                    "-S", ROOT,
                    "-B", build,
                    "-DCMAKE_BUILD_TYPE=Release",
                    "-DOMMPC_BUILD_TESTS=OFF",
                    "-DOMMPC_BUILD_BENCH=OFF",
                    "-DOMMPC_BUILD_APPS=OFF",
                    "-DOMMPC_BUILD_PYTHON=ON",
                    f"-DOMMPC_PYTHON={sys.executable}",
                ]
            )
        subprocess.check_call(["cmake", "--build", build, "--target", "_ommpc", "-j", jobs])
        built = glob.glob(os.path.join(build, "python", "ommpc", "_ommpc*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one _ommpc extension in {build}/python/ommpc, found {built}")
        dest = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        shutil.copyfile(built[0], dest)


os.makedirs(BUILD_BASE, exist_ok=True)
setup(
    packages=["ommpc"],
    package_dir={"ommpc": "python/ommpc"},
    package_data={"ommpc": ["*.pyi", "py.typed"]},
    ext_modules=[CMakeExtension("ommpc._ommpc")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    # setuptools' work directories under build-pip/ (build/ is the CMake build of the README)
    options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}},
)
