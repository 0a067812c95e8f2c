"""HTML pieces the report pages share: a figure embedded as a data URI, a key-value table."""

from __future__ import annotations

import base64
import html
import tempfile
from collections.abc import Callable
from pathlib import Path


def embedded_png(draw: Callable[[Path], Path]) -> str:
    """A figure drawn by ``draw(path)`` into a temporary PNG, as base64 for a data URI."""
    with tempfile.TemporaryDirectory() as tmp:
        return base64.b64encode(draw(Path(tmp) / "figure.png").read_bytes()).decode()


def figure_html(data: str, caption: str) -> str:
    """A base64 PNG as a captioned figure."""
    return (
        f"<figure><img alt='{html.escape(caption)}' src='data:image/png;base64,{data}'>"
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def key_table(rows: list[tuple[str, object]]) -> str:
    """Rows of (name, value) as a two-column table."""
    body = "".join(
        f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows
    )
    return f"<table>{body}</table>"
