"""pfaffian.control."""
