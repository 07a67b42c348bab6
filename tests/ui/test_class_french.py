"""French mode is complete (issue 13): no English label of web.i18n.LABELS (one that differs in French) shows in
any tab, and numbers shown as text take a decimal comma; the page title is the lab's, in French."""
from __future__ import annotations

import re

import pytest

from web.i18n import LABELS

pytestmark = pytest.mark.ui

TABS_FR = ("Robot", "Géométrique", "Dynamique", "Trajectoire", "Mobile")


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
      const values = [...root.querySelectorAll('input, textarea')].filter(e => e.offsetParent !== null)
                     .map(e => e.value);
      return root.innerText + '\\n' + values.join('\\n'); }""")


def test_french_mode_shows_no_english_label_in_any_tab(lab_page, ui):
    page = lab_page
    ui.choose(page, "Language", "Français")
    page.get_by_role("tab", name="Géométrique").wait_for()
    ui.wait_until(lambda: page.title() == "Laboratoire de modélisation robotique", "the page title in French")
    english = _english_only()
    found = {}
    for tab in TABS_FR:
        ui.open_tab(page, tab)
        page.wait_for_timeout(500)
        text = _shown_text(page)
        leaked = [piece for piece in english if re.search(rf"(?<!\w){re.escape(piece)}(?!\w)", text)]
        if leaked:
            found[tab] = leaked
    assert found == {}
    ui.open_tab(page, "Géométrique")
    cells = page.locator("[data-testid='geometric-T0n'] td").all_text_contents()
    assert any("," in c for c in cells) and not any("." in c for c in cells)   # 0,4318, not 0.4318
