"""No table or matrix is cut off at 1280×720 (issue 13): on the Puma 560 (6 joints: the widest σ_i, τ, J, T_{1,6}
rows), in every tab, each table, typeset formula and code block fits the panel, or sits in a container of its own
that scrolls sideways (inside the panel) so its last column can be reached."""
from __future__ import annotations

import pytest

from web.panels import PANELS

pytestmark = pytest.mark.ui

#: Every tab by its English title (web.panels.PANELS order).
TABS = ("Robot", "Workspace", "Geometric", "Inverse", "Differential", "Redundancy", "Trajectory", "Dynamics",
        "Mobile", "Derivation", "Exercise")

# Each shown table / math / pre of the panel: its nearest ancestor (or itself) that scrolls sideways, below the
# panel's scroll areas (Mantine's viewports: the panel's and each tab's; they scroll the page, not a block, and show
# no sideways bar); with none, the block must lie within the panel and not be wider than its own box.
_CLIPPED = """() => {
  const panel = document.querySelector(".mantine-Paper-root .mantine-ScrollArea-viewport");
  const p = panel.getBoundingClientRect(), out = [];
  let checked = 0;
  const scrolls = e => ["auto", "scroll"].includes(getComputedStyle(e).overflowX);
  const area = e => e.classList.contains("mantine-ScrollArea-viewport");
  for (const e of panel.querySelectorAll("table, math, pre")) {
    const b = e.getBoundingClientRect();
    if (b.width === 0 || b.height === 0) continue;                       // another tab's
    checked += 1;
    let box = e;
    while (!area(box) && !scrolls(box)) box = box.parentElement;
    const name = (e.closest("[data-testid]") || {dataset: {}}).dataset.testid || e.tagName;
    if (!area(box)) {
      const s = box.getBoundingClientRect();
      if (s.left < p.left - 1 || s.right > p.right + 1) out.push([name, "scroll box outside the panel", s.right, p.right]);
    } else if (b.right > p.right + 1 || e.scrollWidth > e.clientWidth + 1) {
      out.push([name, "clipped", b.right, p.right]);
    }
  }
  return {checked, out};
}"""
#: A table wider than any panel, put into the open tab without a scroll box: the check must flag it.
_TOO_WIDE = """() => {
  const panel = document.querySelector(".mantine-Paper-root .mantine-ScrollArea-viewport");
  const button = [...panel.querySelectorAll("button")].filter(e => e.offsetParent !== null).pop();
  const probe = document.createElement("div");
  probe.dataset.testid = "clipping-probe";
  probe.innerHTML = "<table><tr>" + "<td style='white-space:nowrap'>-0.123456789</td>".repeat(12) + "</tr></table>";
  button.parentElement.after(probe);
}"""


def _open_contents(page, ui, tab: str) -> None:
    """Show what the tab computes on demand (the widest blocks): IK answers, the derivation, the workspace."""
    if tab == "Inverse":
        page.get_by_role("button", name="Solve").click()
        page.locator("[data-testid='inverse-q']").wait_for()
    elif tab == "Derivation":
        page.get_by_role("button", name="Derive", exact=True).click()
        page.locator("[data-testid='derivation-math']").wait_for(timeout=60_000)
    elif tab == "Workspace":
        ui.row(page, "Show the workspace").get_by_role("checkbox").click()
        ui.wait_until(lambda: "envelope refined" in page.locator(".mantine-Paper-root").first.inner_text(), "the workspace",
                      timeout=90)
    page.wait_for_timeout(500)


def test_no_table_or_matrix_is_clipped_on_the_puma_at_1280x720(lab_page, ui):
    page = lab_page
    page.set_viewport_size({"width": 1280, "height": 720})
    ui.open_tab(page, "Robot")
    ui.choose(page, "Preset", "Planar 2R (RR)")                 # then the Puma: a change of robot, whole
    ui.wait_until(lambda: page.session.robot.id == "planar_2r", "the planar 2R")
    ui.choose(page, "Preset", "Puma 560 (RRRRRR)")
    ui.wait_until(lambda: page.session.robot.id == "puma560", "the Puma 560")
    assert len(TABS) == len(PANELS)
    found, checked = {}, {}
    for tab in TABS:
        ui.open_tab(page, tab)
        page.wait_for_timeout(300)
        _open_contents(page, ui, tab)
        blocks = page.evaluate(_CLIPPED)
        if blocks["out"]:
            found[tab] = blocks["out"]
        checked[tab] = blocks["checked"]
    assert found == {}
    assert checked["Differential"] >= 5 and checked["Inverse"] >= 3 and checked["Derivation"] >= 1, checked
    page.evaluate(_TOO_WIDE)                                    # the check itself sees a clipped table
    assert [name for name, *_ in page.evaluate(_CLIPPED)["out"]] == ["clipping-probe"]
