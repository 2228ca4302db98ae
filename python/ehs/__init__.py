"""ehs: position control of electro-hydraulic servo actuators, from Python.

Pure-Python parts live here (``ehs.plot``: the figures of ``ehs run`` / ``ehs reproduce`` result
directories). Nothing in this file imports compiled code, so ``import ehs.plot`` works with only
Debian's python3-matplotlib and python3-numpy; a compiled extension module, when built, sits beside
this file and is imported by its own name.
"""

__all__ = ["plot"]
