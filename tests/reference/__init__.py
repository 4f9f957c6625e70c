"""Independent reference implementations of the planners, in plain Python, written from
their docstrings: what the tests compare the planners' counts and paths with."""
