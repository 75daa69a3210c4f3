"""The pip route of the Python package: setuptools drives the project's CMake build.

The extension sphns._sphns is built by CMake (target sphns_python, the same build as
`cmake --preset default`, without tests, tools or benchmarks) for the interpreter running pip,
and copied where setuptools packs it; the pure-Python files come from python/sphns.
Environment: SPHNS_BUILD_JOBS (default 2) parallel compile jobs.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def project_version() -> str:
    """The version of CMakeLists.txt's project() (the one sphns.__version__ reports)."""
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(sphns VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build),
            "-DCMAKE_BUILD_TYPE=Release",
            "-DSPHNS_BUILD_PYTHON=ON", "-DSPHNS_BUILD_TESTS=OFF",
            "-DSPHNS_BUILD_APPS=OFF", "-DSPHNS_BUILD_BENCH=OFF",
            f"-DPython3_EXECUTABLE={sys.executable}",
        ]  # fmt: skip
        if shutil.which("ninja") and not (build / "CMakeCache.txt").exists():
            configure += ["-G", "Ninja"]
        subprocess.run(configure, check=True)
        jobs = os.environ.get("SPHNS_BUILD_JOBS", "2")
        subprocess.run(
            ["cmake", "--build", str(build), "--target", "sphns_python", "-j", jobs], check=True
        )
        built = next((build / "python" / "sphns").glob("_sphns*"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(
    version=project_version(),
    packages=["sphns"],
    package_dir={"": "python"},
    package_data={"sphns": ["_sphns.pyi", "py.typed"]},
    ext_modules=[CMakeExtension("sphns._sphns")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
