"""Warnings and errors shared by every room of the package (the bottom layer)."""

from __future__ import annotations

__all__ = ["BhadynWarning"]


class BhadynWarning(UserWarning):
    """Warnings issued by bhadyn (turned into errors in the test suite)."""
