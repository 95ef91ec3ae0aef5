"""pfaffian.models."""
