"""Derive the walker's equations of motion with sympy and write the numeric code.

Run from the repository root (``scripts/derive_equations.py`` calls ``main``)::

    python scripts/derive_equations.py            # rewrite src/passivewalk/model/_generated.py
    python scripts/derive_equations.py --check    # exit 1 if the committed file differs

Model and conventions: ``docs/model.md``.  Every
quantity is non-dimensional (leg mass 1, leg length 1, g = 1).

Derivation (Kane's method in matrix form)
-----------------------------------------
Generalized coordinates q = (phi, psi, theta_st, theta_sw); generalized speeds
u = dq/dt.  The rolling constraint is built into the velocities: the centre C_A
of the stance torus's tube-centre circle (radius R1, tube radius R2; R2 = 0 is
the disc, R1 = 0 the sphere, R1 = R2 = 0 the point foot) sits at
C_A - P_A = R2 n + R1 uhat above the contact P_A, with n = e_z the slope normal
and uhat = (n - (a.n) a) / |n - (a.n) a| the unit vector in the foot's plane
closest to n.  With the hinge axis a = Rz(phi) Rx(psi) e_y, uhat is exactly
Rz(phi) Rx(psi) e_z and |n - (a.n) a| = cos(psi), so no division (and no
singular derivative at R1 = 0) appears.  The contact material point is at rest,
so v_CA = w_A x (C_A - P_A), and every velocity is v = J(q) u with J the
partial velocities.  Kane's
equations sum_i J_i^T (F_i - m a_i) = 0 with a_i = J_i du/dt + (dJ_i/dt) u give
M(q) du/dt = F(q, u):

    M = sum_i  Jv_i^T Jv_i + Jw_i^T I_i Jw_i
    F = sum_i  Jv_i^T (g - bv_i) - Jw_i^T (I_i bw_i + w_i x I_i w_i)

with angular velocities w_i and inertia tensors I_i in each leg's body frame,
bv_i = (dJv_i/dt) u and bw_i = (dJw_i/dt) u.  No contact torque, frictionless
hinge: only gravity does work.

The generated module contains only arithmetic and numpy's sin/cos, so the same
source runs as plain Python (the reference path) and under numba, both for
float64 and complex128 arguments (complex-step derivatives).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

TARGET = Path(__file__).resolve().parent / "_generated.py"

PARAM_NAMES = ("alpha", "W", "R1", "R2", "Xcm", "Ycm", "Zcm",
               "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")


def Rx(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def Ry(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def Rz(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def derive():
    """Return a dict name -> (list of argument names, sympy Matrix)."""
    q = sp.symbols("q0:4")          # phi, psi, theta_st, theta_sw
    u = sp.symbols("u0:4")          # their rates
    ud = sp.symbols("ud0:4")        # their second derivatives (for the contact force)
    P = sp.symbols(PARAM_NAMES)
    alpha, W, R1, R2, Xcm, Ycm, Zcm, Ixx, Iyy, Izz, Ixy, Ixz, Iyz = P
    phi, psi, th_st, th_sw = q
    ex, ey, ez = sp.eye(3)[:, 0], sp.eye(3)[:, 1], sp.eye(3)[:, 2]

    g = sp.Matrix([sp.sin(alpha), 0, -sp.cos(alpha)])
    E = Rz(phi) * Rx(psi)                       # yaw-bank frame; its y axis is the hinge
    RA = E * Ry(th_st)
    RB = RA * Ry(th_sw - sp.pi)
    a = E * ey                                   # hinge axis (= RA e_y = RB e_y)
    # (n - (a.n) a) / |n - (a.n) a| with n = e_z: E e_z exactly (|.| = cos(psi) > 0).
    uhat = E * ez
    n = ez

    # Positions relative to the stance contact point P_A (origin of this frame).
    # C: centre of the torus's tube-centre circle, body point (0, 0, R1 + R2).
    CA = R2 * n + R1 * uhat
    OA = CA - RA * sp.Matrix([0, 0, R1 + R2])
    GA = OA + RA * sp.Matrix([Xcm, Ycm, Zcm])
    HA = OA + RA * ez
    HB = HA - W * a
    OB = HB - RB * ez
    GB = OB + RB * sp.Matrix([Xcm, -Ycm, Zcm])
    CB = OB + RB * sp.Matrix([0, 0, R1 + R2])
    PB = CB - R1 * uhat - R2 * n                 # lowest point of B's torus (same plane normal a)

    # Angular velocities: world frame and body frames.
    wA = ez * u[0] + Rz(phi) * ex * u[1] + E * ey * u[2]
    wB = wA + a * u[3]
    wA_b = sp.simplify(RA.T * wA)
    wB_b = sp.simplify(RB.T * wB)

    def cross(x, y):
        return x.cross(y)

    # Velocities with the rolling constraint built in.
    vCA = cross(wA, CA)                          # = w_A x (C_A - P_A), P_A material point at rest
    vGA = vCA + cross(wA, GA - CA)
    vHB = vCA + cross(wA, HB - CA)
    vGB = vHB + cross(wB, GB - HB)

    uvec = sp.Matrix(u)

    def jac(v):
        return v.jacobian(uvec)

    def bias(v):
        # (dJ/dt) u = sum_j dv/dq_j * dq_j/dt with dq/dt = u
        return sum((v.diff(qj) * uj for qj, uj in zip(q, u)), sp.zeros(3, 1))

    I_A = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    Mir = sp.diag(1, -1, 1)
    I_B = Mir * I_A * Mir

    JvA, JvB, JwA, JwB = jac(vGA), jac(vGB), jac(wA_b), jac(wB_b)
    bvA, bvB, bwA, bwB = bias(vGA), bias(vGB), bias(wA_b), bias(wB_b)

    Mmat = JvA.T * JvA + JvB.T * JvB + JwA.T * I_A * JwA + JwB.T * I_B * JwB
    Fvec = (JvA.T * (g - bvA) + JvB.T * (g - bvB)
            - JwA.T * (I_A * bwA + cross(wA_b, I_A * wA_b))
            - JwB.T * (I_B * bwB + cross(wB_b, I_B * wB_b)))

    # Swing-foot height and its rate.
    h_sw = sp.Matrix([PB[2]])
    h_rate = h_sw.jacobian(sp.Matrix(q)) * uvec

    # Angular momenta (world frame), linear in u.
    wA_w = wA
    wB_w = wB
    IA_w = RA * I_A * RA.T
    IB_w = RB * I_B * RB.T

    def ang_mom(G, v, Iw, w, about):
        return cross(G - about, v) + Iw * w

    L_about = lambda pt: ang_mom(GA, vGA, IA_w, wA_w, pt) + ang_mom(GB, vGB, IB_w, wB_w, pt)
    LA_hinge = (a.T * ang_mom(GA, vGA, IA_w, wA_w, HA))[0, 0]
    LB_hinge = (a.T * ang_mom(GB, vGB, IB_w, wB_w, HB))[0, 0]
    pre = sp.Matrix.vstack(L_about(PB), sp.Matrix([LA_hinge]))
    post = sp.Matrix.vstack(L_about(sp.zeros(3, 1)), sp.Matrix([LB_hinge]))
    Kpre = pre.jacobian(uvec)
    Kpost = post.jacobian(uvec)

    # Heading invariance: the slope normal is e_z, so every position, velocity and
    # angular momentum above is Rz(phi) times its value at phi = 0.  Hence M, the
    # velocity-dependent part of F and the impact momenta in the yaw frame (world axes
    # turned by phi about e_z) do not depend on phi at all: evaluate them at phi = 0
    # (exact, and far fewer operations).  Only gravity seen from the yaw frame,
    # g_yaw = Rz(phi)^T g, depends on phi.  The impact relation Kpost u' = S Kpre u
    # holds in yaw axes too (the mirror maps Rz(phi) to Rz(-phi)).
    Fgrav = (JvA.T + JvB.T) * g
    g_yaw = Rz(phi).T * g
    Fgrav_yaw = (JvA.subs(phi, 0).T + JvB.subs(phi, 0).T) * g_yaw
    Mmat = Mmat.subs(phi, 0)
    Fvec = (Fvec - Fgrav).subs(phi, 0) + Fgrav_yaw
    Kpre = Kpre.subs(phi, 0)
    Kpost = Kpost.subs(phi, 0)

    # Contact force on the stance foot: sum m a_G - sum m g.
    udv = sp.Matrix(ud)
    aGA = JvA * udv + bvA
    aGB = JvB * udv + bvB
    # The legs' accelerations in yaw axes do not depend on phi (heading invariance, as
    # below): evaluate them at phi = 0 and turn the sum back to slope axes.
    Fc = Rz(phi) * (aGA + aGB).subs(phi, 0) - 2 * g

    # Energy: kinetic, and potential relative to the stance contact point
    # (add -2 sin(alpha) x_PA for the full potential).
    T = (vGA.dot(vGA) + vGB.dot(vGB) + wA_b.dot(I_A * wA_b) + wB_b.dot(I_B * wB_b)) / 2
    Vrel = -(g.dot(GA) + g.dot(GB))

    pts = sp.Matrix.hstack(CA, GA, HA, HB, GB, CB, PB)     # 3 x 7
    vels = sp.Matrix.hstack(vCA, vGA, vGB, wA_w, wB_w)     # 3 x 5
    frames = sp.Matrix.hstack(RA, RB)                       # 3 x 6

    qa, qua = ["q"], ["q", "u"]
    return {
        "eom": (qua, {"M": Mmat, "F": Fvec}),
        "eom_derivatives": (qua, {"M": Mmat, "F": Fvec},
                            {"dM": ("M", q), "dFq": ("F", q), "dFu": ("F", u)}),
        "swing_height": (qa, {"out": h_sw}),
        "swing_height_rate": (qua, {"out": h_rate}),
        "swing_height_gradient": (qa, {"out": h_sw.jacobian(sp.Matrix(q)).T}),
        "impact_pre": (qa, {"K": Kpre}),
        "impact_post": (qa, {"K": Kpost}),
        "impact_pre_derivatives": (qa, {"K": Kpre}, {"dK": ("K", q)}),
        "impact_post_derivatives": (qa, {"K": Kpost}, {"dK": ("K", q)}),
        "contact_force": (["q", "u", "ud"], {"out": Fc}),
        "energy": (qua, {"out": sp.Matrix([T, Vrel])}),
        "points": (qa, {"out": pts}),
        "velocities": (qua, {"out": vels}),
        "frames": (qa, {"out": frames}),
    }, (q, u, ud, P)


DOCS = {
    "eom": "Mass matrix M (4, 4) and forcing F (4,) of the stance phase: M du/dt = F.",
    "eom_derivatives": ("M, F as in eom, and their derivatives by forward-mode differentiation\n"
                        "    of the same code: dM[k, r, c] = dM[r, c]/dq_k (4, 4, 4),\n"
                        "    dFq[k, r] = dF[r]/dq_k (4, 4), dFu[k, r] = dF[r]/du_k (4, 4)."),
    "swing_height": "Height h_sw of the swing foot's lowest point above the slope; out shape (1,).",
    "swing_height_rate": "d h_sw / dt; out shape (1,).",
    "swing_height_gradient": "Gradient of h_sw with respect to q; out shape (4,).",
    "impact_pre_derivatives": ("K as in impact_pre and its derivatives by forward-mode "
                               "differentiation\n    of the same code: dK[k, r, c] = "
                               "dK[r, c]/dq_k (4, 4, 4)."),
    "impact_post_derivatives": ("K as in impact_post and its derivatives by forward-mode "
                                "differentiation\n    of the same code: dK[k, r, c] = "
                                "dK[r, c]/dq_k (4, 4, 4)."),
    "impact_pre": ("K (4, 4): [total angular momentum about the swing contact point P_B "
                   "(yaw-frame x, y, z: world axes turned by phi about the slope normal); "
                   "stance leg's angular momentum about the hinge axis through its hip] = K u."),
    "impact_post": ("K (4, 4): [total angular momentum about the stance contact point "
                    "(yaw-frame x, y, z, see impact_pre); swing leg's angular momentum about "
                    "the hinge axis through its hip] = K u."),
    "contact_force": ("Force of the ground on the stance foot (world x, y, z), out shape (3,):\n"
                      "    sum over legs of (a_G - g), a_G = Jv ud + (dJv/dt) u the absolute "
                      "accelerations of the centres of mass."),
    "energy": "out (2,): kinetic energy T and potential relative to the stance contact point.",
    "points": ("out (3, 7), columns: C_A, G_A, H_A, H_B, G_B, C_B, P_B relative to the "
               "stance contact point, world axes\n    (C: centre of a foot's tube-centre "
               "circle, body point (0, 0, R1 + R2); H: hip; G: centre of mass;\n    P_B: lowest "
               "point of the swing foot)."),
    "velocities": "out (3, 5), columns: v_CA, v_GA, v_GB, w_A, w_B (world axes).",
    "frames": "out (3, 6): R_A then R_B (body-to-world rotation matrices).",
}


def _forward_mode(repl, outputs, wrt):
    """Forward-mode differentiation of straight-line code.

    repl : [(symbol, expr)] assignments in order; outputs : [expr] in terms of
    them.  Returns (new assignments, {(output index, w): derivative expr}),
    where each intermediate's derivative with respect to each w in ``wrt`` is
    a new symbol d<x>_<w> (only where it is not identically zero).
    """
    dsym = {}
    lines = []
    wrt = list(wrt)

    def d_of(e, w):
        terms = []
        for s in e.free_symbols:
            if s == w:
                terms.append(e.diff(s))
            elif (s, w) in dsym:
                terms.append(e.diff(s) * dsym[(s, w)])
        return sp.Add(*terms) if terms else sp.S.Zero

    for sym, e in repl:
        for w in wrt:
            d = d_of(e, w)
            if d != 0:
                ds = sp.Symbol(f"d{sym.name}_{w.name}")
                dsym[(sym, w)] = ds
                lines.append((ds, d))
    outs = {}
    for i, e in enumerate(outputs):
        for w in wrt:
            outs[(i, w)] = d_of(e, w)
    return lines, outs


def _forward_mode_loop(repl, outputs, wrt, stores, pr, prefix, indent="        "):
    """Forward-mode differentiation of straight-line code, as the body of a loop over
    the directions ``wrt`` ({symbol: value of the loop index ``k``}).

    repl : [(symbol, expr)] assignments in order; outputs : [expr] in terms of them;
    stores : [(target, output index)], the derivative of that output is stored to
    target.  The tangent program is written once, for a generic direction: the seed
    t_<w> of each w in ``wrt`` is 1.0 in direction k == its index and 0.0 otherwise,
    and each intermediate x that depends on some w gets a tangent t_<x> = sum over
    its operands s of dx/ds t_<s>; the tangent expressions' common subexpressions
    (e.g. the products of the other factors of a product) are eliminated into
    temporaries <prefix>N, each emitted just before its first use.  (numba's type
    inference costs per source operation, so one generic direction in a loop, with
    as few operations as possible, compiles several times faster than one unrolled
    statement per direction; the loop-invariant partial derivatives are hoisted by
    the compiler.)  Returns the lines of the loop body.
    """
    tan = {w: sp.Symbol(f"t_{w.name}") for w in wrt}
    lines = [f"{indent}{tan[w]} = 1.0 if k == {i} else 0.0" for w, i in wrt.items()]

    def d_of(e):
        terms = [e.diff(s) * tan[s] for s in e.free_symbols if s in tan]
        return sp.Add(*terms) if terms else sp.S.Zero

    targets, exprs = [], []
    for sym, e in repl:
        d = d_of(e)
        if d != 0:
            tan[sym] = sp.Symbol(f"t_{sym.name}")
            targets.append(str(tan[sym]))
            exprs.append(d)
    for target, i in stores:
        targets.append(target)
        exprs.append(d_of(outputs[i]))
    temps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), optimizations="basic")
    temp_index = {t: j for j, (t, _e) in enumerate(temps)}
    emitted = set()

    def emit_temps(e):
        need, stack = set(), [e]
        while stack:
            for s in stack.pop().free_symbols:
                if s in temp_index and s not in emitted and s not in need:
                    need.add(s)
                    stack.append(temps[temp_index[s]][1])
        for j in sorted(temp_index[s] for s in need):
            t, te = temps[j]
            lines.append(f"{indent}{t} = {pr(te)}")
            emitted.add(t)

    for target, e in zip(targets, reduced):
        emit_temps(e)
        lines.append(f"{indent}{target} = {pr(e)}")
    return lines


def _n_dependents(repl, w):
    """How many of the assignments ``repl`` depend (transitively) on the symbol w."""
    dep = {w}
    for sym, e in repl:
        if e.free_symbols & dep:
            dep.add(sym)
    return len(dep) - 1


def _deriv_stores(dname, k, shape, base, deriv, pr, indent):
    """Lines storing the derivatives deriv(i) of output entries base + i into dname[k, ...]."""
    out = []
    for r in range(shape[0]):
        for c in range(shape[1]):
            idx = f"{k}, {r}, {c}" if shape[1] > 1 else f"{k}, {r}"
            out.append(f"{indent}{dname}[{idx}] = {pr(deriv(base + r * shape[1] + c))}")
    return out


def _code_for(name, args, outputs, syms, derivs=None):
    q, u, ud, P = syms
    derivs = derivs or {}
    exprs, shapes, names, offsets = [], [], [], {}
    for oname, mat in outputs.items():
        names.append(oname)
        shapes.append(mat.shape)
        offsets[oname] = len(exprs)
        exprs.extend(list(mat))
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    printer = PythonCodePrinter({"fully_qualified_modules": False, "standard": "python3"})

    def pr(e):
        return printer.doprint(e)

    lines = []
    sig = ", ".join(args + ["p"] + names + list(derivs))
    lines.append(f"def {name}({sig}):")
    doc = DOCS[name]
    lines.append(f'    """{doc}\n\n    Arguments: {", ".join(args)} (4,) each, p (13,) in PARAM_NAMES order;\n'
                 f'    outputs are filled in place.  Generated: do not edit.\n    """')
    used = set().union(*(e.free_symbols for e in exprs))
    unknown = used - set(q) - set(u) - set(ud) - set(P)
    if unknown:  # a symbol with no value would be a NameError at run time
        raise ValueError(f"{name}: unexpected free symbols {sorted(map(str, unknown))}")
    for arg, group in (("q", q), ("u", u), ("ud", ud)):
        if arg in args:
            for i, s in enumerate(group):
                if s in used:
                    lines.append(f"    {s.name} = {arg}[{i}]")
    for i, s in enumerate(P):
        if s in used:
            lines.append(f"    {s.name} = p[{i}]")
    for sym, e in repl:
        lines.append(f"    {sym} = {pr(e)}")
    k = 0
    for oname, shape in zip(names, shapes):
        for r in range(shape[0]):
            for c in range(shape[1]):
                idx = f"{r}, {c}" if shape[1] > 1 else f"{r}"
                lines.append(f"    {oname}[{idx}] = {pr(reduced[k])}")
                k += 1
    # Derivatives: one loop over the directions of each group of derivative outputs
    # that share their variables (dM and dFq: q; dFu: u).
    groups = {}
    for dname, (src, ws) in derivs.items():
        groups.setdefault(tuple(ws), []).append((dname, src))
    for ws, outs in groups.items():
        # A direction few intermediates depend on (phi: only gravity's) is unrolled with
        # its zero terms dropped; the others share one loop.
        dense = [w for w in ws if _n_dependents(repl, w) > len(repl) // 10]
        for w in ws:
            if w in dense:
                continue
            dl, do = _forward_mode(repl, reduced, [w])
            lines.extend(f"    {sym} = {pr(e)}" for sym, e in dl)
            for dname, src in outs:
                lines.extend(_deriv_stores(dname, ws.index(w), shapes[names.index(src)],
                                           offsets[src], lambda i: do[(i, w)], pr, "    "))
        if not dense:
            continue
        idx = [ws.index(w) for w in dense]
        rng = (f"range({idx[0]}, {idx[-1] + 1})" if idx == list(range(idx[0], idx[-1] + 1))
               else repr(tuple(idx)))
        lines.append(f"    for k in {rng}:")
        stores = []
        for dname, src in outs:
            shape = shapes[names.index(src)]
            for r in range(shape[0]):
                for c in range(shape[1]):
                    at = f"k, {r}, {c}" if shape[1] > 1 else f"k, {r}"
                    stores.append((f"{dname}[{at}]", offsets[src] + r * shape[1] + c))
        lines.extend(_forward_mode_loop(repl, reduced, dict(zip(dense, idx)), stores, pr,
                                        f"{dense[0].name[0]}t"))
    return "\n".join(lines)


def generate() -> str:
    funcs, syms = derive()
    parts = [
        '"""Equations of motion of the passive walker, generated by scripts/derive_equations.py.',
        "",
        "Do not edit: regenerate with `python scripts/derive_equations.py`.",
        "Only arithmetic and numpy's sin/cos appear, so each function runs as plain",
        "Python and under numba (float64 or complex128).",
        '"""',
        "",
        "from numpy import cos, sin",
        "",
        f"PARAM_NAMES = {PARAM_NAMES!r}",
        "",
    ]
    for name, spec in funcs.items():
        parts.append("")
        parts.append(_code_for(name, *spec[:2], syms, *spec[2:]))
        parts.append("")
    text = "\n".join(parts)
    text = text.replace("math.pi", "3.141592653589793")
    return text.rstrip() + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed file")
    ap.add_argument("--output", type=Path, default=TARGET)
    args = ap.parse_args(argv)
    text = generate()
    if args.check:
        old = args.output.read_text() if args.output.exists() else ""
        if old != text:
            print(f"{args.output} is out of date: run scripts/derive_equations.py", file=sys.stderr)
            return 1
        print("generated code is up to date")
        return 0
    args.output.write_text(text)
    print(f"wrote {args.output} ({len(text.splitlines())} lines)")
    return 0


def lambdified_eom():
    """The obvious baseline: ``sympy.lambdify`` of M and F (no common subexpressions),
    as ``f(q, u, p) -> (M, F)``.  Takes ~10 s (the derivation)."""
    funcs, (q, u, _ud, P) = derive()
    _, outs = funcs["eom"][:2]
    return sp.lambdify((q, u, P), [outs["M"], outs["F"]], modules="numpy")


if __name__ == "__main__":
    sys.exit(main())
