"""The command line's terminal: plain printing, one-sentence errors, short option help."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import typer
from rich.console import Console
from rich.markup import escape

console = Console(highlight=False)
err_console = Console(stderr=True, highlight=False)

USAGE_ERROR = 2


def opt(help_text: str, *names: str) -> typer.models.OptionInfo:
    """An option with its help text (and flag names, where they differ from the parameter)."""
    return typer.Option(*names, help=help_text)


def say(text: str) -> None:
    """Print plain text: nothing in it is read as markup."""
    console.print(escape(text), soft_wrap=True)


@contextmanager
def user_errors(*parameters: str) -> Iterator[None]:
    """A bad input or unwritable path becomes one sentence on stderr and exit code 2.

    A library error that starts with one of the command's ``parameters``
    names its flag instead (``repeats`` -> ``--repeats``; ``epsilon_start=epsilon``
    -> ``--epsilon``).
    """
    try:
        yield
    except (ValueError, OSError) as exc:
        if isinstance(exc, OSError):
            message = f"cannot use {exc.filename}: {exc.strerror}"
        else:
            message = str(exc)
            for parameter in parameters:
                name, _, flag = parameter.partition("=")
                if message.startswith(f"{name} "):
                    message = "--" + (flag or name).replace("_", "-") + message[len(name) :]
                    break
        err_console.print(f"[bold red]error:[/] {escape(message)}", soft_wrap=True)
        raise typer.Exit(USAGE_ERROR) from None
