"""pfaffian.analysis."""
