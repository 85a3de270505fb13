"""Writers of an ``Animation``, one module a format: each takes what it needs (rate, first
frame, screen axes, valid samples, events) from the animation itself."""
