"""One PNG page of a report's main figures (for a README or a ticket), without a browser.

The figures already written by :func:`rotor_twin.report.write_report` are scaled to a common
column width and pasted two per row under a header that names the scenario, the model and the
software, like a screenshot of the HTML page; the page is palette-quantised so that it stays
small (under 300 KB for the default 1400 px wide page).
"""
from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from PIL import Image

from rotor_twin.report.style import new_figure, png_bytes, styled

#: rows of the page (figures not drawn are left out; an emptied row disappears)
DEFAULT_ROWS: tuple[tuple[str, ...], ...] = (("traces", "poincare"), ("spectrum", "regime"),
                                             ("orbits", "waterfall"))


def _header_image(lines: list[str], width: int) -> Any:
    with styled():
        fig = new_figure(width=width / 100.0, height=0.28 * len(lines) + 0.25)
        fig.set_layout_engine(None)
        for i, text in enumerate(lines):
            fig.text(0.01, 1.0 - (0.2 + 0.28 * i) / (0.28 * len(lines) + 0.25), text,
                     fontsize=13 if i == 0 else 9, fontweight="bold" if i == 0 else "normal",
                     va="top", color="#222222" if i == 0 else "#555555")
    return Image.open(io.BytesIO(png_bytes(fig, dpi=100))).convert("RGB")


def report_screenshot(result: Any, out: str | Path, *,
                      rows: tuple[tuple[str, ...], ...] = DEFAULT_ROWS, width: int = 1400,
                      colors: int = 256) -> Path:
    """Compose the figures of a :class:`~rotor_twin.report.html.ReportResult` into ``out``.

    ``rows``: figure keys per row; the figures of a row are scaled to one height so that the
    row fills ``width`` pixels. Figures that were not drawn are skipped. ``colors``: palette
    size of the quantised PNG.
    """
    laid = [[result.figures[k] for k in r if k in result.figures] for r in rows]
    laid = [r for r in laid if r]
    if not laid:
        raise ValueError("result: the report has none of the figures "
                         + ", ".join(k for r in rows for k in r))
    tiles: list[list[Any]] = []
    for r in laid:
        ims = [Image.open(p).convert("RGB") for p in r]
        height = width / sum(im.width / im.height for im in ims)
        tiles.append([im.resize((max(1, int(round(im.width * height / im.height))),
                                 max(1, int(round(height)))), Image.Resampling.LANCZOS)
                      for im in ims])
    h = result.header
    head = _header_image([
        f"rotor-twin report: {h.get('scenario', '')}",
        f"model {h.get('model', '')} — {h.get('paper', '')}"[:170],
        f"bag {h.get('bag', '')}; recorded with {h.get('recorded_with', '') or '?'}; "
        f"report by {h.get('report_software', '')}",
    ], width)
    total = head.height + sum(r[0].height for r in tiles)
    page = Image.new("RGB", (width, total), "white")
    page.paste(head, (0, 0))
    y = head.height
    for r in tiles:
        x = 0
        for t in r:
            page.paste(t, (x, y))
            x += t.width
        y += r[0].height
    q = page.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    o = Path(out)
    o.parent.mkdir(parents=True, exist_ok=True)
    q.save(o, format="PNG", optimize=True)
    return o


def shrink_png(path: str | Path, colors: int = 192) -> Path:
    """Palette-quantise a PNG in place (figures are flat colours: the look is kept)."""
    p = Path(path)
    im = Image.open(p).convert("RGB")
    im.quantize(colors=colors, method=Image.Quantize.MEDIANCUT,
                dither=Image.Dither.NONE).save(p, format="PNG", optimize=True)
    return p


__all__ = ["DEFAULT_ROWS", "report_screenshot", "shrink_png"]
