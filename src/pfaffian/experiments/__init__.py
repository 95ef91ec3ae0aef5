"""pfaffian.experiments."""
