"""smg is a standard Python package: `pip install --no-build-isolation .` (pyproject.toml, whose
setup.py drives the CMake build) installs it into a fresh venv, where it imports, solves and
knows its version; `python3 -m build --no-isolation --wheel` makes a wheel of it. Both reuse
the tests' build directory (SMG_CMAKE_BUILD_DIR), so that nothing is compiled twice."""

import os
import subprocess
import sys
import zipfile

from conftest import BUILD, ROOT

import smg


def package_env():
    env = dict(os.environ, SMG_CMAKE_BUILD_DIR=str(BUILD), PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("PYTHONPATH", None)  # the venv's own smg, not the build tree's
    return env


def test_pip_installs_it_into_a_fresh_venv_where_it_imports_and_solves(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)], check=True)
    python = venv / "bin" / "python"
    done = subprocess.run([python, "-m", "pip", "install", "--no-build-isolation", str(ROOT)], capture_output=True,
                          text=True, env=package_env(), cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    code = ("import importlib.metadata, pickle, smg; "
            "s = smg.load_scenario('scenarios/example2_50_users.toml'); sol = smg.solve(s); "
            "print(smg.__file__); print(importlib.metadata.version('smg'), smg.__version__); "
            "print(sol.ne_gap, sol.indicators()['peak_demand'], pickle.loads(pickle.dumps(s)).users)")
    run = subprocess.run([python, "-c", code], capture_output=True, text=True, env=package_env(), cwd=ROOT)
    assert run.returncode == 0, run.stderr
    file, versions, numbers = run.stdout.splitlines()
    assert file.startswith(str(venv)), file  # the installed package, not the tree's
    metadata_version, module_version = versions.split()
    assert metadata_version == module_version == smg.__version__
    gap, peak, users = numbers.split()
    assert float(gap) == 0 and float(peak) == smg.solve(smg.load_scenario(ROOT / "scenarios/example2_50_users.toml")
                                                        ).indicators()["peak_demand"] and users == "50"


def test_build_makes_a_wheel_with_the_module_the_python_files_and_the_stubs(tmp_path):
    done = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--wheel", "--outdir", str(tmp_path),
                           str(ROOT)], capture_output=True, text=True, env=package_env(), cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    (wheel,) = tmp_path.glob("smg-*.whl")
    assert wheel.name.startswith(f"smg-{smg.__version__}-cp{sys.version_info.major}{sys.version_info.minor}-")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"smg/__init__.py", "smg/plots.py", "smg/py.typed", "smg/__init__.pyi"} <= names
    assert any(n.startswith("smg/_smg.") and n.endswith(".so") for n in names)
    metadata = zipfile.ZipFile(wheel).read(f"smg-{smg.__version__}.dist-info/METADATA").decode()
    assert "Name: smg" in metadata and "Requires-Dist: numpy" in metadata
