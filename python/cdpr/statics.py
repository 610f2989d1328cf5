"""Feasible cable tensions without a QP solver (implemented in the Rust core)."""

from __future__ import annotations

from ._core import METHODS, TensionResult, distribute_tensions

__all__ = ["METHODS", "TensionResult", "distribute_tensions"]
