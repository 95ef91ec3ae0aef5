"""pfaffian.mechanics."""
