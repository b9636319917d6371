"""A law of your own in 15 lines: a PD on both angles and the cart (docs/custom-controllers.md).

dipc simulate --controller examples/pd_law.py:pd --set kp_phi=-120 --phi1 0.1
"""

import dipc


@dipc.law(
    params=[
        dipc.Param("kp_x", "N/m", "cart position gain", default=2.0, bounds=(0.0, 50.0)),
        dipc.Param("kd_x", "N s/m", "cart velocity gain", default=4.0, bounds=(0.0, 50.0)),
        dipc.Param("kp_phi", "N/rad", "gain on phi1 and phi2", default=-200.0, bounds=(-1000.0, 0.0)),
        dipc.Param("kd_phi", "N s/rad", "gain on their rates", default=-20.0, bounds=(-200.0, 0.0)),
    ]
)
def pd(t, y, p):
    """u = kp_x x0 + kd_x x0_dot + kp_phi (phi1 + phi2) + kd_phi (phi1_dot + phi2_dot)."""
    return p[0] * y[0] + p[1] * y[1] + p[2] * (y[2] + y[4]) + p[3] * (y[3] + y[5])
