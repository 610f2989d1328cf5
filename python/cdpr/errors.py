"""The exceptions cdpr raises on purpose. Every one is a :class:`CdprError`; the bad-input ones
are also ``ValueError`` (and a solver that did not converge is also a ``RuntimeError``), so that
``except ValueError`` keeps working. The core raises them by the kind of its error
(``CdprError::kind`` in Rust)."""

from __future__ import annotations

__all__ = ["CdprError", "InvalidInputError", "GeometryError", "InfeasibleError", "ConvergenceError", "HardwareError"]


class CdprError(Exception):
    """Base of every error that cdpr raises on purpose."""


class InvalidInputError(CdprError, ValueError):
    """Invalid input: a robot description, a file's content, an argument."""


class GeometryError(CdprError, ValueError):
    """The cable geometry is undefined at this pose (a cable through its anchor or inside its pulley)."""


class InfeasibleError(CdprError, ValueError):
    """No cable tensions within the limits produce the wrench."""


class ConvergenceError(CdprError, RuntimeError):
    """An iterative solver did not converge."""


class HardwareError(CdprError, RuntimeError):
    """A machine failed (a lost node, an axis error, a refused command); its drives were put in their
    safe state before this was raised."""
