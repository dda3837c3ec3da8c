"""The ``bhadyn`` command line."""

from bhadyn.cli.app import app, main

__all__ = ["app", "main"]
