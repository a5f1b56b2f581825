"""`cmake --install` puts the package into the platform's site/dist-packages directory under the
prefix, where Python finds it (for the default prefix /usr/local, without PYTHONPATH)."""

import os
import re
import subprocess
import sys

from conftest import BUILD, ROOT


def install_dir():
    cache = (BUILD / "CMakeCache.txt").read_text()
    return re.search(r"^SMG_PYTHON_INSTALL_DIR:STRING=(.*)$", cache, flags=re.M).group(1)


def test_the_installed_package_imports_and_solves(tmp_path):
    subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(tmp_path)], check=True, capture_output=True)
    site = tmp_path / install_dir()
    assert (site / "smg" / "__init__.py").is_file()
    code = ("import smg; s = smg.load_scenario('scenarios/example2_50_users.toml'); "
            "print(smg.__file__); print(smg.solve(s).ne_gap)")
    env = dict(os.environ, PYTHONPATH=str(site))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, check=True)
    file, gap = done.stdout.split()
    assert file == str(site / "smg" / "__init__.py") and gap == "0.0"


def test_the_install_directory_is_on_pythons_path_for_the_default_prefix():
    assert os.path.join("/usr/local", install_dir()) in sys.path or os.path.join(sys.prefix, install_dir()) in sys.path
