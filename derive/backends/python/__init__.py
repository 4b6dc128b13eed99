"""The Python backend: one numpy module per robot, batched over leading axes."""
