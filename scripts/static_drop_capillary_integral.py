"""What the DI static drop's pressure jump is made of (docs/validation.md, "Session 11:
the reference radius"): runs `validate static_drop` (2D, diffuse) and prints, every 0.05,

    jump      the case's pressure jump (mean p inside r < R_e/2 minus outside r > 1.5 R_e)
    RC        equivalent radius of the model's own drop, C > 0
    S         kappa' sum_i V_i |grad C_i|^2 / (2 pi RC) / sigma: the discrete surface tension of
              the Korteweg stress form (the jump of the traceless stress is kappa' int C'^2/r dr;
              kappa' = kappa x the stress's calibration factor, interface.tension_calibration)
    cin/cout  mean C inside r < R_e/2 / outside r > 1.5 R_e (Gibbs-Thomson: 1 + d, -1 + d,
              d = sigma / (4 beta R))
    band_eps  width of the band |C| < 0.76 over that of the tanh of width eps (2 sqrt2 eps)
    J0, J1    the radial integral int f_r dr over 0.5 R_e < r < 1.5 R_e of the SPH pressure
              force (Hu & Adams, -(1/m_i) sum_j (V_i^2 + V_j^2) p_ij grad W_ij), in units of
              sigma / RC, split into its zeroth-order (arrangement) part
              a0_i = -(p_i / m_i) sum_j (V_i^2 + V_j^2) grad W_ij, zero on a regular arrangement,
              and the gradient part a1_i = -(1/m_i) sum_j (V_i^2 + V_j^2) (p_ij - p_i) grad W_ij
              (~ the jump);
              at rest J0 + J1 balances the capillary force's integral: J0 > 0 is the part of
              the surface tension that the particle arrangement under the background
              pressure carries instead of the pressure jump (session 13)

    scripts/in-env python scripts/static_drop_capillary_integral.py N [--opt KEY=VALUE ...] [--json F]

(--opt as for `python -m psph validate`; stop=T ends the run at T; --every DT the sample interval,
0.05 by default: keep it incommensurate with the pressure's ringing, whose period in this box is
about 0.05, or single samples alias it: --every 0.0137 for window means.)
"""
import argparse
import json
import math

import numpy as np
from mpi4py import MPI

from psph.config import validate
from psph.parallel.comm import Comm
from psph.simulation import Simulation
from psph.solver import pair_wf_into
from psph.validate import two_phase as tp


def pressure_force_split(sim, centre, Re):
    """(J0, J1): the radial integrals of the arrangement and gradient parts of the momentum
    equation's pressure force (Hu & Adams: -(1/m_i) sum_j (V_i^2 + V_j^2) p_ij grad W_ij,
    p_ij the density-weighted mean, psph/physics/momentum.py) over the interface band,
    sum_i m_i a_i . r_hat / (2 pi r_i) (docstring above)."""
    P, S, m = sim.P, sim.solver, sim.model
    A, n = P.arrays, P.n_real
    x, p, rho, V, kind = A["x"], A["p"], A["rho"], A["vol"], A["kind"]
    off, nbr = S.offsets, S.nbr
    w, f = np.empty(nbr.shape[0]), np.empty(nbr.shape[0])
    pair_wf_into(m.kid, m.dim, m.h, x, off, nbr, n, w, f)
    I = np.repeat(np.arange(n), np.diff(off[:n + 1]))
    J = nbr[: off[n]]
    s = (V[I] ** 2 + V[J] ** 2)[:, None] * f[: off[n], None] * (x[I] - x[J])  # (V_i^2 + V_j^2) grad_i W_ij
    pij = (rho[J] * p[I] + rho[I] * p[J]) / (rho[I] + rho[J])
    a0 = np.zeros((n, m.dim))
    np.add.at(a0, I, -p[I, None] * s)
    a1 = np.zeros((n, m.dim))
    np.add.at(a1, I, -(pij - p[I])[:, None] * s)
    d = x[:n] - centre
    r = np.sqrt((d ** 2).sum(axis=1))
    band = (kind[:n] == 0) & (r > 0.5 * Re) & (r < 1.5 * Re)
    rh = d[band] / r[band, None]
    wgt = 1.0 / (2.0 * math.pi * r[band])  # (m_i a_i = the sums above)
    return float((wgt * (a0[band] * rh).sum(axis=1)).sum()), float((wgt * (a1[band] * rh).sum(axis=1)).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("N", type=int)
    ap.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json")
    ap.add_argument("--every", type=float, default=0.05)
    a = ap.parse_args()
    if not a.every > 0:
        ap.error(f"--every must be > 0, got {a.every:g}")
    opts = dict(kv.split("=", 1) for kv in a.opt)
    opts.setdefault("model", "diffuse")
    stop = opts.pop("stop", None)
    cfg = validate(tp._static_build(a.N, opts))
    sim = Simulation(cfg, Comm(MPI.COMM_SELF))
    m = sim.model
    print(f"eps {m.eps:g} kappa {m.kappa:g} beta {m.beta:g} M {m.mobility:g} dx {m.dx:g} h {m.h:g}", flush=True)
    t_end = float(stop) if stop is not None else cfg["time"]["end"]
    every, nxt, rows = a.every, 0.0, []
    while True:
        if sim.t >= nxt - 1e-12:
            P = sim.P
            fl = P.real("kind") == 0
            x, v, p, _, drop = tp._drop_state(sim)
            jump, Re = tp._jump(x, p, drop, m.dx, 2)
            C, V, g = P.real("C")[fl], P.real("vol")[fl], P.real("gC")[fl]
            RC = math.sqrt(V[C > 0].sum() / math.pi)
            S = m.kappa * m.tension_scale * (V * (g ** 2).sum(axis=1)).sum() / (2 * math.pi * RC)
            r = np.sqrt(((x - x[drop].mean(axis=0)) ** 2).sum(axis=1))
            band = V[np.abs(C) < 0.76].sum() / (2 * math.pi * RC)
            row = dict(t=sim.t, jump=jump, Re=Re, RC=RC, S=S / m.sigma, cin=float(C[r < 0.5 * Re].mean()),
                       cout=float(C[r > 1.5 * Re].mean()), band_eps=band / (2 * math.sqrt(2) * m.eps))
            J0, J1 = pressure_force_split(sim, x[drop].mean(axis=0), Re)
            row.update(J0=J0 * RC / m.sigma, J1=J1 * RC / m.sigma)
            rows.append(row)
            print(" ".join(f"{k} {val:.5g}" for k, val in row.items()), flush=True)
            nxt += every
        if sim.t >= t_end * (1 - 1e-12):
            break
        sim.advance(min(t_end, nxt))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=0)


if __name__ == "__main__":
    main()
