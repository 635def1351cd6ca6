"""The Python blocks of docs/your-arm.md marked "runs as written" run as written from the
project's root, and print what their comments say."""

import contextlib
import io
import os
import re

import pytest

from .helpers import ROOT

MARK = "<!-- runs as written (tests/test_arm_docs.py) -->\n```python\n"
BLOCKS = re.findall(re.escape(MARK) + r"(.*?)```",
                    (ROOT / "docs" / "your-arm.md").read_text("utf-8"), re.S)


def test_the_walkthrough_has_its_blocks():
    assert len(BLOCKS) == 4


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_block_runs_and_prints_what_it_says(code, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "docs/your-arm.md", "exec"), {"__name__": "__docs__"})
    printed = out.getvalue().splitlines()
    said = [line.split("# ", 1)[1] for line in code.splitlines()
            if line.startswith("print(") and "# " in line]
    assert len(printed) == len(said)
    for got, comment in zip(printed, said, strict=True):
        # the comment starts with what is printed, up to a ": words" or " (" aside; "..."
        # stands for the entries it leaves out
        claim = re.split(r":\s+[A-Za-z]| \(", comment)[0]
        tokens = [t for t in re.split(r"[\s\[\]{},]+", claim) if t and t != "..."]
        assert tokens, comment
        assert all(t in got for t in tokens), (got, comment)
    assert os.getcwd() == str(ROOT)
