"""Old names kept for one release: each use warns with a ``DeprecationWarning`` naming the new one."""

from __future__ import annotations

import functools
import inspect
import warnings

from .errors import InvalidInputError


def _warn(old: str, new: str, stacklevel: int) -> None:
    warnings.warn(f"{old} is deprecated: use {new}", DeprecationWarning, stacklevel=stacklevel + 1)


def renamed_keyword(old: str, new: str):
    """A decorator: the function also takes its keyword ``new`` as ``old`` (with a warning);
    both at once is an ``InvalidInputError``."""

    def decorate(function):
        signature = inspect.signature(function)

        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            if old in kwargs:
                if new in kwargs or new in signature.bind_partial(*args).arguments:
                    raise InvalidInputError(f"{new}: given twice (as {new}= and the deprecated {old}=)")
                _warn(f"the keyword {old}=", f"{new}=", 2)
                kwargs[new] = kwargs.pop(old)
            return function(*args, **kwargs)

        return wrapper

    return decorate


def renamed_attribute(old: str, new: str) -> property:
    """A read-only property ``old`` that warns and returns the attribute ``new``."""

    def get(self):
        _warn(f"{type(self).__name__}.{old}", f".{new}", 2)
        return getattr(self, new)

    return property(get, doc=f"Deprecated alias of ``{new}``.")


def renamed_function(function, old: str):
    """``function`` under its old name ``old``, warning at each call."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        _warn(f"{old}()", f"{function.__name__}()", 2)
        return function(*args, **kwargs)

    wrapper.__name__ = wrapper.__qualname__ = old
    wrapper.__doc__ = f"Deprecated alias of :func:`{function.__name__}`."
    return wrapper


def renamed_field(old: str, new: str):
    """A class decorator for a dataclass whose field ``new`` was ``old``: the constructor takes
    ``old=`` and the attribute ``old`` reads ``new``, each with a warning."""

    def decorate(cls):
        cls.__init__ = renamed_keyword(old, new)(cls.__init__)
        setattr(cls, old, renamed_attribute(old, new))
        return cls

    return decorate
