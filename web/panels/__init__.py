"""The lab's panels, in the order of their tabs (the order of the course's chapters).

The panel contract
    A panel is a module ``web/panels/<key>.py`` (or a package ``web/panels/<key>/`` whose ``__init__``
    re-exports ``build``) exposing::

        def build(session: LabSession, tab: viser.GuiTabHandle) -> None:
            '''Add this panel's widgets into ``tab`` and register its session callbacks.'''
            with tab:
                ...  # session.client.gui.add_slider(...), add_markdown(...), ...
            session.on_q_change(lambda s: ...)       # react to the other panels
            session.on_robot_change(lambda s: ...)

    ``build`` is called once per browser tab, and again when the GUI is rebuilt (language
    switch): see ``web/session.py`` for the session's state and callbacks. Rules:
    - Widgets go inside ``with tab:`` and use ``session.client.gui`` (never ``server.gui``,
      which would be shared by every browser tab).
    - Labels come from ``web.i18n.t(session, key)``; add your keys to ``web/i18n.py``.
    - 3D drawing goes under ``session.layer("<key>")`` (scene names ``"/<key>/..."``), reusing
      ``web/scene.py`` (``RobotDrawing``, ``add_frame_glyph``, ``characteristic_length``, ...).
      viser 1.1.1 has no "active tab changed" event: to let the user hide your drawing, add a
      checkbox bound to ``session.layer("<key>").visible``.
    - Models are called in-process from ``server.models``; no formula in a panel. Choice lists come from
      the models too (``inverse_geometric.METHODS``, ``spatial.REPRESENTATIONS``, ``mobile.KINDS``, ...).
    - Build the panel from ``web/widgets.py`` (``JointSliders``, ``Replay``, ``Plots``, ``MatrixDisplay``,
      ``StatusLine``, ``set_value``); a panel never imports another panel: what two panels share goes there.
      tests/test_web_structure.py holds every function under 80 lines and every panel module under 300.
    - An invalid input shows the ``ModelInputError.reason`` next to the widget and changes nothing.

Adding a panel (one import + one list entry, below)::

    from web.panels import inverse
    PANELS = [..., ("inverse", inverse.build)]

The tab's title is ``t(session, "tab.<key>")`` (add that key to ``web/i18n.py``).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Callable

from web.panels import (
    derivation,
    differential,
    dynamics,
    exercise,
    geometric,
    inverse,
    mobile,
    redundancy,
    robot,
    trajectory,
    workspace,
)

if TYPE_CHECKING:
    import viser

    from web.session import LabSession

PanelBuild = Callable[["LabSession", "viser.GuiTabHandle"], None]

PANELS: list[tuple[str, PanelBuild]] = [
    ("robot", robot.build),
    ("workspace", workspace.build),
    ("geometric", geometric.build),
    ("inverse", inverse.build),
    ("differential", differential.build),
    ("redundancy", redundancy.build),
    ("trajectory", trajectory.build),
    ("dynamics", dynamics.build),
    ("mobile", mobile.build),
    ("derivation", derivation.build),
    ("exercise", exercise.build),
]
