"""Finite-element modal core on scikit-fem.

One concept per module:

* :mod:`~synchrofem.fe.materials` — materials (Table 3.5) and Lamé parameters;
* :mod:`~synchrofem.fe.shapes` — small gmsh meshes for verification (box, tube, ring);
* :mod:`~synchrofem.fe.solid` — vector P1/P2 tetrahedral stiffness and consistent mass (cached);
* :mod:`~synchrofem.fe.beam` — 3D Timoshenko beam (hollow shafts of Table 3.6) and lumped
  rigid inertias;
* :mod:`~synchrofem.fe.constraints` — rigid (RBE2) and distributing (RBE3) couplings, joints
  on reference nodes, ties across non-conformal interfaces, all by elimination ``u = T q``;
* :mod:`~synchrofem.fe.eigen` — shift-invert Lanczos on a sparse factorization (PARDISO if
  ``pypardiso`` is installed, SuperLU otherwise), rigid-mode count, backward errors;
* :mod:`~synchrofem.fe.singular` — detection and naming of free mechanisms;
* :mod:`~synchrofem.fe.modal` — the :class:`ModalResult` object (mass-normalized modes,
  participation, effective masses, save/load for modal superposition).
"""


