"""The one matplotlib entry point: the non-interactive Agg backend (figures are files), set
before pyplot is imported. Every module that draws imports ``plt`` from here."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt"]
