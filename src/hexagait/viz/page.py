"""HTML pieces the report pages share: a figure embedded as a data URI, a key-value table,
a run's gait diagram."""

from __future__ import annotations

import base64
import html
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hexagait.viz.figures import plot_gait_diagram, sensed_feet

_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: {width_px}px; margin: 2em auto;
  color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}
th, td {{ text-align: left; padding: 0.25em 0.6em; border-bottom: 1px solid #ddd; }}
figure {{ margin: 1.5em 0; }} img {{ max-width: 100%; }}
figcaption {{ color: #555; font-size: 0.9em; }}
pre {{ background: #f4f4f4; padding: 0.6em; overflow-x: auto; }}
{style}
</style>
<script>
// Marks whether every figure decoded: read by the tests through headless Chromium.
window.addEventListener("load", () => {{
  const ok = [...document.images].every(i => i.complete && i.naturalWidth > 0);
  document.body.dataset.images = ok ? "loaded" : "broken";
}});
</script></head><body>
{body}
</body></html>
"""


def html_page(title: str, body: str, width_px: int = 1200, style: str = "") -> str:
    """A self-contained page: the shared style (and ``style``, CSS), the images-loaded
    mark, ``body`` (HTML)."""
    return _PAGE.format(title=html.escape(title), width_px=width_px, body=body, style=style)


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


def gait_diagram_html(
    evaluation: dict[str, Any], title: str, caption: str, transitions: int = 32
) -> str:
    """The gait diagram of an evaluation's learned walk (its first ``transitions``)."""
    walk = evaluation["learned"]["trajectory"]
    data = embedded_png(
        lambda path: plot_gait_diagram(
            sensed_feet(walk)[:transitions],
            evaluation["transition_s"],
            path,
            title=title,
            slip_m=walk.get("foot_slip_m"),
        )
    )
    return figure_html(data, caption)
