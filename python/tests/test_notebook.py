"""examples/study.ipynb (the study's Example 2 + 4 and the value of storage) runs from start to
end with Debian's Jupyter kernel (python3-nbclient, python3-ipykernel), against this build."""

import os

import pytest

from conftest import BUILD, ROOT

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")


def test_the_example_notebook_runs(monkeypatch):
    notebook = nbformat.read(ROOT / "examples" / "study.ipynb", as_version=4)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(BUILD / "python"), os.environ.get("PYTHONPATH")])))
    nbclient.NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    html = [o for o in outputs if o.output_type == "execute_result" and "text/html" in o.get("data", {})]
    assert html, "the results show as tables in Jupyter"
    assert any("image/png" in o.get("data", {}) for o in outputs), "the figures show"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "the batteries are worth" in text
