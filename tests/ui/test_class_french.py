"""French mode is complete (issue 13): no English label of web.i18n.LABELS (one that differs in French) shows in
any tab, and numbers shown as text take a decimal comma; the page title is the lab's, in French."""
from __future__ import annotations

import re
import threading
import time
from typing import Callable

import pytest

from server.models.arm import differential, inverse_geometric
from server.models.core import limits, spatial
from server.models.symbolic import bounded
from web.display import decimal
from web.i18n import LABELS
from web.panels import PANELS
from web.panels.derivation import panel as derivation_panel

pytestmark = pytest.mark.ui

#: Every tab of the lab, by its French title (web.panels.PANELS).
TABS_FR = ("Robot", "Espace de travail", "Géométrique", "Inverse", "Différentiel", "Redondance", "Trajectoire",
           "Dynamique", "Mobile", "Dérivation", "Exercice")
#: The models' choice names, which a dropdown shows by a label (in either language), never as such.
MODEL_NAMES = {*inverse_geometric.METHODS, *differential.TASKS, *spatial.REPRESENTATIONS, *differential.JACOBIAN_KINDS,
               *differential.MDI_METHODS, *differential.SECONDARY_OBJECTIVES}
#: A model's internal name (position_yaw, euler_zxz, axis_angle): never shown as such in French.
_INTERNAL_NAME = r"(?<![\w{])[a-z]{2,}_[a-z]{2,}(?![\w}])"


def _english_only() -> list[str]:
    """English labels (format fields cut out) that differ from their French and are long enough to be words."""
    pieces = set()
    for english, french in LABELS.values():
        if english == french:
            continue
        french_words = set(re.findall(r"\w+", french))
        for piece in re.split(r"\{[^}]*\}", english):
            piece = piece.strip(" :;,.()—-")
            if len(piece) >= 4 and not set(re.findall(r"\w+", piece)) <= french_words:
                pieces.add(piece)
    return sorted(pieces)


def _shown_text(page) -> str:
    """The text of what is shown: labels, contents, the values of inputs and dropdowns."""
    return page.evaluate("""() => {
      const root = document.querySelector('.mantine-Paper-root');
      const code = [...root.querySelectorAll('pre')];      // generated code (Derivation's MGD algorithm) is code
      const shown = code.map(e => e.style.display);
      code.forEach(e => { e.style.display = 'none'; });
      const text = root.innerText;
      code.forEach((e, i) => { e.style.display = shown[i]; });
      const values = [...root.querySelectorAll('input, textarea')].filter(e => e.offsetParent !== null)
                     .map(e => e.value);
      return text + '\\n' + values.join('\\n'); }""")


def _dropdown_values(page) -> list[str]:
    """The values shown by the open tab's dropdowns."""
    return page.evaluate("""() => [...document.querySelectorAll('.mantine-Paper-root input[aria-haspopup], '
                                    + '.mantine-Paper-root .mantine-Select-input')]
                           .filter(e => e.offsetParent !== null).map(e => e.value)""")


def test_french_mode_shows_no_english_label_in_any_tab(lab_page, ui):
    page = lab_page
    ui.choose(page, "Language", "Français")
    page.get_by_role("tab", name="Géométrique").wait_for()
    ui.wait_until(lambda: page.title() == "Laboratoire de modélisation robotique", "the page title in French")
    english = _english_only()
    found = {}
    assert len(TABS_FR) == len(PANELS)
    for tab in TABS_FR:
        ui.open_tab(page, tab)
        page.wait_for_timeout(500)
        text = _shown_text(page)
        leaked = [piece for piece in english if re.search(rf"(?<!\w){re.escape(piece)}(?!\w)", text)]
        leaked += [name for name in _dropdown_values(page) if re.search(_INTERNAL_NAME, name) or name in MODEL_NAMES]
        if leaked:
            found[tab] = leaked
    assert found == {}
    ui.open_tab(page, "Géométrique")
    cells = page.locator("[data-testid='geometric-T0n'] td").all_text_contents()
    assert any("," in c for c in cells) and not any("." in c for c in cells)   # 0,4318, not 0.4318
    ui.open_tab(page, "Différentiel")
    cells = page.locator("[data-testid='differential-J'] td").all_text_contents()
    assert any("," in c for c in cells) and not any("." in c for c in cells)


class _Derivations:
    """The lab's calls of ``symbolic.derive`` from its Derivation panel (recorded while the test runs), and whether
    the symbolic workers are free: a derivation asked while others hold them waits, and may run out its bound."""

    def __init__(self) -> None:
        self.started = 0
        self.finished: list = []        # (number, BoundedAnswer) of each finished call, in the order they finished
        self._mark = 0
        self._lock = threading.Lock()

    def derive(self, *args, **kwargs):
        with self._lock:
            self.started += 1
            number = self.started
        answer = bounded.derive(*args, **kwargs)
        with self._lock:
            self.finished.append((number, answer))
        return answer

    def mark(self) -> None:
        """Calls started from now on are the test's own (:attr:`mine`)."""
        with self._lock:
            self._mark = self.started

    @property
    def mine(self) -> list:
        """The answers of the calls started since :meth:`mark`, in the order they finished."""
        with self._lock:
            return [answer for number, answer in self.finished if number > self._mark]

    def settled(self) -> bool:
        """Every recorded call has finished, and no derivation holds a symbolic worker (the lab's tabs of earlier
        tests included: their derivations go on after the tab is closed)."""
        heavy, slots = bounded._HEAVY._value, bounded._SLOTS._value     # CPython's count: no public one
        return (len(self.finished) == self.started and heavy == bounded.HEAVY_SLOTS
                and slots == limits.MAX_SYMBOLIC_WORKERS)


def _settled_for(derivations: _Derivations, seconds: float) -> Callable[[], bool]:
    """A predicate true once ``derivations`` has been settled for ``seconds`` without a break (a derivation waiting
    for a worker takes it within milliseconds of its release: a free worker for a second means none waits)."""
    since: list[float] = []

    def check() -> bool:
        if not derivations.settled():
            since.clear()
            return False
        since[:] = since or [time.monotonic()]
        return time.monotonic() - since[0] >= seconds
    return check


def test_french_mode_shows_the_models_sentences_and_durations_in_french(lab_page, ui, monkeypatch):
    page = lab_page
    derivations = _Derivations()
    monkeypatch.setattr(derivation_panel, "derive", derivations.derive)
    ui.choose(page, "Language", "Français")
    # the language is set before the GUI is rebuilt: wait for the rebuilt tabs (the Derivation tab is added last
    # but one), or a click lands in the English GUI being removed
    page.get_by_role("tab", name="Dérivation").wait_for()
    ui.wait_until(lambda: page.session.language == "fr" and page.session.robot.dof == 6, "the French Puma 560")
    ui.open_tab(page, "Inverse")
    page.get_by_role("button", name="Résoudre").click()      # the target shown is the tool's pose: 8 closed forms
    status = page.locator("[data-testid='inverse-status']")
    ui.wait_until(lambda: status.count() and "dans les butées" in status.inner_text(), "the IK's French sentence")
    assert "poignet sphérique" in status.inner_text() and "within" not in status.inner_text()
    ui.open_tab(page, "Dérivation")
    # the rebuilt panel derives at once (and every tab opened before did): ask only once those have ended, so that
    # this derivation has a worker, and its status line is the last written
    ui.wait_until(_settled_for(derivations, 1.0), "the symbolic workers to be free", timeout=90)
    derivations.mark()
    page.get_by_role("button", name="Calculer").click()
    ui.wait_until(lambda: derivations.mine, "the derivation asked by the click", timeout=60)
    answer = derivations.mine[0]
    assert answer.complete and not answer.timed_out, answer.reason
    expected = f"Calculé en {decimal(str(answer.seconds), True)} s"             # the seconds with a decimal comma
    done = page.locator("[data-testid='derivation-status']")
    ui.wait_until(lambda: done.count() and done.inner_text().strip() == expected, f"the status line {expected!r}")
    assert re.fullmatch(r"Calculé en \d+(,\d+)? s", expected)
    assert len(derivations.mine) == 1
