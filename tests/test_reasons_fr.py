"""The model sentences the Inverse, Differential and Redundancy panels show reach the French UI in French (issue 13):
each sentence is produced by the model itself, then put through ``web.display.reason_text``."""
from __future__ import annotations

import re

import numpy as np
import pytest

from server.models.arm import differential, geometric, inverse_geometric
from server.models.core.errors import ModelInputError
from server.models.presets import load_preset
from web.display import reason_text

#: English words of the models' sentences that must not be left in the French text.
ENGLISH = ("within", "outside", "converged", "iterations", "restarts", "reach", "solution ", "joint limits",
           "spherical", "singular", "used", "instead", "square", "the ", " is ", "seems", "best", "chosen")


class French:
    language = "fr"


def _left_english(text: str) -> list[str]:
    return [word for word in ENGLISH if re.search(re.escape(word), text)]


def _ik_reason(robot_id: str, T: np.ndarray, method: str | None, q0=None) -> str:
    robot = load_preset(robot_id)
    return inverse_geometric.solve_ik(robot, T, method, q0=q0, restarts=2).reason


def _puma_reasons() -> list[str]:
    robot = load_preset("puma560")
    q = np.array([0.3, -0.4, 0.5, 0.2, 0.6, 0.1])
    T = geometric.tool_transform(robot, q)
    far = T.copy()
    far[:3, 3] = [5.0, 0.0, 0.0]
    return [_ik_reason("puma560", T, "analytic"), _ik_reason("puma560", T, "dls", q0=q + 0.05),
            _ik_reason("puma560", far, "analytic"), _ik_reason("puma560", far, "dls")]


def _differential_reasons() -> list[str]:
    reasons = []
    planar = load_preset("planar_2r")
    reasons.append(differential.solve_mdi(planar, [0.0, 0.0], [0.1, 0.0], method="inverse").note)
    planar3 = load_preset("planar_3r")
    with pytest.raises(ModelInputError) as refused:
        differential.solve_mdi(planar3, [0.1, 0.2, 0.3], [0.1, 0.0], method="inverse", task="planar")
    reasons.append(refused.value.reason)
    puma = load_preset("puma560")
    reasons.append(differential.jacobian_report(puma, np.zeros(6), kind="analytic", representation="euler_zxz").note)
    reasons.append(differential.jacobian_report(puma, np.zeros(6)).note)     # the direction lost at a singularity
    return reasons


def test_the_inverse_panels_model_sentences_are_french():
    reasons = _puma_reasons() + _differential_reasons()
    assert all(reasons), reasons                       # each case does give a sentence
    french = {reason: reason_text(French(), reason) for reason in reasons}
    assert {r: f for r, f in french.items() if _left_english(f)} == {}
    assert "dans les butées" in french[reasons[0]] and "poignet sphérique" in french[reasons[0]]
    assert reason_text(None, reasons[0]) == reasons[0]   # English left as the model wrote it


def test_a_sentence_quoting_another_is_translated_whole():
    first = "not converged after 50 iterations and 2 restarts: the target seems out of reach (best task error 0.12)"
    reason = (f"the full pose was not reached by least squares on all six rows ({first}); task 'position_yaw': "
              "converged in 12 iterations")
    assert reason_text(French(), reason) == (
        "la situation complète n'est pas atteinte par moindres carrés sur les six lignes (pas de convergence après 50 "
        "itérations et 2 redémarrages : la cible semble hors d'atteinte (meilleure erreur de tâche 0,12)) ; tâche "
        "'position_yaw' : convergence en 12 itérations")
