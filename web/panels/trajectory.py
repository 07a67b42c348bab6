"""Panel Trajectory (chapter 8): joint-space profiles and Cartesian paths, plotted and played on the robot.

Joint mode: start and end configurations (the current pose, a stored pose, or typed, in rad or m), the
profile (cubic, quintic, trapezoid), synchronisation on/off and K_v, K_a per axis give a
``server.models.arm.trajectory_joint.JointTrajectory``; q(t), q̇(t), q̈(t) are plotted per axis with the
switching times marked (dashed lines, top axis). Cartesian mode: the tool goes in a straight line (with
via points) from the start pose to the end pose, through ``server.models.arm.trajectory_cartesian``; each
sample is solved by the inverse geometric model; the path is drawn in 3D and the tool point follows it.
Play/pause and the time slider move the robot (``session.set_q``). Units: SI (rad, m, s).
"""
from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING

import numpy as np
import viser

from server.models.arm.geometric import check_within_limits, forward_batch, tool_transform
from server.models.arm.trajectory_cartesian import CARTESIAN_SAMPLES, sample_joint_path, task_trajectory
from server.models.arm.trajectory_joint import PROFILES, default_step, robot_joint_trajectory
from server.models.core.errors import ModelInputError
from web.display import note_html
from web.i18n import t
from web.inputs import numbers, points
from web.scene import segments

if TYPE_CHECKING:
    from web.session import LabSession

AXIS_COLORS = ("#1c7ed6", "#e03131", "#2f9e44", "#f08c00", "#9c36b5", "#0c8599", "#5c940d", "#d6336c")
SWITCH_COLOR = "#e8590c"
PATH_COLOR = (230, 90, 20)
FRAME_PERIOD = 1 / 25          # s between two animation frames
JOINT_SAMPLES = 600            # samples of a joint trajectory shown in the plots
PLOT_HEIGHT = 250              # px
PATH_WIDTH_PX = 3.0
SOURCES = ("current", "stored", "typed")


def _format(values) -> str:
    return ", ".join(f"{float(v):.4g}" for v in values)


def _uplot(gui, title: str, t_s: np.ndarray, Y: np.ndarray, names: list[str], unit: str,
           switches: list[float], order: float):
    """One uPlot chart: a line per column of Y, the switching times as dashed lines (top axis)."""
    span = max(float(t_s[-1]), 1e-9)
    shown, last = [], -np.inf
    for x in switches:  # label a switching time unless it crowds the previous label
        shown.append(f"{x:.3g}" if x - last > 0.06 * span else "")
        last = x if shown[-1] else last
    series = [{"label": "t (s)"}] + [
        {"label": name, "stroke": AXIS_COLORS[j % len(AXIS_COLORS)], "width": 2} for j, name in enumerate(names)]
    axes = [{"label": "t (s)"}, {"label": unit},
            {"scale": "x", "side": 0, "splits": tuple(switches), "values": tuple(shown),
             "stroke": SWITCH_COLOR, "grid": {"show": True, "stroke": SWITCH_COLOR, "dash": (6, 4), "width": 1.5},
             "ticks": {"show": True, "stroke": SWITCH_COLOR}}]
    data = (np.asarray(t_s, dtype=float), *(np.asarray(Y[:, j], dtype=float) for j in range(Y.shape[1])))
    return gui.add_uplot(data, tuple(series), title=title, scales={"x": {"time": False}}, axes=tuple(axes),
                         legend={"show": True}, height=PLOT_HEIGHT, order=order)


def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """Add the Trajectory panel into ``tab``."""
    gui = session.client.gui
    source_labels = {t(session, f"trajectory.src_{s}"): s for s in SOURCES}
    state: dict = {"stored": [], "plots": [], "result": None, "playing": False, "gen": 0,
                   "path": None, "tool": None, "t": 0.0}
    session.trajectory_view = state                # what the panel shows (the UI tests read it)

    with tab:
        mode = gui.add_dropdown(t(session, "trajectory.mode"),
                                (t(session, "trajectory.joint"), t(session, "trajectory.cartesian")), order=1)
        with gui.add_folder(t(session, "trajectory.ends"), order=2):
            start_src = gui.add_dropdown(t(session, "trajectory.start"), tuple(source_labels),
                                         initial_value=t(session, "trajectory.src_typed"))
            start_text = gui.add_text(t(session, "trajectory.start_q"), "")
            end_src = gui.add_dropdown(t(session, "trajectory.end"), tuple(source_labels),
                                       initial_value=t(session, "trajectory.src_typed"))
            end_text = gui.add_text(t(session, "trajectory.end_q"), "")
            stored = gui.add_dropdown(t(session, "trajectory.stored"), ("—",))
            store = gui.add_button(t(session, "trajectory.store"))
        with gui.add_folder(t(session, "trajectory.law"), order=3):
            profile = gui.add_dropdown(t(session, "trajectory.profile"), PROFILES, initial_value="trapezoid")
            sync = gui.add_checkbox(t(session, "trajectory.sync"), True)
            kv = gui.add_text(t(session, "trajectory.kv"), "")
            ka = gui.add_text(t(session, "trajectory.ka"), "")
        with gui.add_folder(t(session, "trajectory.task"), order=4, expand_by_default=False):
            vmax = gui.add_number(t(session, "trajectory.vmax"), 0.25, min=1e-3, step=0.01)
            amax = gui.add_number(t(session, "trajectory.amax"), 1.0, min=1e-3, step=0.05)
            via = gui.add_text(t(session, "trajectory.via"), "")
        generate = gui.add_button(t(session, "trajectory.generate"), order=5)
        status = gui.add_html("", order=6)
        time_slider = gui.add_slider(t(session, "trajectory.time"), min=0.0, max=1.0, step=0.001,
                                     initial_value=0.0, order=7)
        play = gui.add_button(t(session, "trajectory.play"), order=8)
        pause = gui.add_button(t(session, "trajectory.pause"), order=9)
        show = gui.add_checkbox(t(session, "trajectory.show"), True, order=10)

    layer = session.layer("trajectory")

    def reset_fields(s: LabSession) -> None:
        """Defaults for a (new) robot: start at q, end moved within the limits, K_v/K_a of the robot."""
        q = s.q
        j = np.arange(s.robot.dof)
        span = np.where(s.robot.sigma == 1, 0.1, 0.9) * (1.0 - 0.13 * j) * np.where(j % 2 == 0, 1.0, -1.0)
        q_end = np.clip(q + span, s.robot.q_lower, s.robot.q_upper)
        start_text.value, end_text.value = _format(q), _format(q_end)
        kv.value, ka.value = _format(s.robot.qd_max), _format(s.robot.qdd_max)
        state["stored"] = []
        stored.options = ("—",)

    def configuration(source: str, text: str, name: str) -> np.ndarray:
        kind = source_labels.get(source, "typed")
        if kind == "current":
            return session.q.copy()
        if kind == "stored":
            if not state["stored"]:
                raise ModelInputError(name, t(session, "trajectory.no_stored"))
            options = list(stored.options)
            return state["stored"][options.index(stored.value) if stored.value in options else 0].copy()
        return check_within_limits(session.robot, numbers(text, session.robot.dof, name), name)

    def clear_plots() -> None:
        for handle in state["plots"]:
            handle.remove()
        state["plots"] = []

    def clear_path() -> None:
        for key in ("path", "tool"):
            if state[key] is not None:
                state[key].remove()
                state[key] = None

    def draw_path(path: np.ndarray) -> None:
        """The tool point's path (task-space line, or the trace of a joint motion) and a marker on it."""
        clear_path()
        seg = segments(path)
        if len(seg):
            state["path"] = session.client.scene.add_line_segments(
                "/trajectory/path", seg, PATH_COLOR, thickness=PATH_WIDTH_PX, thickness_units="screen")
        size = session.drawing.size if session.drawing is not None else 1.0
        state["tool"] = session.client.scene.add_icosphere("/trajectory/tool", radius=0.02 * size,
                                                           color=PATH_COLOR, position=tuple(path[0]))

    def compute() -> None:
        """Build the trajectory from the widgets, plot it, draw its path; show the reason if refused."""
        stop()
        with session.lock:
            robot = session.robot
            try:
                q_a = configuration(start_src.value, start_text.value, "start")
                q_b = configuration(end_src.value, end_text.value, "end")
                cartesian = mode.value == t(session, "trajectory.cartesian")
                if cartesian:
                    traj = task_trajectory(tool_transform(robot, q_a), tool_transform(robot, q_b),
                                           points(via.value, 3, "via"), float(vmax.value), float(amax.value))
                    dt = default_step(traj.tf, CARTESIAN_SAMPLES)
                    samples = sample_joint_path(robot, traj, dt, q0=q_a)
                    result = {"kind": "cartesian", "traj": traj, "t": samples.t, "q": samples.q,
                              "points": samples.position, "samples": samples}
                else:
                    traj = robot_joint_trajectory(robot, q_a, q_b, numbers(kv.value, robot.dof, "kv", fill=True),
                                                  numbers(ka.value, robot.dof, "ka", fill=True), profile.value,
                                                  sync.value)
                    s = traj.sample(default_step(traj.tf, JOINT_SAMPLES))
                    result = {"kind": "joint", "traj": traj, "t": s.t, "q": s.q, "samples": s,
                              "points": forward_batch(robot, s.q)[:, :3, 3]}
            except ModelInputError as exc:
                status.content = note_html(f"{t(session, 'trajectory.refused')} — {exc.field}: {exc.reason}",
                                           level="error", testid="trajectory-status")
                return
            state["result"] = result
            clear_plots()
            plot(result)
            draw_path(result["points"])
            tf = float(result["traj"].tf)
            time_slider.max = max(tf, 1e-3)
            time_slider.step = max(tf / 1000, 1e-4)
            time_slider.value = 0.0
            show_at(0.0)
            status.content = describe(result)

    def plot(result: dict) -> None:
        names = [f"q{j + 1}" for j in range(session.robot.dof)]
        switches = [x for x in result["traj"].switching_times if x > 0]
        order = 20.0
        if result["kind"] == "joint":
            s = result["samples"]
            blocks = [("q(t)", s.q, "q (rad | m)"), ("q̇(t)", s.qd, "q̇ (rad/s | m/s)"),
                      ("q̈(t)", s.qdd, "q̈ (rad/s² | m/s²)")]
            labels = [names] * 3
        else:
            s = result["samples"]
            blocks = [("q(t)", s.q, "q (rad | m)"), ("P(t)", s.position, "P (m)"), ("Ṗ(t)", s.velocity, "Ṗ (m/s)")]
            labels = [names, ["x", "y", "z"], ["ẋ", "ẏ", "ż"]]
        for (title, Y, unit), lab in zip(blocks, labels):
            with tab:
                state["plots"].append(_uplot(gui, title, result["t"], Y, lab, unit, switches, order))
            order += 1

    def describe(result: dict) -> str:
        traj = result["traj"]
        if result["kind"] == "joint":
            text = t(session, "trajectory.summary", tf=f"{traj.tf:.4g}",
                     tau="—" if traj.tau is None else f"{traj.tau:.4g}")
            axes = "; ".join(f"q{j + 1}: λ={a.lam:.3g}, γ={a.gamma:.3g}" + (" △" if a.triangular else "")
                             for j, a in enumerate(traj.axes))
            extra = f" ({traj.case})" if traj.case else ""
            return note_html(text + extra, testid="trajectory-status") + note_html(axes)
        s = result["samples"]
        out = note_html(t(session, "trajectory.summary_cart", tf=f"{traj.tf:.4g}",
                          reach=t(session, "trajectory.reachable" if s.reachable else "trajectory.unreachable")),
                        level="info" if s.reachable else "warning", testid="trajectory-status")
        for issue in s.issues[:6]:
            out += note_html(f"t = {issue.t:.3g}–{issue.t_end:.3g} s: {issue.kind} — {issue.detail}",
                             level="warning")
        return out

    def show_at(t_now: float) -> None:
        result = state["result"]
        if result is None:
            return
        # joint space: the law itself at t, the marker at its tool point; task space: the sample at (or
        # just after) t, the marker at its point of the planned path
        if result["kind"] == "joint":
            q = result["traj"].evaluate([t_now])[0][0]
            point = tool_transform(session.robot, q)[:3, 3]
        else:
            k = min(int(np.searchsorted(result["t"], t_now)), len(result["t"]) - 1)
            q, point = result["q"][k], result["points"][k]
        if state["tool"] is not None:
            state["tool"].position = tuple(point)
        state["t"] = t_now
        if q.shape == session.q.shape:
            session.set_q(q)

    def stop() -> None:
        state["playing"] = False
        state["gen"] += 1

    def run(gen: int) -> None:
        result = state["result"]
        if result is None:
            return
        tf = float(result["traj"].tf)
        t0 = time.monotonic() - float(time_slider.value if time_slider.value < tf else 0.0)
        for _ in range(int(tf / FRAME_PERIOD) + 2):   # bounded: one pass over [0, t_f]
            if not state["playing"] or state["gen"] != gen:
                return
            now = min(time.monotonic() - t0, tf)
            try:
                time_slider.value = now   # its callback moves the robot
            except Exception:  # the browser tab went away
                return
            if now >= tf:
                break
            time.sleep(FRAME_PERIOD)
        state["playing"] = False

    @time_slider.on_update
    def _time(_: viser.GuiEvent) -> None:
        with session.lock:
            show_at(float(time_slider.value))

    @play.on_click
    def _play(_: viser.GuiEvent) -> None:
        if state["result"] is None:
            compute()
        if state["result"] is None or state["playing"]:
            return
        stop()
        state["playing"] = True
        threading.Thread(target=run, args=(state["gen"],), daemon=True).start()

    @pause.on_click
    def _pause(_: viser.GuiEvent) -> None:
        stop()

    @store.on_click
    def _store(_: viser.GuiEvent) -> None:
        state["stored"].append(session.q.copy())
        labels = tuple(f"#{k + 1}: {_format(q)}" for k, q in enumerate(state["stored"]))
        stored.options = labels
        stored.value = labels[-1]

    @show.on_update
    def _show(_: viser.GuiEvent) -> None:
        layer.visible = show.value

    for widget in (mode, profile, sync, start_src, end_src):
        widget.on_update(lambda _: compute())
    generate.on_click(lambda _: compute())

    def on_robot(s: LabSession) -> None:
        stop()
        state["result"] = None
        clear_plots()
        clear_path()
        reset_fields(s)
        status.content = ""

    reset_fields(session)
    session.on_robot_change(on_robot)
