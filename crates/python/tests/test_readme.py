"""The README's Python section runs as written, from the repository root."""

import re

import pytest

from conftest import REPO


def python_blocks():
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_section_has_its_examples():
    assert len(python_blocks()) == 3


@pytest.mark.parametrize("index", [0, 1, 2])
def test_readme_python_block(index, monkeypatch, capsys):
    pytest.importorskip("distributed")
    monkeypatch.chdir(REPO)
    exec(compile(python_blocks()[index], f"README.md python block {index}", "exec"), {})
