"""Shared test configuration: a private kernel cache per test session, a docs-page runner."""

import os
import re
import tempfile
from pathlib import Path

import pytest

if "PFAFFIAN_CACHE_DIR" not in os.environ:  # removed when the test session's process exits
    _CACHE = tempfile.TemporaryDirectory(prefix="pfaffian-test-cache-")
    os.environ["PFAFFIAN_CACHE_DIR"] = _CACHE.name


def _run_markdown(page):
    """Execute a page's ```python blocks in order in one namespace; returns the namespace."""
    page = Path(page)
    blocks = re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.DOTALL)
    assert blocks, f"{page} has no python blocks"
    namespace: dict = {"__name__": "__docs__"}
    for block in blocks:
        exec(compile(block, str(page), "exec"), namespace)
    namespace["__blocks__"] = len(blocks)
    return namespace


@pytest.fixture
def run_markdown():
    """The runner of documentation pages whose code blocks are tests."""
    return _run_markdown
