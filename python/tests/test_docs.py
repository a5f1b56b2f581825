"""The worked example of docs/python.md runs as written (from the repository's top folder)."""

import re

from conftest import ROOT


def test_the_worked_example_runs(monkeypatch, capsys):
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.M | re.S)
    assert len(blocks) == 1, "docs/python.md should have one python block, the worked example"
    monkeypatch.chdir(ROOT)
    exec(compile(blocks[0], "docs/python.md", "exec"), {"__name__": "docs_python"})
    out = capsys.readouterr().out
    assert "iterations=: value 0 is not allowed, must be ≥ 1" in out
