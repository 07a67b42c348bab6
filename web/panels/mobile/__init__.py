"""Panel Mobile (chapter 10): a unicycle or a car-like robot on the ground plane, driven with sliders or by a
controller (path following, tracking through a point P and H(X)⁻¹, posture stabilisation, pure pursuit) along
a reference (line, circle, figure-eight, waypoints typed or clicked on the ground).

Everything is computed by ``server.models.mobile`` (one RK4 step per frame when driving, ``simulate_spec`` for a
controller run). The drawing lives under ``session.layer("mobile")`` ("/mobile/..."), on its own grid at z = 0;
it is shown while the panel is in use (any action here shows it and hides the arm; a change of q or of the
robot by another panel hides it again), and the "show" checkbox toggles it by hand. States, inputs, wheel speeds
and errors are plotted with uPlot. Units: SI; angles typed in degrees where the label says so.

Modules: ``form`` (the widgets, read into model inputs), ``drawing`` (the 3D scene), ``text`` (texts made of
model results), ``view`` (what the panel shows, ``session.mobile_view``), ``panel`` (the wiring, ``build``).
"""
from web.panels.mobile.panel import build

__all__ = ["build"]
