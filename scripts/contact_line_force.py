"""Static contact-line force of the diffuse interface's stress form at a flat wall, for each
way the walls close the Korteweg stress sum (interface.wall_stress).

    scripts/in-env python scripts/contact_line_force.py [WIDTH_IN_DX]

A straight equilibrium profile C = tanh(s / (sqrt 2 eps)) meets the wall y = 0 at an angle
theta through the water (C = +1, on the left), on a 2D lattice (Wendland C2, h = 1.3 dx,
eps = 0.7 dx by default: the bubble scenes').  The walls take the model's wetting colour
(diffuse.wall_colour, applied three times so that the deeper layers see the first), the
colour gradient and the Korteweg stress come from the model's kernels, and the capillary
force is summed over the fluid particles of a box around the line that the interface leaves
through its top.  That sum is the net tangential force on the line: F_x > 0 pushes the
water on along the wall (theta falls), F_x < 0 lets the gas spread; the line is in static
equilibrium where F_x = 0.  Printed for set angles 30, 90, 150 and actual angles 30 ... 150.

Closures: wall (the default: the walls' own stress from their wetting colour), mirror (the
fluid particle's own stress), zero (walls with zero stress: the pair sum's q_i alone).
Session 37, docs/validation.md.  Sigma = 1 (the stress is calibrated like the model's,
diffuse.planar_tension_ratio), so F_x is in units of sigma.
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402

from psph.kernels.neighbours import build_neighbour_list  # noqa: E402
from psph.kernels.smoothing import KERNELS, pair_wf  # noqa: E402
from psph.physics import csf, diffuse  # noqa: E402

DIM = 2
KID = list(KERNELS).index("wendland_c2")
MODES = ("wall", "mirror", "zero")


class Bench:
    """The lattice (dx = 1, four wall layers below y = 0) and its pairs, built once."""

    def __init__(self, eps_dx=0.7, h_dx=1.3):
        dx = 1.0
        self.dx, self.h, self.eps = dx, h_dx * dx, eps_dx * dx
        ax = (np.arange(-90, 90) + 0.5) * dx
        ay = (np.arange(-4, 40) + 0.5) * dx
        self.x = np.ascontiguousarray(np.stack(np.meshgrid(ax, ay, indexing="ij"), axis=-1).reshape(-1, DIM))
        self.n = len(self.x)
        self.kind = (self.x[:, 1] < 0).astype(np.int8)
        self.offsets, self.nbr = build_neighbour_list(self.x, self.n, self.n, 2 * self.h)
        self.w, self.f = pair_wf(KID, DIM, self.h, self.x, self.offsets, self.nbr, self.n)
        self.vol = np.full(self.n, dx ** DIM)
        self.ratio = diffuse.planar_tension_ratio(KID, DIM, self.h, dx, self.eps, 0)
        # sigma = 1: sigma = (2 sqrt 2 / 3) kappa / eps, calibrated like the model's stress
        self.kappa = 3 * self.eps / (2 * math.sqrt(2)) / self.ratio

    def line_force(self, theta_act, theta_set, mode):
        """F_x / sigma on the fluid of a box around the line (> 0: drives the water on)."""
        x, n, kind = self.x, self.n, self.kind
        th = math.radians(theta_act)
        nrm = np.array([-math.sin(th), -math.cos(th)])  # into the water
        C = np.tanh((x @ nrm) / (math.sqrt(2) * self.eps))
        cos_set = math.cos(math.radians(theta_set))
        for _ in range(3):
            diffuse.wall_colour(n, self.offsets, self.nbr, self.w, x, kind, C, cos_set, self.eps, DIM, C)
        gC = np.zeros((n, DIM))
        diffuse.colour_derivatives(n, self.offsets, self.nbr, self.f, x, kind, C, self.vol, KID, self.h, DIM, 0,
                                   np.empty(n), gC)
        q = np.zeros((n, 3, 3))
        csf.volume_stress(n, kind, self.vol, gC, self.kappa, DIM, q, False, mode == "wall")
        a = np.zeros((n, DIM))
        m = self.vol.copy()
        diffuse.force_and_transport(n, self.offsets, self.nbr, self.f, x, kind, m, q, C, np.zeros(n), np.ones(n),
                                    self.vol, KID, self.h, DIM, 0, True, 0.0, a, np.empty(n), mode == "mirror")
        box = (kind == 0) & (x[:, 1] < 20 * self.dx) & (np.abs(x[:, 0]) < 80 * self.dx)
        return float((a[box, 0] * m[box]).sum())

    def equilibrium(self, theta_set, mode, lo=20.0, hi=160.0, tol=0.05):
        """The angle where F_x changes sign from - to + (bisection), None if it does not in [lo, hi] (the interface must leave the box through its top: 20-160 deg)."""
        f_lo, f_hi = self.line_force(lo, theta_set, mode), self.line_force(hi, theta_set, mode)
        if not (f_lo <= 0.0 < f_hi):
            return None
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if self.line_force(mid, theta_set, mode) <= 0.0:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)


def main():
    try:
        eps_dx = float(sys.argv[1]) if len(sys.argv) > 1 else 0.7
    except ValueError:
        sys.exit(f"contact_line_force.py: error: EPS_IN_DX must be a number, not {sys.argv[1]!r}")
    if not 0.3 <= eps_dx <= 3.0:
        sys.exit(f"contact_line_force.py: error: EPS_IN_DX {eps_dx:g} is outside 0.3-3 (the interface width in spacings)")
    b = Bench(eps_dx)
    angles = list(range(30, 151, 15))
    print(f"eps = {eps_dx:g} dx, h = 1.3 dx, Wendland C2; discrete flat tension {b.ratio:.4f} sigma (calibrated out)")
    print("F_x / sigma at theta_act = " + " ".join(f"{a:>6d}" for a in angles) + "   static equilibrium")
    for theta_set in (30.0, 90.0, 150.0):
        for mode in MODES:
            F = [b.line_force(a, theta_set, mode) for a in angles]
            eq = b.equilibrium(theta_set, mode)
            eq_s = f"{eq:.1f} deg" if eq is not None else "none in 20-160"
            print(f"set {theta_set:5.0f}  {mode:6s}             " + " ".join(f"{v:+6.3f}" for v in F) + f"   {eq_s}")
    print("Young's sharp-interface force: sigma (cos theta_set - cos theta_act)")


if __name__ == "__main__":
    main()
