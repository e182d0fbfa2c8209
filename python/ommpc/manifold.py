"""Manifolds with the C++ conventions (docs/manifolds.md).

* ``SO3``: right perturbations, ``x [+] d = x Exp(d)``, ``y [-] x = Log(x^-1 y)``,
  ``x (+) v = x Exp(v)``, ``G_x = Exp(-v)``, ``G_f = J_r(v)``. Rotations are unit quaternions as
  arrays ``(w, x, y, z)`` -- scalar first (Eigen's constructor order; Eigen stores
  ``x, y, z, w`` internally, Python always gets ``w`` first) -- or (3, 3) rotation matrices as
  arguments. Non-unit quaternions and non-orthonormal matrices raise ``NotOnManifoldError``.
* ``S2``: unit 3-vectors, tangent vectors in ``S2.tangent_basis(x)``.
* ``SO2``: angles (rad) wrapped to (-pi, pi].
* ``Surface``: z = F(x, y) from a built-in name or a file; points (x, y, F(x, y)).
"""

from . import _ommpc
from ._util import export

export(__name__, globals(), _ommpc.manifold, ["SO3", "S2", "SO2", "Surface"])

__all__ = ["SO3", "S2", "SO2", "Surface"]
