"""The Python examples of the README and docs/python.md run as written: every ```python block
that imports clamp (GPMP2's own script, which imports gpmp2, is only shown), in a scratch folder
where `data/` is the repository's."""

import re

import pytest

from conftest import REPO

DOCS = [REPO / "README.md", REPO / "docs" / "python.md"]


def blocks():
    found = []
    for doc in DOCS:
        text = doc.read_text()
        for n, match in enumerate(re.finditer(r"```python\n(.*?)```", text, re.S)):
            code = match.group(1)
            if "import clamp" in code and "gpmp2" not in code:
                found.append(pytest.param(code, id=f"{doc.name}-{n}"))
    return found


def test_the_docs_have_examples():
    assert len(blocks()) >= 3


@pytest.mark.parametrize("code", blocks())
def test_doc_example_runs(code, tmp_path, monkeypatch):
    (tmp_path / "data").symlink_to(REPO / "data")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "<doc>", "exec"), {})
