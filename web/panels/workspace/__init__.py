"""Panel Workspace (ch. 1 §1.1.7): the reachable cloud of a point of the arm, its section through z_0 and its
envelope beside the TX2-60's datasheet.

- :mod:`.panel` the widgets and the computation off the GUI thread (``server.models.arm.workspace.workspace``);
- :mod:`.view` what is drawn: the cloud's colours by w, the section chart, the envelope table.
"""
from web.panels.workspace.panel import build

__all__ = ["build"]
