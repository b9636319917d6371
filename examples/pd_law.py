"""A law of your own in 15 lines: PD feedback on each coordinate (docs/custom-controllers.md).

    dipc simulate --controller examples/pd_law.py:pd --set k1=600 --phi1 0.1
    dipc benchmark --controller lqr,examples/pd_law.py:pd --quick --out bench

The defaults are dipc's default LQR gains, rounded; the bounds are what ``dipc tune`` searches.
"""

import dipc


def gain(name, unit, default, low, high):
    return dipc.Param(name, unit, "feedback gain", default=default, bounds=(low, high))


@dipc.law(
    params=[
        gain("kx", "N/m", -50.0, -150.0, -10.0),
        gain("kdx", "N s/m", -85.0, -250.0, -20.0),
        gain("k1", "N/rad", 577.0, 100.0, 1500.0),
        gain("kd1", "N s/rad", -14.5, -60.0, 10.0),
        gain("k2", "N/rad", -1205.0, -3000.0, -300.0),
        gain("kd2", "N s/rad", -192.0, -500.0, -40.0),
    ]
)
def pd(t, y, p):
    """u = kx x0 + kdx x0_dot + k1 phi1 + kd1 phi1_dot + k2 phi2 + kd2 phi2_dot [N]."""
    return p[0] * y[0] + p[1] * y[1] + p[2] * y[2] + p[3] * y[3] + p[4] * y[4] + p[5] * y[5]
