"""One self-contained HTML page: sections of text, tables and interactive figures, with
plotly.js, the figures' data and every image inlined, so the file opens anywhere (from a mail
attachment, without a network).

A :class:`Page` collects sections (HTML fragments) and Plotly figure dicts
(:mod:`bhadyn.plot.interactive`); :meth:`Page.render` writes the page: a table of contents,
the sections, a footer (:class:`Footer`: the bhadyn version, the model hash, the command that
made the results and the page) and one script that draws every figure. When all figures are
drawn, the page sets ``data-rendered="true"`` on its ``<body>`` (and ``data-render-ms``, the
drawing time in ms), which the browser test waits for.
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib.resources import files
from typing import Any

from bhadyn.plot import STATE_COLOURS
from bhadyn.version import __version__

__all__ = [
    "Cell",
    "Footer",
    "Page",
    "PlotlyMissing",
    "counted",
    "details",
    "esc",
    "image_tag",
    "number",
    "plotly_js",
    "state_cell",
    "table",
]


class PlotlyMissing(RuntimeError):
    """plotly (whose plotly.js the page inlines) is not installed."""


def plotly_js() -> str:
    """The minified plotly.js shipped inside the ``plotly`` Python package (about 5 MB)."""
    try:
        source = files("plotly") / "package_data" / "plotly.min.js"
        text = source.read_text(encoding="utf-8")
    except (ModuleNotFoundError, FileNotFoundError, OSError):
        raise PlotlyMissing(
            "HTML reports need plotly (its plotly.js is inlined): pip install plotly"
        ) from None
    return text.replace("</script", "<\\/script")


def counted(count: int, noun: str) -> str:
    """``count`` and ``noun``, plural unless the count is 1: ``1 case``, ``13 cases``."""
    return f"{count} {noun if count == 1 else noun + 's'}"


def esc(text: Any) -> str:
    """``text`` as HTML-escaped text."""
    return html.escape(str(text), quote=True)


def number(value: Any, fmt: str = ".3f") -> str:
    """A table number: ``value`` formatted with ``fmt``, "—" where it is missing or not
    finite, and anything that is not a number as text."""
    if value is None:
        return "—"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if not math.isfinite(float(value)):
        return "—"
    return format(value, fmt)


@dataclass(frozen=True)
class Cell:
    """A table cell of raw HTML (already escaped) with an optional inline style."""

    html: str
    style: str = ""


def state_cell(state: str | None, *, failed: str | None = None) -> Cell:
    """A cell naming a motion state on its colour; a failed run (``failed``: why) or a
    missing state on no state's colour."""
    if failed is not None:
        return Cell(f"<span class='bad'>failed</span> <small>{esc(failed)}</small>")
    if not state:
        return Cell("<span class='none'>—</span>")
    colour = STATE_COLOURS.get(state, "#ccc")
    return Cell(f"<span class='chip' style='background:{colour}'></span>{esc(state)}")


def table(
    columns: Sequence[str], rows: Sequence[Sequence[Any]], *, caption: str = "", cls: str = ""
) -> str:
    """An HTML table: header ``columns``, one row per item of ``rows`` (a :class:`Cell` is
    inserted as is, anything else escaped as text)."""
    head = "".join(f"<th>{esc(c)}</th>" for c in columns)
    body = []
    for row in rows:
        cells = []
        for value in row:
            if isinstance(value, Cell):
                style = f" style='{value.style}'" if value.style else ""
                cells.append(f"<td{style}>{value.html}</td>")
            else:
                cells.append(f"<td>{esc(value)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    return (
        f"<div class='tablewrap'><table class='{cls}'>{cap}<thead><tr>{head}</tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table></div>"
    )


def details(summary: str, body_html: str, *, open_: bool = False) -> str:
    """A collapsible block: ``summary`` (text) over ``body_html``."""
    return (
        f"<details{' open' if open_ else ''}><summary>{esc(summary)}</summary>{body_html}</details>"
    )


def image_tag(png: bytes, alt: str) -> str:
    """A PNG inlined as a ``data:`` URI."""
    data = base64.b64encode(png).decode("ascii")
    return f"<img alt='{esc(alt)}' src='data:image/png;base64,{data}'>"


@dataclass(frozen=True)
class Footer:
    """What made the page: the model hash(es) (SHA-256 of the resolved model), the command
    that made the results (when recorded) and the one that made the page."""

    model_hash: str = ""
    results_command: str = ""
    report_command: str = ""
    note: str = ""


_CSS = """
body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#222}
header{background:#1d3557;color:#fff;padding:14px 24px}header h1{margin:0;font-size:21px}
header p{margin:4px 0 0;opacity:.85}main{padding:8px 24px 24px;max-width:1500px}
nav{padding:8px 24px;background:#f1f3f5;font-size:13px}nav a{margin-right:14px}
h2{border-bottom:2px solid #1d3557;padding-bottom:3px;margin-top:28px}h3{margin:18px 0 6px}
.tablewrap{overflow-x:auto}table{border-collapse:collapse;margin:6px 0 12px;font-size:13px}
th,td{border:1px solid #ccd;padding:3px 7px;text-align:right;vertical-align:top}
th{background:#e9ecef;position:sticky;top:0}td:first-child,th:first-child{text-align:left}
caption{text-align:left;font-weight:600;padding:4px 0}
.chip{display:inline-block;width:11px;height:11px;border-radius:2px;margin-right:5px;
border:1px solid #0003;vertical-align:-1px}.bad{color:#b00020;font-weight:600}.none{color:#888}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(330px,1fr));gap:10px}
.plot{min-height:200px;border:1px solid #e3e3e3;border-radius:4px;background:#fff}
pre{background:#f8f9fa;padding:8px;overflow:auto;font-size:12px;max-height:420px}
details{margin:6px 0}summary{cursor:pointer;font-weight:600}
footer{border-top:1px solid #ccc;margin-top:30px;padding:10px 24px;font-size:12px;color:#555}
code{background:#f1f3f5;padding:0 3px;border-radius:3px}.note{color:#555;font-size:13px}
img{max-width:100%}
"""

_SCRIPT = """
(function () {
  var figs = JSON.parse(document.getElementById("bhadyn-figures").textContent);
  var config = {responsive: true, displaylogo: false};
  var ids = Object.keys(figs), left = ids.length, t0 = performance.now();
  function done() {
    document.body.setAttribute("data-render-ms", String(Math.round(performance.now() - t0)));
    document.body.setAttribute("data-rendered", "true");
  }
  if (!left) { done(); return; }
  ids.forEach(function (id) {
    Plotly.newPlot(id, figs[id].data, figs[id].layout, config).then(function () {
      left -= 1; if (!left) { done(); }
    });
  });
})();
"""


@dataclass
class Page:
    """An HTML report in the making: its title, a subtitle, sections and figures."""

    title: str
    subtitle: str = ""
    sections: list[tuple[str, str, str]] = field(default_factory=list)
    figures: dict[str, dict[str, Any]] = field(default_factory=dict)

    def figure(self, fig: dict[str, Any], *, cls: str = "plot") -> str:
        """Register a Plotly figure dict; return the ``<div>`` it is drawn into."""
        fid = f"fig{len(self.figures) + 1}"
        self.figures[fid] = fig
        return f"<div id='{fid}' class='{cls}'></div>"

    def section(self, title: str, body_html: str) -> None:
        """Add a section (a heading in the table of contents) with ``body_html``."""
        anchor = f"s{len(self.sections) + 1}"
        self.sections.append((anchor, title, body_html))

    def render(self, footer: Footer) -> str:
        """The whole page as one string."""
        nav = "".join(f"<a href='#{a}'>{esc(t)}</a>" for a, t, _ in self.sections)
        body = "".join(
            f"<section id='{a}'><h2>{esc(t)}</h2>{b}</section>" for a, t, b in self.sections
        )
        data = json.dumps(self.figures, separators=(",", ":"), allow_nan=False)
        data = data.replace("</", "<\\/")
        foot = [f"bhadyn {esc(__version__)}"]
        if footer.model_hash:
            foot.append(f"model SHA-256 <code>{esc(footer.model_hash)}</code>")
        if footer.results_command:
            foot.append(f"results made by <code>{esc(footer.results_command)}</code>")
        if footer.report_command:
            foot.append(f"page made by <code>{esc(footer.report_command)}</code>")
        if footer.note:
            foot.append(esc(footer.note))
        return (
            "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<meta name='generator' content='bhadyn {esc(__version__)}'>"
            f"<title>{esc(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<header><h1>{esc(self.title)}</h1><p>{esc(self.subtitle)}</p></header>"
            f"<nav>{nav}</nav><main>{body}</main>"
            f"<footer>{' · '.join(foot)}</footer>"
            # the library last: the text shows while the browser compiles it
            f"<script>{plotly_js()}</script>"
            f"<script type='application/json' id='bhadyn-figures'>{data}</script>"
            f"<script>{_SCRIPT}</script></body></html>\n"
        )
