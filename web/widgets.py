"""The lab's shared widgets: panels are built from these and only wire them to model calls.

- :func:`set_value` assigns a GUI input's value (one place for viser's mistyped setter).
- :class:`JointSliders` the q_i sliders of a robot (° or m), with the one echo guard of the lab.
- :class:`Replay` the one animation loop: a bounded thread calling a frame function in real time.
- :class:`Plots` and :func:`line_series` uPlot charts of curves over time (x is not a date).
- :class:`MatrixDisplay` an HTML block of matrices and notes (``web.display.matrix_html`` / ``note_html``).
- :class:`StatusLine` a one-line message with a ``data-testid`` (what the UI tests read).
"""
from __future__ import annotations

import math
import threading
import time
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np
import viser
from viser import uplot

from web.chart_export import Chart, chart_csv, chart_of, chart_png, file_stem
from web.display import from_display, matrix_html, note_html, to_display

if TYPE_CHECKING:
    from web.session import LabSession

#: A slider whose value is this close (° or m) to the shown q is an echo, not a user's move.
SLIDER_ECHO = 1e-6
#: Slider resolution over a prismatic joint's range (a revolute joint moves by 0.5°).
SLIDER_STEPS = 720
#: Colours of successive curves of a chart.
CURVE_COLORS = ("#1c7ed6", "#e03131", "#2f9e44", "#f08c00", "#9c36b5", "#0c8599", "#5c940d", "#d6336c")
#: x is a time in seconds, not a date (uPlot's default).
TIME_SCALE: dict[str, uplot.Scale] = {"x": {"time": False}}
#: The same, y logarithmic: uPlot's arcsinh distribution, linear only below 1e-15 (where an exact 0 lands).
LOG_Y_SCALE: dict[str, uplot.Scale] = {**TIME_SCALE, "y": {"distr": 3, "log": 10}}


def set_value(handle: viser.GuiInputHandle[Any], value: object) -> None:
    """``handle.value = value``; runs the handle's ``on_update`` callbacks synchronously (viser's rule)."""
    handle.value = value  # type: ignore[misc]  # viser 1.1.1 types the property without its setter


def slider_label(i: int, prismatic: bool) -> str:
    """Label of the slider of joint i (1-based): "q1 (°)" or "q3 (m)"."""
    return f"q{i} ({'m' if prismatic else '°'})"


def slider_range(lower: float, upper: float, prismatic: bool) -> tuple[float, float, float]:
    """(min, max, step) of a joint's slider in the GUI's unit: the limits (rad or m) rounded to 0.1° or 1 mm, so
    the ends read "-160" and not "-159.998464", and a round step (0.5°; 1-2-5 × 10^k m, about 1/SLIDER_STEPS of
    the stroke) so a dragged value stays short (the session clips q into the exact limits)."""
    if not prismatic:
        return round(math.degrees(lower), 1), round(math.degrees(upper), 1), 0.5
    low, high = float(round(lower, 3)), float(round(upper, 3))
    span = max(high - low, 1e-3) / SLIDER_STEPS
    exponent = math.floor(math.log10(span))
    step = max(c * 10.0 ** exponent for c in (1.0, 2.0, 5.0) if c * 10.0 ** exponent <= span * (1 + 1e-9))
    return low, high, step


class JointSliders:
    """One slider per joint of the session's robot in a folder: a user's move sets q (``session.set_q``),
    :meth:`sync` copies q into the sliders. Revolute joints in degrees, prismatic in metres, within the limits.

    ``after_each(i, prismatic)`` adds widgets after slider i (0-based) in the folder; ``marks`` labels the ends.
    """

    def __init__(self, session: LabSession, tab: viser.GuiTabHandle, title: str, order: float, *,
                 marks: bool = False, after_each: Callable[[int, bool], None] | None = None) -> None:
        self.session = session
        self.syncing = False          # True while sync() writes q into the sliders: their callbacks are echoes
        gui = session.client.gui
        with tab:
            self.folder = gui.add_folder(title, order=order)
        self.sliders: list[viser.GuiSliderHandle[float]] = []
        robot = session.robot
        with self.folder:
            for i, (joint, lower, upper, value) in enumerate(zip(robot.joints, robot.q_lower, robot.q_upper,
                                                                 session.q)):
                self.sliders.append(self._add(gui, i, joint.is_prismatic, lower, upper, value, marks))
                if after_each is not None:
                    after_each(i, joint.is_prismatic)

    def _add(self, gui: viser.GuiApi, i: int, prismatic: bool, lower: float, upper: float, value: float,
             marks: bool) -> viser.GuiSliderHandle[float]:
        low, high, step = slider_range(lower, upper, prismatic)
        digits = 3 if prismatic else 0
        slider = gui.add_slider(
            slider_label(i + 1, prismatic), min=low, max=high, step=step,
            initial_value=float(np.clip(to_display(value, not prismatic), low, high)),
            marks=((low, f"{low:.{digits}f}"), (high, f"{high:.{digits}f}")) if marks else None,
        )
        slider.on_update(lambda _: self._moved(i, prismatic))
        return slider

    def _moved(self, index: int, prismatic: bool) -> None:
        if self.syncing:  # our own echo of a q set elsewhere
            return
        session = self.session
        with session.lock:
            if index >= len(self.sliders) or len(self.sliders) != session.robot.dof:
                return
            value = float(self.sliders[index].value)
            if abs(value - to_display(session.q[index], not prismatic)) <= SLIDER_ECHO:
                return
            q = session.q.copy()
            q[index] = from_display(value, not prismatic)
            session.set_q(q)

    def sync(self) -> None:
        """Show the session's q in the sliders (no callback of theirs sets q back)."""
        session = self.session
        self.syncing = True
        try:
            for slider, joint, value in zip(self.sliders, session.robot.joints, session.q):
                shown = to_display(value, not joint.is_prismatic)
                if abs(slider.value - shown) > SLIDER_ECHO:
                    set_value(slider, shown)
        finally:
            self.syncing = False

    def remove(self) -> None:
        """Remove the folder and its sliders (before building those of a new robot)."""
        self.folder.remove()
        self.sliders = []


#: Called once per frame of a replay with the time t (s) to show; returns False to end the replay.
FrameFunction = Callable[[float], "bool | None"]


class Replay:
    """The lab's one animation loop: a daemon thread calls ``frame(t)`` every ``period`` s of wall time.

    t runs from ``start_at`` to ``duration`` (s of the shown motion) at ``speed`` times real time; the loop is
    bounded (one pass), runs each frame under ``session.lock``, and ends at ``duration``, when ``frame``
    returns False or raises (the browser tab went away), on :meth:`stop`, on the next :meth:`start`, or when the
    GUI is rebuilt (``session.gui_generation`` changes: the rebuilt panel's Stop could not reach it).
    """

    def __init__(self, session: LabSession, period: float) -> None:
        self.session, self.period = session, period
        self._stop = threading.Event()
        self._stop.set()

    @property
    def playing(self) -> bool:
        """True while a replay runs."""
        return not self._stop.is_set()

    def stop(self) -> None:
        """End the running replay (it stops before its next frame)."""
        self._stop.set()

    def start(self, frame: FrameFunction, duration: float, *, start_at: float = 0.0, speed: float = 1.0,
              on_end: Callable[[], None] | None = None) -> None:
        """Stop any running replay and start one; ``on_end()`` runs when it reaches its end (not when stopped)."""
        self.stop()
        stop = self._stop = threading.Event()
        threading.Thread(target=self._run, args=(stop, frame, duration, start_at, speed, on_end),
                         daemon=True, name="replay").start()

    def _run(self, stop: threading.Event, frame: FrameFunction, duration: float, start_at: float, speed: float,
             on_end: Callable[[], None] | None) -> None:
        session, built = self.session, self.session.gui_generation
        t0 = time.monotonic()
        try:
            for _ in range(int(max(duration - start_at, 0.0) / speed / self.period) + 2):   # bounded: one pass
                now = min(start_at + (time.monotonic() - t0) * speed, duration)
                with session.lock:
                    if stop.is_set() or session.gui_generation != built:
                        return
                    if frame(now) is False:
                        return
                if now >= duration:
                    break
                stop.wait(self.period)
            if on_end is not None and not stop.is_set():
                on_end()
        except Exception:  # the browser tab went away
            return
        finally:
            stop.set()


def line_series(names: Sequence[str], colors: Sequence[str] = CURVE_COLORS,
                width: float | Sequence[float] = 2.0, x_label: str = "t (s)") -> tuple[uplot.Series, ...]:
    """uPlot series: the x series (``x_label``), then one line per name (colours cycled, one width or one each)."""
    widths = [float(width)] * len(names) if isinstance(width, (int, float)) else [float(w) for w in width]
    lines: list[uplot.Series] = [{"label": name, "stroke": colors[j % len(colors)], "width": w}
                                 for j, (name, w) in enumerate(zip(names, widths))]
    return ({"label": x_label}, *lines)


def switch_axis(t_f: float, switches: Sequence[float], color: str) -> uplot.Axis:
    """A top axis marking the switching times (s) as dashed lines, each labelled unless it crowds the previous."""
    span = max(t_f, 1e-9)
    shown: list[str] = []
    last = -np.inf
    for x in switches:
        shown.append(f"{x:.3g}" if x - last > 0.06 * span else "")
        last = x if shown[-1] else last
    return {"scale": "x", "side": 0, "splits": tuple(switches), "values": tuple(shown), "stroke": color,
            "grid": {"show": True, "stroke": color, "dash": (6, 4), "width": 1.5},
            "ticks": {"show": True, "stroke": color}}


#: Colour of the time cursor drawn on the charts during a replay.
CURSOR_COLOR = "#212529"


def cursor_axis(t_s: float) -> uplot.Axis:
    """A top axis whose one grid line marks the time t_s (s): the replay's cursor on a chart."""
    return {"scale": "x", "side": 0, "splits": (float(t_s),), "values": ("",), "stroke": CURSOR_COLOR,
            "grid": {"show": True, "stroke": CURSOR_COLOR, "width": 2.0}, "ticks": {"show": False}, "size": 4}


#: The files a chart's download row offers (the button's text is the file's extension).
DOWNLOADS = ("CSV", "PNG")
#: The download row sits just under its chart (its order is the chart's plus this).
DOWNLOAD_ORDER_STEP = 1e-4


def add_downloads(gui: viser.GuiApi, title: str, chart: Callable[[], Chart], *, order: float | None = None,
                  visible: bool = True, picture: Callable[[], Chart] | None = None) -> viser.GuiButtonGroupHandle:
    """A row "⤓ title [CSV] [PNG]": a click sends ``chart()`` (read at that moment) as a file to the browser tab
    that clicked (``web.chart_export``: a header row with units then the samples; or the chart drawn as a PNG,
    from ``picture()`` when given: e.g. a bar chart's outline while the CSV holds its bars' values)."""
    row = gui.add_button_group(f"⤓ {title}", DOWNLOADS, order=order, visible=visible)

    def clicked(event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        kind = row.value
        current = chart() if kind == "CSV" or picture is None else picture()
        content = chart_csv(current) if kind == "CSV" else chart_png(current)
        event.client.send_file_download(f"{file_stem(current.title)}.{kind.lower()}", content, save_immediately=True)

    row.on_click(clicked)
    return row


class Plots:
    """The uPlot charts a panel shows in its tab, replaced together (:meth:`clear` then :meth:`add`); each has a
    download row under it (:func:`add_downloads`: CSV and PNG of the data the chart holds when clicked)."""

    def __init__(self, gui: viser.GuiApi, tab: viser.GuiTabHandle) -> None:
        self.gui, self.tab = gui, tab
        self.handles: list[viser.GuiUplotHandle] = []
        self.downloads: list[viser.GuiButtonGroupHandle] = []
        self._axes: list[tuple[uplot.Axis, ...]] = []      # each chart's own axes, the cursor's added after
        #: The time (s) the cursor marks on every chart, None when it is not shown.
        self.cursor_at: float | None = None

    def add(self, title: str, t_s: np.ndarray, columns: Sequence[np.ndarray], names: Sequence[str], *,
            unit: str | None = None, extra_axes: Sequence[uplot.Axis] = (), colors: Sequence[str] = CURVE_COLORS,
            width: float | Sequence[float] = 2.0, legend: bool = True, height: int | None = None,
            aspect: float = 1.0, order: float | None = None, visible: bool = True,
            x_label: str = "t (s)", log_y: bool = False) -> viser.GuiUplotHandle:
        """A chart of ``columns`` (one curve each, named) over the times ``t_s`` (s); ``unit`` labels y (and
        ``x_label`` x, when x is not a time: e.g. an iteration count); ``log_y`` draws y on a logarithmic scale
        (an error falling over decades; 0 stays drawable)."""
        data = (np.asarray(t_s, dtype=float), *(np.asarray(c, dtype=float) for c in columns))
        axes: tuple[uplot.Axis, ...] | None = None
        if unit is not None:
            axes = ({"label": x_label}, {"label": unit}, *extra_axes)
        own_axes = axes if axes is not None else ({}, {})
        with self.tab:
            handle = self.gui.add_uplot(data, line_series(names, colors, width, x_label), title=title,
                                        scales=LOG_Y_SCALE if log_y else TIME_SCALE,
                                        axes=axes, legend={"show": True} if legend else None, height=height,
                                        aspect=aspect, order=order, visible=visible)
            self.downloads.append(add_downloads(
                self.gui, title, lambda: chart_of(title, handle.data, handle.series, own_axes),
                order=None if order is None else order + DOWNLOAD_ORDER_STEP, visible=visible))
        self.handles.append(handle)
        self._axes.append(own_axes)
        return handle

    def set_visible(self, visible: bool) -> None:
        """Show (or hide) every chart and its download row."""
        for handle in self.handles:
            handle.visible = visible
        for row in self.downloads:
            row.visible = visible

    def cursor(self, t_s: float | None) -> None:
        """Mark the time t_s (s) on every chart with a vertical line (None: no line)."""
        self.cursor_at = t_s
        for handle, axes in zip(self.handles, self._axes):
            handle.axes = axes if t_s is None else (*axes, cursor_axis(t_s))

    def clear(self) -> None:
        """Remove every chart and its download row."""
        for handle in self.handles:
            handle.remove()
        for row in self.downloads:
            row.remove()
        self.handles, self.downloads, self._axes, self.cursor_at = [], [], [], None


class MatrixDisplay:
    """An HTML block of matrices (``web.display.matrix_html``) and notes, replaced as a whole."""

    def __init__(self, gui: viser.GuiApi, order: float | None = None) -> None:
        self.handle = gui.add_html("", order=order)

    def show(self, *blocks: str) -> None:
        """Show these blocks (``matrix_html`` / ``note_html`` strings, see :meth:`matrix`), one under the other."""
        self.handle.content = "".join(blocks)

    @staticmethod
    def matrix(M: Any, title: str = "", *, digits: int | Sequence[int] = 4, testid: str | None = None,
               headers: Sequence[str] | None = None, comma: bool = False) -> str:
        """The block of M (a matrix, a vector or a list of numbers) for :meth:`show`; ``comma``: French decimals."""
        return matrix_html(np.asarray(M, dtype=float), title, digits=digits, testid=testid, headers=headers,
                           comma=comma)

    def clear(self) -> None:
        """Show nothing."""
        self.handle.content = ""


class StatusLine:
    """A one-line message under ``data-testid=testid``: info, warning or error (a refusal's reason)."""

    def __init__(self, gui: viser.GuiApi, testid: str, order: float | None = None) -> None:
        self.testid = testid
        self.handle = gui.add_html("", order=order)

    def show(self, text: str, level: str = "info", extra: str = "") -> None:
        """Show ``text`` at ``level`` ("info", "warning", "error"), followed by the HTML ``extra``."""
        self.handle.content = note_html(text, level=level, testid=self.testid) + extra

    def clear(self) -> None:
        """Show nothing."""
        self.handle.content = ""
