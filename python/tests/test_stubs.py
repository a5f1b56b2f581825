"""The type stubs (python/smg/__init__.pyi with py.typed) name every public function, class and
attribute of the package, and mypy (Debian's) checks a program against them: the worked example
of docs/python.md passes, a wrong call does not."""

import ast
import inspect
import os
import re
import shutil
import subprocess

import pytest

from conftest import BUILD, ROOT

import smg

STUB = ROOT / "python" / "smg" / "__init__.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: {m.name for m in n.body if isinstance(m, (ast.FunctionDef, ast.AnnAssign)) and hasattr(m, "name")}
               | {m.target.id for m in n.body if isinstance(m, ast.AnnAssign)}
               for n in tree.body if isinstance(n, ast.ClassDef)}
    return functions, classes


def test_the_stubs_name_every_public_function_class_and_attribute():
    functions, classes = stub_names()
    for name in smg.__all__:
        obj = getattr(smg, name)
        if inspect.isclass(obj):
            assert name in classes, f"class {name} is not in the stubs"
            public = {a for a in dir(obj) if not a.startswith("_") and a not in dir(Exception)}
            missing = public - classes[name]
            assert not missing, f"{name}: {sorted(missing)} are not in the stubs"
        elif callable(obj):
            assert name in functions, f"{name}() is not in the stubs"
    for name in ("load_scenario", "parse_scenario", "compare"):
        assert name in functions


def test_the_stubs_give_the_jobs_their_keywords():
    tree = ast.parse(STUB.read_text())
    stubbed = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    for name in ("solve", "price", "learn", "evaluate", "run_report", "plan_report"):
        keywords = [a.arg for a in stubbed[name].args.kwonlyargs]
        assert keywords == [p.name for p in inspect.signature(getattr(smg, name)).parameters.values()
                            if p.kind == p.KEYWORD_ONLY], name


def mypy(tmp_path, code):
    if shutil.which("mypy") is None:
        pytest.fail("mypy is missing (Debian's mypy, scripts/setup.sh)")
    program = tmp_path / "program.py"
    program.write_text(code)
    config = tmp_path / "mypy.ini"  # pandas has no stubs in Debian: the program's own import of it is not smg's
    config.write_text("[mypy]\n[mypy-pandas.*]\nignore_missing_imports = True\n")
    env = dict(os.environ, MYPYPATH=str(BUILD / "python"))
    return subprocess.run(["mypy", "--config-file", str(config), "--no-incremental", "--cache-dir", str(tmp_path / "cache"), str(program)],
                          capture_output=True, text=True, env=env, cwd=ROOT)


def test_mypy_accepts_the_worked_example_and_catches_a_wrong_call(tmp_path):
    assert (BUILD / "python" / "smg" / "__init__.pyi").is_file() and (BUILD / "python" / "smg" / "py.typed").is_file()
    example = re.search(r"```python\n(.*?)```", (ROOT / "docs" / "python.md").read_text(), flags=re.S).group(1)
    done = mypy(tmp_path, example)
    assert done.returncode == 0, done.stdout + done.stderr
    done = mypy(tmp_path, "import smg\nsolution = smg.solve('scenarios/example2_50_users.toml')\n"
                          "solution.ne_gapp\n")
    assert done.returncode == 1
    assert 'Argument 1 to "solve" has incompatible type "str"' in done.stdout
    assert '"Solution" has no attribute "ne_gapp"' in done.stdout
