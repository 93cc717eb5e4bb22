"""emvib — electro-mechanical vehicle vibration, from Python.

numpy in, numpy out, over the same Rust library the ``emvib`` command runs::

    import emvib
    m = emvib.load("models/quarter_car.toml", {"elements.suspension.stiffness": 25e3})
    m.check()["dof"]
    rec = m.run(duration=1.0)            # Recording: rec["body_acc.z"].v, .t, .unit
    modes = m.modal()                    # Modal: frequencies_hz, damping_ratios, shapes, …
    h = m.frf("road", ["body_acc.z"], np.logspace(-1, 2, 400))   # Frf: h.h["body_acc.z"]
    ss = m.linearize(["road"], ["body_acc.z"])                    # StateSpace: A, B, C, D
    emvib.read_recording("recordings/quarter_car.rrd")           # Recording

Errors raise ``InputError`` (exit code class 2: a file, key or value to
change), ``SimulationError`` or ``OutputError`` (class 1), subclasses of
``EmvibError``; the message is the CLI's. A run releases the GIL and stops
cleanly on Ctrl-C (``KeyboardInterrupt``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import _native
from ._native import EmvibError, InputError, OutputError, SimulationError

__version__ = _native.__version__
__all__ = [
    "load",
    "read_recording",
    "Model",
    "Recording",
    "Channel",
    "Modal",
    "Frf",
    "StateSpace",
    "EmvibError",
    "InputError",
    "SimulationError",
    "OutputError",
]

EmvibError.exit_code = 1
InputError.exit_code = 2
SimulationError.exit_code = 1
OutputError.exit_code = 1


@dataclass
class Channel:
    """One recorded channel: time [s] and values [unit] at its sensor rate."""

    name: str
    sensor: str
    unit: Optional[str]
    rate_hz: float
    t: np.ndarray
    v: np.ndarray

    def __len__(self) -> int:
        return len(self.v)


@dataclass
class Recording:
    """Channels of a run or of a recording file, by name, with provenance."""

    channels: Dict[str, Channel]
    provenance: List[str]
    steps: Optional[int] = None
    sim_time: Optional[float] = None
    wall_s: Optional[float] = None
    interrupted: bool = False
    outputs: List[str] = field(default_factory=list)

    def __getitem__(self, name: str) -> Channel:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(
                f"no channel '{name}'; channels: {', '.join(self.channels)}"
            ) from None

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    def names(self) -> List[str]:
        return list(self.channels)

    @property
    def time(self) -> np.ndarray:
        """Time of the first channel (channels at the default rate share it)."""
        return next(iter(self.channels.values())).t

    @staticmethod
    def _of(d: dict) -> "Recording":
        ch = {c["name"]: Channel(**c) for c in d["channels"]}
        return Recording(
            channels=ch,
            provenance=list(d["provenance"]),
            steps=d.get("steps"),
            sim_time=d.get("sim_time"),
            wall_s=d.get("wall_s"),
            interrupted=d.get("interrupted", False),
            outputs=list(d.get("outputs", [])),
        )


@dataclass
class Modal:
    """Modes in ascending natural frequency (rigid-body modes apart)."""

    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    damped_frequencies_hz: np.ndarray
    descriptions: List[str]
    energy_bodies: List[str]
    #: (modes × energy_bodies) kinetic-energy shares
    energy_shares: np.ndarray
    energy_by_body: List[List[tuple]]
    #: (DOF × modes) complex displacement shapes, largest entry 1
    shapes: np.ndarray
    dof_names: List[str]
    rigid_body_modes: List[str]

    def __len__(self) -> int:
        return len(self.frequencies_hz)


@dataclass
class Frf:
    """Complex FRF per output; ``db`` is 20 lg |H| and ``phase_deg`` its phase."""

    freqs_hz: np.ndarray
    input: str
    quantity: str
    outputs: List[str]
    h: Dict[str, np.ndarray]
    db: Dict[str, np.ndarray]
    phase_deg: Dict[str, np.ndarray]


@dataclass
class StateSpace:
    """x' = A x + B u, y = C x + D u with names."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: List[str]
    input_names: List[str]
    input_quantities: List[str]
    output_names: List[str]
    operating_point: List[tuple]


class Model:
    """A loaded description (``emvib.load``)."""

    def __init__(self, native):
        self._m = native

    name = property(lambda self: self._m.name)
    path = property(lambda self: self._m.path)
    urdf = property(lambda self: self._m.urdf)
    overrides = property(lambda self: self._m.overrides)
    provenance = property(lambda self: self._m.provenance)
    warnings = property(lambda self: self._m.warnings)

    def __repr__(self) -> str:
        return f"emvib.Model({self.name!r}, {str(self.path)!r}, overrides={self.overrides!r})"

    def check(self) -> dict:
        """Bodies, joints, DOF, elements, channels (with units), inputs."""
        return self._m.check()

    def run(
        self,
        duration: Optional[float] = None,
        dt: Optional[float] = None,
        outputs: Optional[Sequence[str]] = None,
        rrd: Optional[str] = None,
        csv: Optional[str] = None,
        equilibrium: Optional[bool] = None,
    ) -> Recording:
        """Runs the scenario; returns every channel (or those in ``outputs``).

        A run that fails part-way raises ``SimulationError`` with the
        recording up to the failure as ``err.recording``.
        """
        d = self._m.run(
            duration,
            dt,
            list(outputs) if outputs is not None else None,
            None if rrd is None else str(rrd),
            None if csv is None else str(csv),
            equilibrium,
        )
        rec = Recording._of(d)
        if d["failure"] is not None:
            msg, code = d["failure"]
            err = (InputError if code == 2 else SimulationError)(msg)
            err.recording = rec
            raise err
        return rec

    def modal(self, equilibrium: bool = True) -> Modal:
        return Modal(**self._m.modal(equilibrium))

    def frf(
        self,
        input: str,
        outputs: Sequence[str],
        freqs_hz,
        equilibrium: bool = True,
    ) -> Frf:
        f = np.asarray(freqs_hz, dtype=float).ravel().tolist()
        return Frf(**self._m.frf(input, list(outputs), f, equilibrium))

    def linearize(
        self,
        inputs: Sequence[str] = (),
        outputs: Sequence[str] = (),
        equilibrium: bool = True,
    ) -> StateSpace:
        return StateSpace(**self._m.linearize(list(inputs), list(outputs), equilibrium))


def load(path, overrides: Optional[dict] = None) -> Model:
    """Loads a description with ``--set`` overrides as a dict.

    ``overrides`` maps the CLI's ``--set`` paths to values:
    ``{"elements.suspension.stiffness": 25e3, "switches.road": False}``. A URDF
    variant is a description naming another URDF (directly or via
    ``extends``), or ``{"model.urdf": "../urdf/other.urdf"}``. An unknown path
    raises ``InputError`` naming the nearest valid keys.
    """
    return Model(_native.load(str(path), overrides))


def read_recording(path) -> Recording:
    """Reads a ``.rrd`` (rerun's decoder) or CSV recording (with its
    ``<stem>.<rate>hz.csv`` companions)."""
    return Recording._of(_native.read_recording(str(path)))
