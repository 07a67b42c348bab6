"""The Robot tab's "Restore a lab state": a code exported from the top controls (``web.lab_state``) sets the
robot and q again, and names the tab to open (viser 1.1.1 cannot select a tab from the server)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import viser

from server.models.core.errors import ModelInputError
from web.display import joints_to_display, reason_text
from web.i18n import t
from web.lab_state import decode_state
from web.session import RobotChangeError
from web.widgets import StatusLine

if TYPE_CHECKING:
    from web.session import LabSession

#: After the Robot panel's own widgets.
ORDER_RESTORE = 1000.0


def restore(session: LabSession, code: str, status: StatusLine) -> None:
    """Set the robot and q of ``code``; show what was restored, or the reason it was refused (nothing changes)."""
    with session.lock:
        try:
            state = decode_state(code, session.tab_keys)
            session.set_robot(state.robot, q=state.q)
        except ModelInputError as exc:
            status.show(reason_text(session, exc.reason), "error")
            return
        except RobotChangeError as exc:
            status.show(str(exc.cause), "error")
            return
        session.restored_tab = state.tab
        shown = ", ".join(f"{v:.4g}" for v in joints_to_display(session.q, session.robot.sigma))
        status.show(t(session, "robot.restored", robot=session.robot.name or "robot", q=f"({shown})",
                      tab=t(session, f"tab.{state.tab}")))


def add_restore(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """The folder "Restore a lab state": a text field for the code, a button, a status line."""
    gui = session.client.gui
    with tab, gui.add_folder(t(session, "robot.restore"), order=ORDER_RESTORE):
        code = gui.add_text(t(session, "robot.restore_code"), "")
        button = gui.add_button(t(session, "robot.restore_button"))
        status = StatusLine(gui, "robot-restore-status")
    button.on_click(lambda _: restore(session, code.value, status))
