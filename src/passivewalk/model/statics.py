"""Static (in)stability of the standing walker: can it stand still on level ground?

The walker standing with both legs vertical and parallel, both feet on level
ground, has one rolling degree of freedom: the pitch theta of both legs about
the hinge direction (laterally the two feet, W apart, support it).  Each foot
is a torus (``Parameters``): the tube-centre circle of radius R1 lies in the
leg's x-z plane, centred at body point C = (0, 0, R1 + R2), with tube radius
R2.  The body origin is the contact point of the vertically standing leg.

In the sagittal (x-z) plane the foot's profile is the outer edge of the torus:
the points R1 + R2 from C, a circle of radius R1 + R2 about C.  Rolling on it,
C stays at height R1 + R2 above the ground (a circle rolling on a line), and the
centre of mass G = (Xcm, Ycm, Zcm) turns with the leg about C, so with both
legs pitched by theta each centre of mass is at height

    z_G(theta) = (R1 + R2) + (Zcm - (R1 + R2)) cos(theta) - Xcm sin(theta)

(units: leg length l; the potential of each leg is m g z_G).  For Xcm = 0 the
upright posture is an equilibrium with d^2 z_G / d theta^2 = -(Zcm - (R1 + R2)):
a minimum of the potential (it can stand) iff Zcm < R1 + R2, a maximum (it
falls over) iff Zcm > R1 + R2.  For Xcm != 0 the equilibrium near upright is
tilted until G is straight above or below C, and the same sign decides: the
curvature there is -sign(Zcm - (R1 + R2)) sqrt(Xcm^2 + (Zcm - (R1 + R2))^2).
The centre of curvature is R1 + R2 above the ground, not R1: the criterion
Zcm < R1 holds only for disc feet (R2 = 0).  The paper's toy has
Zcm - R1 = 0.3137 - 0.1236 > 0 and R2 = 0: it cannot stand.
"""

from __future__ import annotations

from typing import Mapping

__all__ = ["static_margin"]


def static_margin(params) -> float:
    """Zcm - (R1 + R2) (leg lengths): the centre of mass's height above the centre
    of curvature of the foot's sagittal profile.  > 0: the walker cannot stand
    still (its upright posture is unstable); < 0: it can (module docstring).

    ``params``: a :class:`~passivewalk.model.parameters.Parameters` or a mapping with
    the keys "Zcm", "R1", "R2" (e.g. unvalidated candidate values).
    """
    v = params if isinstance(params, Mapping) else {n: getattr(params, n)
                                                    for n in ("Zcm", "R1", "R2")}
    return float(v["Zcm"]) - (float(v["R1"]) + float(v["R2"]))
