"""Self-contact of a folded sheet: detection of self-intersections and a penalty contact term.

* `barhinge.contact.detect`: pairs of non-adjacent triangles that intersect
  and their penetration depth (`find`, `Intersections`); every `barhinge.Result`
  carries them as ``self_intersections`` and the certificate refuses a state
  that intersects itself.
* `barhinge.contact.term`: the ``contact`` term of a scene (``terms=(...,
  "contact")`` with ``thickness``), a node-to-triangle penalty
  (`barhinge.contact.penalty`) and an edge-to-edge penalty
  (`barhinge.contact.edges`) on skin neighbour lists built by the spatial
  hash of `barhinge.contact.grid`, with a crossing guard for static steps
  (`barhinge.contact.crossing`).
"""

from .detect import Intersections, find
from .term import ContactTerm

__all__ = ["ContactTerm", "Intersections", "find"]
