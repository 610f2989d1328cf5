"""Exceptions raised by cdpr. All bad-input errors are ``ValueError`` subclasses."""

from ._core import ConvergenceError, GeometryError, InfeasibleError

__all__ = ["GeometryError", "ConvergenceError", "InfeasibleError"]
