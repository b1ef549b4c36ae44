"""The 2D oscillating drop's modal force budget over a run (docs/validation.md, session 15).

Every T/40: the shape amplitude delta = sum_drop V (x^2 - y^2) / (pi R^4), the modal momentum
Pm = sum m v.u and the modal powers Q = sum m a.u of the capillary force (Qst), of the
background pressure's zeroth-order arrangement force -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad W_ij
(Qpb) and of the rest (Qrest: the EOS pressure's gradient part, viscosity), with u the mode's
interior field (x, -y) inside a smooth divergence-free envelope (stream function x y g(r)).
The in-phase parts -dQ/d delta are stiffnesses, in units of Lamb's K = 3 pi sigma R.

    scripts/in-env python scripts/oscillating_drop_force_split.py N [periods=2] [case options key=value ...]

Measured (session 15, the cubic spline at 1.5 dx and c0 = 20 of those defaults -- since session 16
add the arguments kernel=cubic_spline h_factor=1.5 sound_speed=20 (and pb_factor=0.5 at N = 40)
to reproduce -- p_b = 33.3 at both): N = 20: capillary 0.970, p_b +0.214, rest
+0.033; N = 40: 0.939, +0.292, +0.015.  Caveat: the budget does not close: the modal inertia
M_eff (regression of Pm on d delta/dt) comes out 1.64 / 1.46 x the potential flow's, which with
these stiffnesses would predict periods +16 % / +8.5 % against Lamb's where the fits give
+13.9 % / -6.4 %; the stiffness figures are the reliable part.
"""
import math, sys, json
import numpy as np
from psph.config import validate
from psph.parallel.comm import serial
from psph.simulation import Simulation
from psph.validate import two_phase as tp

N = int(sys.argv[1]); opts = dict(kv.split("=", 1) for kv in sys.argv[2:])
out = opts.pop("out", None)
nT = float(opts.pop("periods", 2))
R = tp.OSC_R; T = tp._osc_period_2d()
opts.setdefault("end", str(nT * T))
cfg = validate(tp._osc_build(N, opts))
sim = Simulation(cfg, serial())
R1, R2 = R + 0.06, 0.45
def g_and_dg(r2):
    # g = 1 for r < R1, smooth step to 0 at R2 (in r^2): g(s) with s = (r2 - R1^2)/(R2^2 - R1^2)
    s = np.clip((r2 - R1**2) / (R2**2 - R1**2), 0, 1)
    g = 1 - s**3 * (10 - 15 * s + 6 * s**2)
    dg = -(30 * s**2 - 60 * s**3 + 30 * s**4) / (R2**2 - R1**2)  # dg/d(r2)
    return g, dg
def test_field(X, Y):
    # psi = x y g(r^2): u = (psi_y, -psi_x) = (x g + 2 x y^2 g', -(y g + 2 x^2 y g'))
    g, dg = g_and_dg(X**2 + Y**2)
    return np.stack([X * g + 2 * X * Y**2 * dg, -(Y * g + 2 * X**2 * Y * dg)], -1)
rows = []
every = T / 40
nxt = 0.0
end = cfg["time"]["end"]
while True:
    if sim.t >= nxt - 1e-12:
        sim._begin_step()
        P = sim.P; S = sim.solver
        a = np.zeros((P.n_real, 2)); S.evaluate(P, a, np.zeros(P.n_real), np.zeros(P.n_real) if sim.model.interface == "diffuse" else None)
        ast = np.zeros((P.n_real, 2))
        w, f = S.pair_values()
        if sim.model.interface == "csf":
            S._surface_tension(P, f, ast)
        else:
            S._diffuse_force(P, f, ast, None)
        fl = P.real("kind") == 0
        x = P.real("x")[fl].copy(); v = P.real("v")[fl]; m = P.real("m")[fl]; V = P.real("vol")[fl]
        drop = P.real("phase")[fl] == sim.model.liquid
        c = x[drop].mean(0); x -= c
        u = test_field(x[:, 0], x[:, 1])
        q = x[:, 0] ** 2 - x[:, 1] ** 2
        delta = float((V[drop] * q[drop]).sum() / (math.pi * R ** 4))
        Pm = float((m[:, None] * v * u).sum())
        Qst = float((m[:, None] * ast[fl] * u).sum())
        Qall = float((m[:, None] * a[fl] * u).sum())
        # the background pressure's arrangement (zeroth-order) force: -(p_b/m_i) sum_j (V_i^2 + V_j^2) grad W_ij
        A_ = P.arrays; off, nbr = S.offsets, S.nbr; nr = P.n_real
        I_ = np.repeat(np.arange(nr), np.diff(off[:nr + 1])); J_ = nbr[:off[nr]]
        Vv = A_["vol"]; xx = A_["x"]
        g = ((Vv[I_] ** 2 + Vv[J_] ** 2) * f[:off[nr]])[:, None] * (xx[I_, :2] - xx[J_, :2])
        apb = np.zeros((nr, 2)); np.add.at(apb, I_, g); apb *= -sim.model.p_background / A_["m"][:nr, None]
        Qpb = float((m[:, None] * apb[fl] * u).sum())
        rows.append(dict(t=sim.t, delta=delta, Pm=Pm, Qst=Qst, Qpb=Qpb, Qrest=Qall - Qst - Qpb))
        print(" ".join(f"{k} {v:.5g}" for k, v in rows[-1].items()), flush=True)
        nxt += every
    if sim.t >= end * (1 - 1e-12):
        break
    sim.advance(min(end, nxt))
t = np.array([r["t"] for r in rows]); d = np.array([r["delta"] for r in rows])
Pm = np.array([r["Pm"] for r in rows]); Qs = np.array([r["Qst"] for r in rows]); Qr = np.array([r["Qrest"] for r in rows])
d0 = d - d.mean()
K = -np.polyfit(d, Qs, 1)[0]
ddot = np.gradient(d, t)
Meff = np.polyfit(ddot, Pm, 1)[0]
Kexact = 3 * math.pi * R
# Qrest's parts: in phase with delta (stiffness) and with delta-dot (damping)
A = np.vstack([d, ddot, np.ones_like(d)]).T
(kr, cr, _), *_ = np.linalg.lstsq(A, Qr, rcond=None)
print(f"K_st/K_exact {K / Kexact:.4f}; Qrest: stiffness {-kr / Kexact:+.4f} K_exact, damping coef {-cr:.4g}")
Qp = np.array([r["Qpb"] for r in rows])
(kp, cp, _), *_ = np.linalg.lstsq(A, Qp, rcond=None)
print(f"Q_pb: stiffness {-kp / Kexact:+.4f} K_exact, damping coef {-cp:.4g}; p_b {sim.model.p_background:.4g}")
(ks, cs, _), *_ = np.linalg.lstsq(A, Qs, rcond=None)
print(f"Q_st (3-term fit): stiffness {-ks / Kexact:+.4f}, damping coef {-cs:.4g}")
rho = 1.0
# the interior field u=(x,-y) is the exact mode only inside; Pm_exact = rho int_in |u|^2 + rho int_out u_out.u_in
# (computed numerically on the grid of the exact potential flow):
g = np.linspace(-0.5, 0.5, 2001); X, Y = np.meshgrid(g, g); r2 = X**2 + Y**2; dA = (g[1]-g[0])**2
b = -R**4 / 2; qq = X**2 - Y**2
uo = np.stack([b*(2*X/r2**2 - 4*qq*X/r2**3), b*(-2*Y/r2**2 - 4*qq*Y/r2**3)])
ui = np.moveaxis(test_field(X, Y), -1, 0); inside = r2 < R**2
uex = np.where(inside, ui, uo)
Pex = rho * float(((uex * ui).sum(0)).sum() * dA)
print(f"M_eff {Meff:.5g} vs exact potential flow's {Pex:.5g}: ratio {Meff / Pex:.4f}")
w_pred = math.sqrt(K / Meff); w_ref = 2 * math.pi / T
print(f"omega from K_st/M_eff: {w_pred:.4f} vs Lamb {w_ref:.4f}: period ratio {w_ref / w_pred:.4f}; with Qrest stiffness {w_ref / math.sqrt((K + kr) / Meff):.4f}")
if out:
    json.dump(rows, open(out, "w"))
