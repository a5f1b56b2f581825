"""Builds the Python package smg with CMake (pyproject.toml declares the rest).

build_ext configures the project with -DSMG_BUILD_PYTHON=ON for the Python that runs it, builds
only the module's target (smg_python, which builds the library it links) and copies the module
into the package; the package's Python files come from python/smg. Offline, from Debian's
python3-setuptools, python3-wheel and python3-pybind11:

    pip install --no-build-isolation .
    python3 -m build --no-isolation --wheel

Environment:
  SMG_CMAKE_BUILD_DIR  a CMake build directory to use (default: build/pip-<python tag> in the tree).
                       One configured already (e.g. ./build, with SMG_BUILD_PYTHON=ON) is only built
                       (its module target), not reconfigured: an install right after the usual build
                       compiles nothing.
  SMG_CMAKE_ARGS       more configure arguments (split on spaces), e.g. -DCMAKE_BUILD_TYPE=Debug.
  CMAKE_BUILD_PARALLEL_LEVEL  jobs of the build (default: the machine's cores).
ccache is used as the compiler launcher when it is installed.
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version():
    """The version in CMakeLists.txt's project(smg VERSION x.y.z ...): one declaration."""
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(\s*smg\s+VERSION\s+([0-9][0-9.]*)", text).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = Path(os.environ.get("SMG_CMAKE_BUILD_DIR") or ROOT / "build" / f"pip-{sys.implementation.cache_tag}")
        build_dir = build_dir.resolve()
        if not (build_dir / "CMakeCache.txt").is_file():
            self.configure(build_dir)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "smg_python", "-j", jobs], check=True)
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        module = build_dir / "python" / "smg" / f"_smg{suffix}"
        if not module.is_file():
            found = sorted(p.name for p in (build_dir / "python" / "smg").glob("_smg*"))
            raise RuntimeError(f"{build_dir} built {found}, not _smg{suffix} for {sys.executable}: it was configured "
                               f"for another Python (set SMG_CMAKE_BUILD_DIR to another directory)")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(module, target)

    @staticmethod
    def configure(build_dir):
        args = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release", "-DSMG_BUILD_PYTHON=ON",
                "-DSMG_BUILD_TESTS=OFF", "-DSMG_BUILD_BENCH=OFF", f"-DPython3_EXECUTABLE={sys.executable}"]
        try:
            import pybind11  # python3-pybind11; else CMake finds pybind11-dev's config itself
            args.append(f"-Dpybind11_DIR={pybind11.get_cmake_dir()}")
        except ImportError:
            pass
        if shutil.which("ccache"):
            args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        args += os.environ.get("SMG_CMAKE_ARGS", "").split()
        subprocess.run(args, check=True)

    def run(self):
        # Build directories in the tree share ccache's entries with ./build (paths made relative).
        os.environ.setdefault("CCACHE_BASEDIR", str(ROOT))
        super().run()


setup(
    version=project_version(),
    ext_modules=[CMakeExtension("smg._smg")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": str(Path("build") / "setuptools")}},
)
