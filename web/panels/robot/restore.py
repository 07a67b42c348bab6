"""The Robot tab's "Restore a lab state": a code exported from the top controls (``web.lab_state``) sets the
robot and q again and opens the tab it names (``web.state_controls.apply_state``, the same as a lab link)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import viser

from server.models.core.errors import ModelInputError
from web.display import reason_text
from web.i18n import t
from web.session import RobotChangeError
from web.state_controls import apply_state, restored_text
from web.widgets import StatusLine

if TYPE_CHECKING:
    from web.session import LabSession

#: After the Robot panel's own widgets.
ORDER_RESTORE = 1000.0


def restore(session: LabSession, code: str, status: StatusLine) -> None:
    """Set the robot and q of ``code`` and open its tab; show what was restored, or the reason it was refused
    (nothing changes)."""
    with session.lock:
        try:
            state = apply_state(session, code)
        except ModelInputError as exc:
            status.show(reason_text(session, exc.reason), "error")
            return
        except RobotChangeError as exc:
            status.show(str(exc.cause), "error")
            return
        status.show(restored_text(session, state))


def add_restore(session: LabSession, tab: viser.GuiTabHandle) -> None:
    """The folder "Restore a lab state": a text field for the code, a button, a status line."""
    gui = session.client.gui
    with tab, gui.add_folder(t(session, "robot.restore"), order=ORDER_RESTORE):
        code = gui.add_text(t(session, "robot.restore_code"), "")
        button = gui.add_button(t(session, "robot.restore_button"))
        status = StatusLine(gui, "robot-restore-status")
    button.on_click(lambda _: restore(session, code.value, status))
