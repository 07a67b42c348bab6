"""What the Mobile panel shows for one session (``session.mobile_view``): its rebuild and the UI tests read it."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from server.models.mobile import Simulation, Vehicle
from web.panels.mobile.drawing import MobileScene
from web.widgets import Replay

if TYPE_CHECKING:
    from web.session import LabSession


@dataclass
class DriveSample:
    """One frame of driving with the sliders: t (s), X, U and the wheel speeds (rad/s, None for a car)."""

    t: float
    X: np.ndarray
    U: np.ndarray
    wheels: np.ndarray | None


@dataclass
class MobileView:
    """The vehicle, its state X, the controller run shown (``sim``, at ``frame``), the driving history."""

    vehicle: Vehicle
    X: np.ndarray
    drawing: MobileScene
    replay: Replay
    sim: Simulation | None = None
    frame: int = 0
    history: list[DriveSample] = field(default_factory=list)
    click_callback: Callable[[Any], None] | None = None

    @property
    def playing(self) -> bool:
        """True while a run is replayed or the vehicle is driven."""
        return self.replay.playing

    def end(self, session: LabSession) -> None:
        """Before a rebuild (language switch): stop this view's work and remove what it drew."""
        self.replay.stop()
        if self.click_callback is not None:
            session.client.scene.remove_click_callback(self.click_callback)
        self.drawing.restore()
        self.drawing.remove()
