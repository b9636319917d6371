"""The tables every run reads, declared on import: ``[plant]``, ``[model]``, ``[controller]``,
``[simulation]`` and ``[realism]`` (their fields, units, ranges and command-line flags).
The values of ``[simulation] backend`` are :data:`dipc.sim.arguments.BACKENDS` (one definition)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..sim.arguments import BACKENDS
from ..tables import STATE_NAMES, STATE_UNITS
from ..tasks import DEFAULT_TASK, TASKS
from .fields import Field
from .schema import Table, register_table

__all__: list[str] = []  # importing it declares the tables


def _plant_fields(_raw: Mapping[str, Any]) -> tuple[Field, ...]:
    """Every field of :class:`dipc.DIPCParams`, with its unit; a field whose default is 0 (friction)
    may be 0, every other must be positive (DIPCParams then checks ``r_i <= L_i``)."""
    from ..params import DIPCParams

    return tuple(
        Field(name, "float", unit, low=0.0, low_open=default != 0.0, default=default, help=desc)
        for name, unit, default, desc in DIPCParams.describe()
    )


def _controller_fields(raw: Mapping[str, Any]) -> tuple[Field, ...]:
    """``name`` and the parameters of the controller it names (their ranges are checked by the
    controller itself; see ``dipc controllers``)."""
    from ..controllers import CONTROLLERS, Law, resolve

    name_field = Field("name", "str", default="none", help="control law (a name, module:attr or file.py:attr)")
    name = raw.get("name")
    # without a name (given on the command line instead) any controller's parameter may appear
    specs = [s for cls in CONTROLLERS.values() for s in cls.specs]
    if isinstance(name, str) and name in CONTROLLERS:
        specs = list(CONTROLLERS[name].specs)
    elif isinstance(name, str):
        try:
            target = resolve(name)
        except ValueError:
            target = None  # the run's controller check names the value and what is wrong
        specs = list(target.params) if isinstance(target, Law) else list(getattr(target, "specs", ()))
    params: dict[str, Field] = {}
    for s in specs:
        kind = "str" if getattr(s, "kind", "number") == "text" else "vector" if s.vector else "float"
        params.setdefault(s.name, Field(s.name, kind, s.unit, length=s.vector))
    return (name_field, *params.values())


def _simulation_fields() -> tuple[Field, ...]:
    """The initial state (one field per component, with its unit), horizon, step, limits and backend."""
    state = tuple(
        Field(k, "float", unit, default=0.0, flag=f"--{k.replace('_', '-')}", help=f"initial {k}")
        for k, unit in zip(STATE_NAMES, STATE_UNITS, strict=True)
    )
    return state + (
        Field("t_final", "float", "s", low=0.0, low_open=True, default=10.0, flag="--t-final", help="horizon"),
        Field("dt", "float", "s", low=0.0, low_open=True, default=1e-3, flag="--dt", help="control period"),
        Field("substeps", "int", "", low=1, default=1, flag="--substeps", help="RK4 steps per control period"),
        Field(
            "record_every",
            "int",
            "",
            low=1,
            default=1,
            flag="--record-every",
            help="store every K-th control period (and the last), for long runs",
            metavar="K",
        ),
        Field("u_max", "float", "N", low=0.0, low_open=True, flag="--u-max", help="actuator saturation"),
        Field("track_limit", "float", "m", low=0.0, low_open=True, flag="--track-limit", help="cart track half-length"),
        Field(
            "task",
            "str",
            choices=TASKS,
            default=DEFAULT_TASK,
            flag="--task",
            help="how the run is judged: balance (a pendulum past pi/2 has fallen) or swingup (no fall check; "
            "success upright at t_final, angles modulo 2 pi)",
        ),
        Field(
            "backend",
            "str",
            choices=BACKENDS,
            default="auto",
            flag="--backend",
            help="simulation backend: the compiled engine, the numpy loop, or auto (compiled where it can)",
        ),
        Field(
            "method",
            "str",
            choices=BACKENDS,
            flag="--method",
            help="deprecated name of --backend (one release)",
            alias_of="backend",
        ),
    )


register_table(Table("plant", "the simulated plant: fields of DIPCParams", _plant_fields))
register_table(Table("model", "the controller's design model (default: the plant)", _plant_fields))
register_table(Table("controller", "the control law: name and its parameters", _controller_fields))
register_table(Table.of("simulation", "initial state, horizon, step, limits", _simulation_fields(), kwargs=True))


def _realism_fields() -> tuple[Field, ...]:
    """The fields of :class:`dipc.Realism` (``docs/realism.md``); every one off by default."""
    return (
        Field("tau_u", "float", "s", low=0.0, flag="--tau-u", help="actuator lag time constant (0: none)"),
        Field("du_max", "float", "N/s", low=0.0, low_open=True, flag="--du-max", help="slew-rate limit of the force"),
        Field("delay", "float", "s", low=0.0, flag="--delay", help="measurement delay, whole control periods"),
        Field(
            "noise_std",
            "vector",
            "",
            low=0.0,
            length=6,
            scalar_ok=True,
            flag="--noise-std",
            help="sensor noise std, one value or six comma-separated (x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)",
        ),
        Field("quant_x0", "float", "m", low=0.0, low_open=True, flag="--quant-x0", help="encoder resolution of x0"),
        Field(
            "quant_phi",
            "float",
            "rad",
            low=0.0,
            low_open=True,
            flag="--quant-phi",
            help="encoder resolution of the angles",
        ),
        Field(
            "velocity",
            "str",
            choices=("true", "diff"),
            flag="--velocity",
            help="velocities the controller sees: exact, or differenced measured positions",
        ),
        Field(
            "velocity_cutoff",
            "float",
            "Hz",
            low=0.0,
            low_open=True,
            flag="--velocity-cutoff",
            help="low-pass cutoff of the differenced velocities (needs --velocity diff)",
        ),
    )


def _build_realism(values: dict[str, Any]):
    from ..realism import Realism

    return Realism(**values)


register_table(
    Table.of(
        "realism",
        "actuator lag and slew limit, measurement delay, sensor noise, quantisation, velocity estimation",
        _realism_fields(),
        kwarg="realism",
        build=_build_realism,
    )
)
