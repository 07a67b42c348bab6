"""A chart of the lab as files a student takes away: CSV (a header row with units, then the samples) and PNG.

viser 1.1.1 cannot run JavaScript in the page nor read its uPlot canvas back, so the PNG is drawn on the server
from the same data, with Pillow (installed with viser, through imageio): the axes, their grid and tick values,
the curves in their colours, the title and a legend. matplotlib is no dependency of the lab (only of the
benchmark extras), so it is not used.
"""
from __future__ import annotations

import csv
import io
import math
import re
import unicodedata
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

#: Size of an exported PNG (px) and its margins around the plotting area.
PNG_SIZE = (960, 540)
_MARGIN_LEFT, _MARGIN_RIGHT, _MARGIN_TOP, _MARGIN_BOTTOM = 90, 30, 50, 90
_GRID = (225, 228, 232)
_INK = (33, 37, 41)
_FONT_FILES = ("DejaVuSans.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "LiberationSans-Regular.ttf")
#: Letters of the course's symbols spelled out in file names ("q̇(t)" → "qd_t", "τ" → "tau").
_ASCII = {"\u0307": "d", "\u0308": "dd", "τ": "tau", "θ": "theta", "φ": "phi", "ω": "omega", "λ": "lambda"}


@dataclass(frozen=True)
class Chart:
    """What a chart shows: x (k,) and one curve per name (k,) each, their colours, the axis labels; ``points``:
    the samples drawn as dots (a scatter, such as a workspace section), not joined."""

    title: str
    x: np.ndarray
    curves: tuple[np.ndarray, ...]
    names: tuple[str, ...]
    colors: tuple[str, ...]
    x_label: str = "t (s)"
    y_label: str = ""
    points: bool = False


def file_stem(title: str) -> str:
    """An ASCII file name for a chart's title: "q̇(t)" → "qd_t", "Énergie" → "Energie"."""
    spelled = "".join(_ASCII.get(c, c) for c in unicodedata.normalize("NFD", title))
    ascii_only = spelled.encode("ascii", "ignore").decode()
    return re.sub(r"[^A-Za-z0-9]+", "_", ascii_only).strip("_") or "chart"


def column_header(name: str, unit: str) -> str:
    """A curve's CSV header with its unit: the name if it carries one ("x (m)"), else the name and the unit's
    parenthesised part ("q1" and "q (° | m)" → "q1 (° | m)") or the whole unit ("τ" and "N·m" → "τ (N·m)")."""
    if not unit or re.search(r"\s\([^()]*\)\s*$", name):   # "x (m)" carries its unit; "g(q)" does not
        return name
    inner = re.search(r"\(([^()]*)\)\s*$", unit)
    return f"{name} ({inner.group(1) if inner else unit})"


def chart_csv(chart: Chart) -> bytes:
    """The header row ("t (s)", each curve with its unit), then one row per sample (full precision)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([chart.x_label, *(column_header(n, chart.y_label) for n in chart.names)])
    for row in np.column_stack([chart.x, *chart.curves]) if len(chart.x) else ():
        writer.writerow([repr(float(v)) for v in row])
    return out.getvalue().encode("utf-8")


def nice_ticks(low: float, high: float, count: int = 6) -> np.ndarray:
    """Round tick values (1, 2 or 5 × 10^k apart) covering [low, high]."""
    if not high > low:
        low, high = low - 0.5, high + 0.5
    raw = (high - low) / max(count - 1, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw)
    return np.arange(math.floor(low / step), math.ceil(high / step) + 1) * step


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    for name in _FONT_FILES:
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            continue
    return ImageFont.load_default(size)


def _rgb(color: str) -> tuple[int, int, int]:
    value = color.lstrip("#")[:6]
    return (int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16)) if len(value) == 6 else _INK


def _ranges(chart: Chart) -> tuple[np.ndarray, np.ndarray]:
    """The x and y ticks: the data's extent rounded out (non-finite samples left out)."""
    x = chart.x[np.isfinite(chart.x)]
    ys = np.concatenate([c[np.isfinite(c)] for c in chart.curves]) if chart.curves else np.zeros(0)
    x_ticks = nice_ticks(float(x.min()), float(x.max())) if x.size else nice_ticks(0.0, 1.0)
    y_ticks = nice_ticks(float(ys.min()), float(ys.max())) if ys.size else nice_ticks(0.0, 1.0)
    return x_ticks, y_ticks


def _draw_axes(draw: ImageDraw.ImageDraw, chart: Chart, x_ticks: np.ndarray, y_ticks: np.ndarray,
               to_px: tuple) -> None:
    width, height = PNG_SIZE
    fx, fy = to_px
    font, small = _font(20), _font(15)
    left, top, right, bottom = _MARGIN_LEFT, _MARGIN_TOP, width - _MARGIN_RIGHT, height - _MARGIN_BOTTOM
    for v in x_ticks:
        draw.line([(fx(v), top), (fx(v), bottom)], fill=_GRID)
        draw.text((fx(v), bottom + 6), f"{v:.4g}", fill=_INK, font=small, anchor="mt")
    for v in y_ticks:
        draw.line([(left, fy(v)), (right, fy(v))], fill=_GRID)
        draw.text((left - 6, fy(v)), f"{v:.4g}", fill=_INK, font=small, anchor="rm")
    draw.rectangle([left, top, right, bottom], outline=_INK)
    draw.text((width / 2, 12), chart.title, fill=_INK, font=font, anchor="mt")
    draw.text(((left + right) / 2, bottom + 28), chart.x_label, fill=_INK, font=small, anchor="mt")
    draw.text((8, top - 24), chart.y_label, fill=_INK, font=small, anchor="lt")


def _draw_curves(draw: ImageDraw.ImageDraw, chart: Chart, to_px: tuple) -> None:
    fx, fy = to_px
    small = _font(15)
    legend_x, legend_y = _MARGIN_LEFT, PNG_SIZE[1] - 30
    for k, (curve, name) in enumerate(zip(chart.curves, chart.names)):
        color = _rgb(chart.colors[k % len(chart.colors)]) if chart.colors else _INK
        finite = np.isfinite(chart.x) & np.isfinite(curve)
        if chart.points:
            for i in np.flatnonzero(finite):
                px, py = fx(chart.x[i]), fy(curve[i])
                draw.ellipse([px - 2, py - 2, px + 2, py + 2], fill=color)
            finite = np.zeros_like(finite)
        # one polyline per run of finite samples (a gap stays a gap)
        for run in np.split(np.arange(len(curve)), np.flatnonzero(np.diff(finite.astype(int)) != 0) + 1):
            if len(run) > 1 and finite[run[0]]:
                draw.line([(fx(chart.x[i]), fy(curve[i])) for i in run], fill=color, width=2, joint="curve")
        draw.line([(legend_x, legend_y), (legend_x + 24, legend_y)], fill=color, width=3)
        draw.text((legend_x + 30, legend_y), name, fill=_INK, font=small, anchor="lm")
        legend_x += 46 + int(draw.textlength(name, font=small))


def chart_png(chart: Chart) -> bytes:
    """The chart drawn as a PNG of PNG_SIZE: grid, tick values, title, axis labels, curves and legend."""
    width, height = PNG_SIZE
    x_ticks, y_ticks = _ranges(chart)
    x0, x1, y0, y1 = float(x_ticks[0]), float(x_ticks[-1]), float(y_ticks[0]), float(y_ticks[-1])
    span_x, span_y = width - _MARGIN_LEFT - _MARGIN_RIGHT, height - _MARGIN_TOP - _MARGIN_BOTTOM

    def fx(v: float) -> float:
        return _MARGIN_LEFT + (float(v) - x0) / (x1 - x0) * span_x

    def fy(v: float) -> float:
        return _MARGIN_TOP + (y1 - float(v)) / (y1 - y0) * span_y

    image = Image.new("RGB", PNG_SIZE, "white")
    draw = ImageDraw.Draw(image)
    _draw_axes(draw, chart, x_ticks, y_ticks, (fx, fy))
    _draw_curves(draw, chart, (fx, fy))
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


def chart_of(title: str, data: Sequence[Any], series: Sequence[Mapping[str, Any]],
             axes: Sequence[Mapping[str, Any]] | None) -> Chart:
    """The :class:`Chart` a viser uPlot holds: ``data`` (x, then one array per curve), ``series`` (x first, then
    each curve's label and stroke), ``axes`` (x then y, their labels)."""
    arrays = [np.asarray(d, dtype=float) for d in data]
    labels = [str(s.get("label", f"y{k}")) for k, s in enumerate(series)]
    colors = tuple(str(s.get("stroke", "#212529")) for s in series[1:])
    axes = list(axes or ())
    x_label = str(axes[0].get("label", labels[0])) if axes else labels[0] if labels else "x"
    y_label = str(axes[1].get("label", "")) if len(axes) > 1 else ""
    return Chart(title, arrays[0], tuple(arrays[1:]), tuple(labels[1:len(arrays)]), colors, x_label, y_label)
