"""Synchronizer parts and assemblies as FE systems: the domain recipes above the generic
finite elements of :mod:`synchrofem.fe`.

* :mod:`~synchrofem.assembly.ties` — which surfaces of a synchronizer are bonded in each modal
  state (:func:`tie_pairs`);
* :mod:`~synchrofem.assembly.shafts` — the input and output shafts of Table 3.6 as Timoshenko
  beams with bore couplings, bearings and the applied inertia (:func:`add_shafts`);
* :mod:`~synchrofem.assembly.cases` — a part or assembly meshed (:mod:`synchrofem.mesh`), tied
  and assembled (:class:`CaseModel`), and the constrained system with the rigid-mode count its
  tie/bearing graph allows (:func:`build_case`);
* :mod:`~synchrofem.assembly.superelement` — a part as a Craig-Bampton superelement on the
  axial and torsional face averages of its contact surfaces, in a floating frame
  (:func:`~synchrofem.assembly.superelement.body_superelement`; docs/superelement.md).
"""

from synchrofem.assembly.cases import (
                                       Case,
                                       CaseModel,
                                       build_case,
                                       build_system,
                                       case_model,
                                       clusters,
                                       expected_rigid,
                                       model_from_mesh,
)
from synchrofem.assembly.shafts import BEAM_ELEMENT_M, COUPLINGS, add_shafts
from synchrofem.assembly.ties import tie_pairs

__all__ = ["BEAM_ELEMENT_M", "COUPLINGS", "Case", "CaseModel", "add_shafts", "build_case",
           "build_system", "case_model", "clusters", "expected_rigid", "model_from_mesh",
           "tie_pairs"]
