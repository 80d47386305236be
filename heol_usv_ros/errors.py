"""Exceptions the command line turns into one line and exit code 2 (no heavy imports)."""


class BagError(Exception):
    """The bag cannot be used: unreadable, truncated, or missing a needed topic."""
