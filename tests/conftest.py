"""Shared test configuration: a private kernel cache per test session."""

import os
import tempfile

os.environ.setdefault("PFAFFIAN_CACHE_DIR", tempfile.mkdtemp(prefix="pfaffian-test-cache-"))
