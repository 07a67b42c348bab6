"""A lab state as a short code a student copies and pastes back: the robot, q and a tab (issue 16, "export this
lab state").

viser 1.1.1 gives the server no access to the page's URL (its client drops the query string from the websocket
address, and no message carries it), so the state cannot ride in a link's query string: it is a code instead,
pasted into the Robot tab. A preset is named by its id ("puma560"); an edited robot travels whole (its
``to_dict``, compressed). q is in rad | m at full precision.

    RML1.<base64url of zlib(JSON {"robot": id | description, "q": [...], "tab": key})>
"""
from __future__ import annotations

import base64
import binascii
import json
import zlib
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from server.models.core.errors import ModelInputError
from server.models.presets import load_preset, preset_ids
from server.models.robot import Robot, robot_from_dict

PREFIX = "RML1."
#: A pasted code longer than this is refused before decompression (an edited 7-axis robot takes about 1 kB).
MAX_CODE_CHARS = 20_000
MAX_JSON_BYTES = 200_000


@dataclass(frozen=True)
class LabState:
    """What a code restores: the robot, its q (rad | m) and the key of a tab (``web.panels.PANELS``)."""

    robot: Robot
    q: np.ndarray
    tab: str


def encode_state(robot: Robot, q: Sequence[float] | np.ndarray, tab: str) -> str:
    """The code of (robot, q, tab): a preset by its id, any other robot by its description."""
    described: Any = robot.id if robot.source == "preset" and robot.id in preset_ids() else robot.to_dict()
    text = json.dumps({"robot": described, "q": [float(v) for v in np.asarray(q, dtype=float)], "tab": tab},
                      separators=(",", ":"))
    return PREFIX + base64.urlsafe_b64encode(zlib.compress(text.encode("utf-8"), 9)).decode("ascii").rstrip("=")


def _payload(code: str) -> dict[str, Any]:
    code = code.strip()
    if not code.startswith(PREFIX) or len(code) > MAX_CODE_CHARS:
        raise ModelInputError("state", f"a lab state code starts with {PREFIX} (copy it whole)")
    body = code[len(PREFIX):]
    try:
        packed = base64.urlsafe_b64decode(body + "=" * (-len(body) % 4))
        inflater = zlib.decompressobj()
        text = inflater.decompress(packed, MAX_JSON_BYTES)
        if inflater.unconsumed_tail:
            raise ValueError("too long")
        payload = json.loads(text.decode("utf-8"))
    except (ValueError, binascii.Error, zlib.error, UnicodeDecodeError):
        raise ModelInputError("state", "this code is damaged (copy it whole)") from None
    if not isinstance(payload, dict):
        raise ModelInputError("state", "this code is damaged (copy it whole)")
    return payload


def decode_state(code: str, tabs: Sequence[str]) -> LabState:
    """The state of a code (raises ModelInputError: malformed code, unknown preset or tab, q of another size)."""
    payload = _payload(code)
    described = payload.get("robot")
    if isinstance(described, str):
        if described not in preset_ids():
            raise ModelInputError("state", f"no preset robot {described!r} in this lab")
        robot = load_preset(described)
    elif isinstance(described, dict):
        robot = robot_from_dict(described)
    else:
        raise ModelInputError("state", "this code names no robot")
    try:
        q = np.array(payload.get("q"), dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ModelInputError("state", "q must be numbers") from None
    if q.shape != (robot.dof,) or not np.all(np.isfinite(q)):
        raise ModelInputError("state", f"q must hold {robot.dof} finite numbers")
    tab = payload.get("tab")
    if tab not in tabs:
        raise ModelInputError("state", f"no tab {tab!r} in this lab")
    return LabState(robot, q, str(tab))
