"""The LQR law written as a user would write it: ``u = -K (y - y_ref)``, gains as parameters.

    dipc simulate --controller examples/user_lqr.py:lqr --phi1 0.2 --output run.json
    dipc roa --controller lqr,examples/user_lqr.py:lqr --grid 21x21 --out roa

The default ``K`` is dipc's default LQR design (``dipc.LQR().K``), so this law and
``--controller lqr`` give the same numbers, bit for bit (tests/test_user_laws.py).
"""

import dipc

K = tuple(float(k) for k in dipc.LQR().K)


@dipc.law(
    params=[
        dipc.Param("K", "SI", "state feedback gains, paper state order", vector=6, default=K),
        dipc.Param("x_ref", "SI", "the state to hold", vector=6, default=(0.0,) * 6),
    ]
)
def lqr(t, y, p):
    """LQR written by a user: u = -K (y - x_ref)."""
    u = 0.0
    for i in range(6):
        u -= p[i] * (y[i] - p[6 + i])
    return u
