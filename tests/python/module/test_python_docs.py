"""Every ```python snippet of docs/python.md runs, in order, in one namespace
(from a folder holding configs/ and studies/, as the tutorial says)."""
import os
import re

from conftest import SRC


def snippets():
    text = (SRC / "docs" / "python.md").read_text()
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_every_snippet_of_docs_python_md_runs(tmp_path, monkeypatch):
    blocks = snippets()
    assert len(blocks) >= 8, len(blocks)
    for d in ("configs", "studies"):
        os.symlink(SRC / d, tmp_path / d)
    (tmp_path / "results").mkdir()
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for i, code in enumerate(blocks, 1):
        try:
            exec(compile(code, f"docs/python.md snippet {i}", "exec"), namespace)
        except Exception as e:
            raise AssertionError(f"docs/python.md snippet {i} failed:\n{code}") from e
    assert (tmp_path / "results" / "sweep.png").stat().st_size > 1000
    assert (tmp_path / "results" / "k50.h5").is_file()
    assert (tmp_path / "results" / "k50.html").stat().st_size > 100_000  # three.js inlined
    assert (tmp_path / "results" / "smoke.html").is_file()
