"""Exceptions raised by pendula.

Every invalid input raises a subclass of :class:`ValueError` whose message names the
parameter and the allowed range, so that callers can catch ``ValueError`` and the command
line can print one line.
"""

from __future__ import annotations

__all__ = ["PendulaError", "ParameterError", "ChainFileError", "TooLargeError"]


class PendulaError(ValueError):
    """Base class of every error pendula raises on bad input.

    ``core``: when set, the message without its remedies (which name API arguments), so
    that a command can append remedies in its own options."""

    core: str | None = None


class ParameterError(PendulaError):
    """A parameter is outside its allowed range.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it.
    allowed : str
        The allowed range, in words (``"> 0 and finite"``).
    got : object, optional
        The offending value, shown briefly.
    """

    def __init__(self, name: str, allowed: str, got: object = None, detail: str = "") -> None:
        self.name = name
        self.allowed = allowed
        self.got = got
        self.detail = detail
        msg = f"{name} must be {allowed}"
        if got is not None:
            text = repr(got)
            msg += f" (got {text if len(text) < 60 else text[:57] + '...'})"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)

    def renamed(self, name: str) -> ParameterError:
        """The same refusal naming the parameter ``name`` (e.g. ``"robust.seed"`` for a
        table's key)."""
        return ParameterError(name, self.allowed, self.got, self.detail)


class ChainFileError(PendulaError):
    """A chain file is missing, malformed or has unknown keys."""


class TooLargeError(PendulaError):
    """A request would need more memory than allowed."""
