# SPDX-License-Identifier: MIT
"""Builds the native part of the package: libattitude_host, the plugins and the `attitude` program, installed
with CMake into a staging folder and copied into attitude/_native/{lib,bin} of the package, where
attitude._capi and `python -m attitude` find them (no environment variable).

ATTITUDE_BUILD_DIR=<build> uses an existing CMake build folder of this repository (it is installed, not
rebuilt). Otherwise the repository around this folder is configured (Release, no tests, no benchmarks) in
python/build/cmake and built there. Needs cmake and the project's build dependencies (README.md).
"""

import glob
import os
import shutil
import subprocess
import sys
import tempfile

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


class NativeDistribution(Distribution):
    """The wheel holds native code: tag it for this platform and interpreter."""

    def has_ext_modules(self):
        return True


def _run(cmd):
    print(" ".join(cmd), flush=True)
    subprocess.check_call(cmd)


def _build_folder():
    given = os.environ.get("ATTITUDE_BUILD_DIR")
    if given:
        if not os.path.isfile(os.path.join(given, "CMakeCache.txt")):
            sys.exit("ATTITUDE_BUILD_DIR=%s: not a CMake build folder (no CMakeCache.txt)" % given)
        return given
    build = os.path.join(HERE, "build", "cmake")
    configure = ["cmake", "-S", REPO, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DATTITUDE_BUILD_TESTS=OFF",
                 "-DATTITUDE_BUILD_BENCHMARKS=OFF", "-DATTITUDE_WERROR=OFF"]
    if shutil.which("ninja"):
        configure += ["-G", "Ninja"]
    if not os.path.isfile(os.path.join(build, "CMakeCache.txt")):
        _run(configure)
    _run(["cmake", "--build", build, "-j", str(os.cpu_count() or 2)])
    return build


def _copy_native(dest):
    build = _build_folder()
    with tempfile.TemporaryDirectory() as stage:
        _run(["cmake", "--install", build, "--prefix", stage])
        libs = glob.glob(os.path.join(stage, "lib*", "**", "libattitude_host.so*"), recursive=True)
        if not libs:
            sys.exit("%s: the install has no libattitude_host.so" % build)
        lib_dir = os.path.dirname(sorted(libs, key=len)[0])
        plugins = os.path.join(lib_dir, "attitude", "plugins")
        os.makedirs(os.path.join(dest, "lib", "attitude", "plugins"), exist_ok=True)
        os.makedirs(os.path.join(dest, "bin"), exist_ok=True)
        for p in glob.glob(os.path.join(lib_dir, "libattitude_host.so*")):
            shutil.copy2(p, os.path.join(dest, "lib"), follow_symlinks=True)
        for p in glob.glob(os.path.join(plugins, "*.so")):
            shutil.copy2(p, os.path.join(dest, "lib", "attitude", "plugins"))
        for exe in ("attitude", "attitude-check-plugin"):
            src = os.path.join(stage, "bin", exe)
            if os.path.isfile(src):
                shutil.copy2(src, os.path.join(dest, "bin"))


class BuildPyWithNative(build_py):
    def run(self):
        super().run()
        _copy_native(os.path.join(self.build_lib, "attitude", "_native"))


setup(distclass=NativeDistribution, cmdclass={"build_py": BuildPyWithNative})
