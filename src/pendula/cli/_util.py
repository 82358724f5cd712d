"""Helpers shared by the CLI commands (internal)."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

import typer

from ..core.errors import PendulaError

__all__ = ["fail", "handles_errors", "load", "print_json", "console"]

F = TypeVar("F", bound=Callable[..., Any])


def console() -> Any:
    from rich.console import Console

    return Console()


def fail(message: str) -> None:
    """Print a one-line error and exit with code 2."""
    print(f"pendula: error: {message}", file=sys.stderr)
    raise typer.Exit(code=2)


def handles_errors(func: F) -> F:
    """Turn pendula's input errors into a one-line message and exit code 2."""

    @wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except PendulaError as exc:
            fail(str(exc))
        except OSError as exc:
            fail(f"{exc.strerror or exc}: {getattr(exc, 'filename', '')}")

    return wrapper  # type: ignore[return-value]


def load(path: Path) -> Any:
    from ..model.io import load_chain

    return load_chain(path)


def print_json(data: Any) -> None:
    print(json.dumps(data, indent=2, default=float))
