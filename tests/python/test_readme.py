# The README's Python example, run as it is written: the first ```python block after
# "## Python", in a folder holding data/forest.exr; the cube it writes must read back as the
# CLI's OpenEXR cube.
import re
import shutil

import envmap

from conftest import SOURCE_DIR


def test_readme_python_example(tmp_path, monkeypatch, capsys):
    readme = (SOURCE_DIR / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", readme[readme.index("## Python"):], re.S)
    assert block, "README.md: no ```python block after '## Python'"
    (tmp_path / "data").mkdir()
    shutil.copy(SOURCE_DIR / "data" / "forest.exr", tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    exec(compile(block.group(1), "README.md", "exec"), {})
    cube = envmap.read("cube.exr")
    assert (cube.format, cube.layout, cube.grid, cube.size) == ("cube", "exr", "node", 128)
    assert "100%" in capsys.readouterr().out
