"""Text that reaches a terminal: names and file contents echoed by the CLI and in messages."""

from __future__ import annotations


def printable(text: object) -> str:
    """``text`` with every non-printable character (control characters such as ESC or BEL,
    newlines, other invisible code points) escaped as Python does (``\\x1b``, ``\\n``), so that
    a robot name or a line of a file cannot move the cursor, retitle the terminal or forge a
    line of output. Printable text is unchanged."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
