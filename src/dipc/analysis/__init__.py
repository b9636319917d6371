"""Analysis: closed-loop linearization, sliding dynamics, g2 map, metrics (pure functions)."""
