"""Names, symbols and units of the walker's parameters and state: the one table.

Every layer reads its names from here: the dataset's columns and their units
(:mod:`passivewalk.study.dataset`), the CLI's state printout, the basin code's
coordinates, the figures' axis labels (mathtext) and the report's captions
(plain Unicode).  The model is non-dimensional (m = l = g = 1): lengths in l,
times in sqrt(l/g), angles in rad, inertias in m l^2.
"""

from __future__ import annotations

from passivewalk.model.parameters import PARAM_NAMES

__all__ = ["PARAM_NAMES", "STATE_NAMES", "LENGTH", "INERTIA", "TIME", "RATE", "PARAM_UNITS",
           "STATE_UNITS", "SYMBOLS", "UNITS", "MATH_STATE", "MATH_PARAM"]

#: State components q (post-heelstrike section), the paper's order.
STATE_NAMES = ("phi", "psi", "theta_st", "theta_sw", "dphi", "dpsi", "dtheta_st", "dtheta_sw")

LENGTH = "l (leg length)"
INERTIA = "m l^2"
TIME = "sqrt(l/g)"
RATE = "rad / sqrt(l/g)"

#: Unit and meaning of every parameter (dataset column metadata).
PARAM_UNITS = {
    "alpha": ("rad", "slope angle (walker goes downhill in +x)"),
    "W": (LENGTH, "hip width: distance between the legs' hip points along the hinge"),
    "R1": (LENGTH, "disc-foot radius"),
    "R2": (LENGTH, "torus tube radius (0: disc feet)"),
    **{f"{a.upper()}cm": (LENGTH, f"left leg's centre of mass, body {a} ({d})")
       for a, d in (("x", "forward"), ("y", "left"), ("z", "up the leg"))},
    "Ixx": (INERTIA, "left leg's inertia tensor about its centre of mass, xx"),
    **{f"I{ab}": (INERTIA, f"left leg's inertia tensor, {ab}")
       for ab in ("yy", "zz", "xy", "xz", "yz")},
}
#: Unit and meaning of every state component (dataset column metadata).
STATE_UNITS = {
    "phi": ("rad", "q*: heading of the stance leg, R_A = Rz(phi) Rx(psi) Ry(theta_st)"),
    "psi": ("rad", "q*: bank of the stance leg"),
    "theta_st": ("rad", "q*: pitch of the stance leg (positive: tilted forward)"),
    "theta_sw": ("rad", "q*: swing leg relative to the stance leg, R_B = R_A Ry(theta_sw - pi) "
                 "(pi: legs parallel)"),
    "dphi": (RATE, "q*: heading rate"),
    "dpsi": (RATE, "q*: bank rate"),
    "dtheta_st": (RATE, "q*: stance-leg pitch rate"),
    "dtheta_sw": (RATE, "q*: rate of theta_sw"),
}

#: Plain-text (Unicode) symbols; rates as d./dt (combining dots vanish in many fonts).
SYMBOLS = {"phi": "φ", "psi": "ψ", "theta_st": "θ_st", "theta_sw": "θ_sw", "dphi": "dφ/dt",
           "dpsi": "dψ/dt", "dtheta_st": "dθ_st/dt", "dtheta_sw": "dθ_sw/dt", "alpha": "α"}
#: Short units of angles, lengths and inertias (captions).
UNITS = {"phi": "rad", "psi": "rad", "theta_st": "rad", "theta_sw": "rad", "alpha": "rad",
         "W": "l", "R1": "l", "R2": "l", "Xcm": "l", "Ycm": "l", "Zcm": "l",
         **{n: "m l²" for n in PARAM_NAMES if n.startswith("I")}}

#: Mathtext symbols of the state components and of the parameters (figure labels).
MATH_STATE = {
    "phi": r"\phi", "psi": r"\psi", "theta_st": r"\theta_{st}", "theta_sw": r"\theta_{sw}",
    "dphi": r"\dot\phi", "dpsi": r"\dot\psi", "dtheta_st": r"\dot\theta_{st}",
    "dtheta_sw": r"\dot\theta_{sw}",
}
MATH_PARAM = {"alpha": r"\alpha", "W": "W", "R1": "R_1", "R2": "R_2", "Xcm": "X_{cm}",
              "Ycm": "Y_{cm}", "Zcm": "Z_{cm}", "Ixx": "I_{XX}", "Iyy": "I_{YY}",
              "Izz": "I_{ZZ}", "Ixy": "I_{XY}", "Ixz": "I_{XZ}", "Iyz": "I_{YZ}"}
