"""Vibration of the synchronizer mechanism on its shafts (thesis 3.4.7, 4.2.2): the linearized
rigid-body mechanism model (:mod:`~synchrofem.vibration.model`), its spring and contact rates
(:mod:`~synchrofem.vibration.stiffness`), the transient cases of Table 4.1
(:mod:`~synchrofem.vibration.cases`) and the Campbell diagram
(:mod:`~synchrofem.vibration.campbell`). Generic numerics live in :mod:`synchrofem.fe`."""
