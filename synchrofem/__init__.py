"""synchrofem: finite-element, multibody and DOE framework for gearbox synchronizers.

The Python API is the primary interface; the ``synchrofem`` command is a thin layer over it.
SI units everywhere inside; names carry units where they could be ambiguous (``speed_rpm``).
"""

__version__ = "0.1.0"
