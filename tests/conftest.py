"""Shared test configuration: a private kernel cache per test session, a docs-page runner."""

import os
import re
import tempfile
from pathlib import Path

import pytest

if "PFAFFIAN_CACHE_DIR" not in os.environ:  # removed when the test session's process exits
    _CACHE = tempfile.TemporaryDirectory(prefix="pfaffian-test-cache-")
    os.environ["PFAFFIAN_CACHE_DIR"] = _CACHE.name


#: A fenced python block of a docs page, with an optional name: ```python name=reduce
PYTHON_BLOCK = re.compile(r"```python(?: name=([\w-]+))?\n(.*?)```", flags=re.DOTALL)


def markdown_blocks(page):
    """The page's python blocks in order, as (name or None, source) pairs."""
    return [(m.group(1), m.group(2)) for m in PYTHON_BLOCK.finditer(Path(page).read_text())]


def _run_markdown(page):
    """Execute a page's ```python blocks in order in one namespace; returns the namespace."""
    page = Path(page)
    blocks = [source for _, source in markdown_blocks(page)]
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


@pytest.fixture
def named_blocks():
    """``named_blocks(page)`` → {name: source} of the page's named python blocks."""

    def named(page):
        return {name: source for name, source in markdown_blocks(page) if name}

    return named
