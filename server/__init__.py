"""Robot Modeling Lab: the server side (models and REST API)."""

__version__ = "0.1.0"
