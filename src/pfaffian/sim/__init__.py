"""pfaffian.sim."""
