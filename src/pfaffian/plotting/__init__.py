"""pfaffian.plotting."""
