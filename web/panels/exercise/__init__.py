"""Panel Exercise (issue 16): a student opens an exercise by its code, sees its robot and question, types the
answer in the course's notation and is told entry by entry what is right.

- :mod:`.panel` the code, the question, the student's name and "Check" (``server.storage`` exercises);
- :mod:`.form` the answer form of each kind (numbers typed in the GUI's units, converted to SI) and the grid of
  the answer with its wrong entries highlighted;
- :mod:`.statement` the question in the session's language and its data (q in degrees, T, K_v, K_a).
"""
from web.panels.exercise.panel import build

__all__ = ["build"]
