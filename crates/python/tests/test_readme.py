"""The README's Python section runs as written: each block as a script of its own
(`python block.py` from the repository root, a fresh interpreter, `__name__ == "__main__"`),
as a reader pastes it into a file (issue 31, item 15: the Dask block passed inside pytest and
failed as a script without its `if __name__ == "__main__":`)."""

import re
import subprocess
import sys

import pytest

from conftest import REPO


def python_blocks():
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_section_has_its_examples():
    assert len(python_blocks()) == 4


@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_readme_python_block_as_a_script(index, tmp_path):
    pytest.importorskip("distributed")
    script = tmp_path / f"readme_block_{index}.py"
    script.write_text(python_blocks()[index])
    run = subprocess.run([sys.executable, str(script)], cwd=REPO, capture_output=True,
                         text=True, timeout=600)
    assert run.returncode == 0, f"README python block {index}:\n{run.stdout}\n{run.stderr}"
