"""Saved work: robots saved by the API or the lab, under an id any request accepts.

The models know no storage; the API and the lab both go through this package.
"""
from server.storage.robots import load_robot, save_robot

__all__ = ["load_robot", "save_robot"]
