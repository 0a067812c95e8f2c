"""``SWEEP/report.html``: a sweep on one self-contained page.

The table (mean and range over seeds per configuration, the search's best
where a ``SWEEP/<configuration>.optimum.json`` from ``hexagait optimum --out``
sits beside it), the learning curves overlaid, each configuration's gait
diagram, links to the run reports, and the table again as markdown for
docs/results.md.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from hexagait.atomic import atomic_write_text
from hexagait.experiments.sweep import SUMMARY_COLUMNS, groups, read_rows, summary_rows
from hexagait.learning.rundir import REPORT_FILE, RunDir
from hexagait.viz.page import embedded_png, figure_html, gait_diagram_html, html_page
from hexagait.viz.style import save_figure, subplots
from hexagait.viz.text import summary_table as markdown_table

SWEEP_REPORT_FILE = REPORT_FILE  # a sweep's page is named as a run's


def _plot_learning_curves(sweep: Path, by_configuration: dict[str, list[dict]], path: Path) -> Path:
    figure, axes = subplots(figsize=(10, 4.5))
    for name, rows in by_configuration.items():
        curves = []
        for row in rows:
            metrics = RunDir(sweep / str(row["name"])).read_metrics(
                ("iteration", "greedy_speed_m_s")
            )
            tripod = float(row["tripod_speed_m_s"])
            curves.append((metrics["iteration"], metrics["greedy_speed_m_s"] / tripod))
        length = min(len(c[0]) for c in curves)
        mean = np.mean([c[1][:length] for c in curves], axis=0)
        axes.plot(curves[0][0][:length], mean, label=f"{name} ({len(curves)} seeds)")
    axes.axhline(1.0, color="0.4", linestyle="--", linewidth=1, label="healthy tripod")
    axes.set_xlabel("iteration")
    axes.set_ylabel("greedy gait speed / tripod (mean over seeds)")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=8)
    return save_figure(figure, path)


def _gait_diagram(sweep: Path, name: str, row: dict) -> str:
    evaluation = RunDir(sweep / str(row["name"])).load_evaluation()
    return gait_diagram_html(evaluation, f"{name}, seed {row['seed']}", f"{name}: gait diagram")


def _search_best(sweep: Path, name: str) -> str:
    path = sweep / f"{name}.optimum.json"
    if not path.is_file():
        return "-"
    found = json.loads(path.read_text(encoding="utf-8"))
    # Files written before the cycles moved under "best_by" held them at the top level.
    best = found["best_by"]["reward"] if "best_by" in found else found.get("reward")
    if not best:
        return "no safe cycle"
    return f"{best['speed_ratio']:.3f} ({best['walked']['heading_drift_deg']:+.1f} deg)"


def write_sweep_report(sweep_dir: str | Path) -> Path:
    """Write ``SWEEP/report.html`` from the sweep's rows and runs; return its path."""
    sweep = Path(sweep_dir)
    rows = read_rows(sweep)
    by_configuration = groups(rows)
    if not by_configuration:
        raise ValueError(f"{sweep} has no finished run yet")
    header = "".join(
        f"<th>{html.escape(c)}</th>" for c in (*SUMMARY_COLUMNS, "best by search", "runs")
    )
    body = ""
    for summary in summary_rows(rows):
        name = summary[0]
        pages = [(r, RunDir(sweep / str(r["name"])).report_path) for r in by_configuration[name]]
        links = " ".join(
            f"<a href='{html.escape(str(page.relative_to(sweep)))}'>seed {r['seed']}</a>"
            if page.is_file()
            else f"seed {r['seed']}"
            for r, page in pages
        )
        cells = "".join(f"<td>{html.escape(c)}</td>" for c in (*summary, _search_best(sweep, name)))
        body += f"<tr>{cells}<td>{links}</td></tr>"
    failed = [r for r in rows if r["status"] != "done"]
    failed_text = f"; {len(failed)} failed" if failed else ""
    diagrams = "".join(_gait_diagram(sweep, n, g[0]) for n, g in by_configuration.items())
    curves = figure_html(
        embedded_png(lambda path: _plot_learning_curves(sweep, by_configuration, path)),
        "Greedy gait speed against iterations, mean over seeds, per configuration",
    )
    body = f"""<h1>hexagait sweep <code>{html.escape(sweep.name)}</code></h1>
<p>{len(rows)} runs in {len(by_configuration)} configurations{failed_text}.
Mean (min to max) over the seeds; speed against the healthy robot's scripted
tripod, from s0, 120 transitions.</p>
<table><tr>{header}</tr>{body}</table>
<h2>Learning curves</h2>{curves}
<h2>Gait diagrams (first seed of each configuration)</h2>{diagrams}
<h2>The table as markdown (docs/results.md)</h2><pre>{html.escape(markdown_table(rows))}</pre>"""
    page = html_page(f"hexagait sweep {sweep.name}", body)
    return atomic_write_text(sweep / SWEEP_REPORT_FILE, page)
