"""The projector theme keeps every control inside the window and the 3D view full width (issue 13): the text and
controls grow (Mantine's --mantine-scale) instead of a CSS zoom that pushed the panel off-screen."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.ui

# Every shown control: its box lies inside the window, or inside the panel's own scroll container (then the
# container itself lies inside the window and the control is reached by scrolling).
_LAYOUT = """() => {
  const W = innerWidth, H = innerHeight, out = [];
  const canvas = document.querySelector("canvas").getBoundingClientRect();
  const scroller = document.querySelector(".mantine-Paper-root .mantine-ScrollArea-viewport");
  const s = scroller.getBoundingClientRect();
  for (const e of document.querySelectorAll(".mantine-Paper-root input, .mantine-Paper-root button, .mantine-Paper-root label, .mantine-Paper-root [role=tab]")) {
    const b = e.getBoundingClientRect();
    if (b.width === 0 || b.height === 0) continue;            // not shown (another tab's)
    const inWindow = b.left >= -1 && b.right <= W + 1 && b.top >= -1 && b.bottom <= H + 1;
    const scrolled = scroller.contains(e) && b.left >= s.left - 1 && b.right <= s.right + 1;
    if (!inWindow && !scrolled) out.push([e.tagName, (e.textContent || e.value || "").slice(0, 30), b.left, b.right, b.top]);
  }
  // a number or a chosen option wider than its box is cut: the class reads "0.0" for 0.02
  const clipped = [...document.querySelectorAll(".mantine-Paper-root .mantine-NumberInput-input, .mantine-Paper-root .mantine-Select-input")]
    .filter(e => e.clientWidth > 0 && e.scrollWidth > e.clientWidth + 1).map(e => e.value);
  return {canvas: [canvas.left, canvas.width], scroller: [s.left, s.right, s.top, s.bottom], W, H, outside: out, clipped,
          font: parseFloat(getComputedStyle(document.querySelector(".mantine-Paper-root label")).fontSize)};
}"""


def _layout(page):
    return page.evaluate(_LAYOUT)


@pytest.mark.parametrize("size", [(1280, 720), (1920, 1080)], ids=["1280x720", "1920x1080"])
def test_the_projector_theme_keeps_every_control_in_view_and_the_canvas_full_width(lab_page, ui, size):
    page = lab_page
    page.set_viewport_size({"width": size[0], "height": size[1]})
    plain = _layout(page)
    ui.row(page, "Presentation").get_by_role("checkbox").click()
    ui.wait_until(lambda: page.session.presentation, "the presentation theme")
    ui.wait_until(lambda: _layout(page)["font"] > 1.3 * plain["font"], "the larger text")
    for tab in ("Robot", "Geometric", "Inverse", "Dynamics", "Trajectory", "Mobile"):
        ui.open_tab(page, tab)
        page.wait_for_timeout(300)
        big = _layout(page)
        assert big["outside"] == [], f"{tab}: controls outside the window"
        assert big["clipped"] == [], f"{tab}: values cut by their box"
        assert big["canvas"] == [0, size[0]], "the 3D view spans the whole window"
        left, right, top, bottom = big["scroller"]
        assert 0 <= left and right <= size[0] and 0 <= top and bottom <= size[1]
    # the switch that turns the theme off is reachable, and turns it off
    box = ui.row(page, "Presentation").get_by_role("checkbox")
    box.scroll_into_view_if_needed()
    box.click()
    ui.wait_until(lambda: not page.session.presentation, "the theme off again")
