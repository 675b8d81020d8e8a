"""MERLIN's bar-and-hinge model (Liu & Paulino), for the implicit peers' benchmarks.

* `model`: `MerlinModel`, a model given node by node, bar by bar and hinge by
  hinge, with MERLIN's dihedral convention and laws;
* `dihedral`: MERLIN's dihedral angle on the shared hinge element (its bars and
  hinges are the shared terms of `barhinge.terms`, under MERLIN's laws);
* `builders`: N4B5 and N5B8 element layouts from panels, the same description
  as a barhinge `Scene` (`scene_from_panels`) and MERLIN's Kresling geometry;
* `reference`: the shared reference models of the implicit peers read back.
"""

from .builders import kresling, scene_from_panels
from .model import MerlinModel

__all__ = ["MerlinModel", "kresling", "scene_from_panels"]
