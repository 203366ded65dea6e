"""docs/python.md runs: its python blocks, in order, in one namespace."""

import contextlib
import io
import pathlib
import re

import pytest

pytest.importorskip("cgdem")

DOC = pathlib.Path(__file__).parents[2] / "docs" / "python.md"


def test_the_tutorial_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) >= 3
    namespace = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for k, code in enumerate(blocks):
            exec(compile(code, f"{DOC.name} block {k + 1}", "exec"), namespace)
    text = out.getvalue()
    print(text)
    assert "refused: --set sample.phi=0.9" in text
    assert "completed at strain" in text
    assert "figure True" in text
