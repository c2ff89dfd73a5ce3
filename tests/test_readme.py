"""Every Python snippet in the README runs, and the README keeps its two commands."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README should hold a Python example"
    for block in blocks:
        exec(compile(block, str(README), "exec"), {})


def test_readme_has_the_two_fresh_machine_commands():
    text = README.read_text()
    assert "pip install . && agrifly plan --map map1" in text
    assert 'pip install ".[test]" && lint-imports && python -m pytest' in text  # as .ci/run: the layers, the tests


def test_docs_maps_table_matches_the_presets():
    from agrifly.terrain.presets import PRESETS

    text = (README.parent / "docs" / "maps.md").read_text()
    for name, (_, rows) in PRESETS.items():
        section = text.split(f"## {name}:")[1].split("##")[0]
        table = [line for line in section.splitlines() if line.startswith("| ") and line[2].isdigit()]
        parsed = [tuple(float(v) for v in line.strip("| ").split(" | ")) for line in table]
        assert parsed == [tuple(float(v) for v in r) for r in rows], name
