"""docs/python.md's walk-through, run block by block as a reader would, in a fresh folder."""

import os
import re

from conftest import BIN, SOURCE_DIR


def test_the_walk_through_of_docs_python_md_runs(tmp_path, monkeypatch, capsys):
    text = open(os.path.join(SOURCE_DIR, "docs", "python.md")).read()
    walk_through = text[text.index("## Walk-through"):]
    blocks = re.findall(r"```python\n(.*?)```", walk_through, re.S)
    assert len(blocks) >= 5
    # The repository's root as the reader's working folder; results/ of its own.
    for name in ("experiments", "python"):
        os.symlink(os.path.join(SOURCE_DIR, name), tmp_path / name)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("PATH", os.path.dirname(os.path.abspath(BIN)) + os.pathsep + os.environ["PATH"])
    namespace = {}
    for block in blocks:
        exec(compile(block, "docs/python.md", "exec"), namespace)
    assert (tmp_path / "results" / "fig6-short" / "trace.png").is_file()
    assert (tmp_path / "results" / "fig6-sweep" / "summary.csv").is_file()
    assert (tmp_path / "results" / "fig6-evaluate" / "estimators.csv").is_file()
    # The cost block of the API section, on the walk-through's run.
    cost = re.search(r"\*\*Cost\.\*\*.*?```python\n(.*?)```", text, re.S).group(1)
    exec(compile(cost, "docs/python.md", "exec"), namespace)
    assert "static_mass (Python)" in capsys.readouterr().out
