"""The JSON batches' compiled passes, the reader (server.api.json_numbers) and the writer (server.api.json_text),
compiled or loaded together: at a batch worker's start, and at the API's beside the kernels (server.api.offload).
It imports no more than they do, for the process of its own that compiles them."""
from __future__ import annotations

from server.api import json_numbers, json_text


def load() -> None:
    """Compile both passes, or load them from numba's cache."""
    json_numbers.load()
    json_text.load()
