"""Generic multibody numerics: bodies in generalized coordinates, force and contact elements,
elastic-plastic and regularized Coulomb friction, implicit integration with event-located
contact changes, energy bookkeeping, mobility counts. Nothing here knows about synchronizers
(no import of mesh, catalog, geometry, assembly or shift).

* :mod:`.system` -- coordinates, rigid bodies and superelements, the assembled system;
* :mod:`.laws` -- normal laws (penalty, tabulated), the elastic-plastic and the regularized
  Coulomb laws;
* :mod:`.geometry` -- gap functions (linear, convex polygons, circle on polyline);
* :mod:`.elements` -- actuators, springs, drag, contacts;
* :mod:`.integrate` -- Radau IIA with event location, energy balance;
* :mod:`.mobility` -- Gruebler-Kutzbach and rank-based degrees of freedom.
"""
