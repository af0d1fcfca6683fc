"""The workbench's one exception family.

Every error carries structured fields (path, key, value, residuals, time) so a
caller can act on it programmatically, and a message a person can act on.
"""

from __future__ import annotations

from dataclasses import dataclass, field


class WorkbenchError(Exception):
    """Base class of every error raised by subsim-ctrl for bad input or failed runs."""


class FileProblemsError(WorkbenchError):
    """A TOML input file is malformed: every problem found, each naming its table and key.

    The message is one line for one problem, else a count and one line per problem.
    ``KIND`` names the sort of file in that count.

    Attributes
    ----------
    path : str
        The file (or the name that resolved to none).
    problems : list of CoefficientProblem
        Every problem found (the loaders report all of them at once).
    """

    KIND = "input"

    def __init__(self, path: str, problems: list["CoefficientProblem"]):
        self.path = str(path)
        self.problems = list(problems)
        if len(self.problems) == 1:
            super().__init__(f"{self.path}: {self.problems[0]}")
            return
        lines = [f"{self.path}: {len(self.problems)} problems in the {self.KIND} file"]
        lines += [f"  - {p}" for p in self.problems]
        super().__init__("\n".join(lines))


class CoefficientFileError(FileProblemsError):
    """A boat (coefficient) file is malformed (see :class:`FileProblemsError`)."""

    KIND = "boat"


@dataclass(frozen=True)
class CoefficientProblem:
    """One problem in a boat file: where it is (table and key) and what is wrong."""

    table: str
    key: str | None
    message: str

    def __str__(self) -> str:
        if self.table == "file" and not self.key:       # the file as a whole: no table to name
            return self.message
        where = f"[{self.table}]" + (f" {self.key}" if self.key else "")
        return f"{where}: {self.message}"


class ScenarioError(WorkbenchError):
    """A scenario or command-line argument is invalid (names the argument or key)."""


class TrimError(WorkbenchError):
    """The trim solver found no equilibrium, or one outside the actuator limits.

    Attributes
    ----------
    residuals : dict
        Worst right-hand-side residuals by state-derivative name (SI units).
    limits_exceeded : dict
        Inputs that are past their limits, name -> value (SI).
    """

    def __init__(self, message: str, residuals: dict | None = None,
                 limits_exceeded: dict | None = None, result=None):
        self.residuals = dict(residuals or {})
        self.limits_exceeded = dict(limits_exceeded or {})
        self.result = result
        super().__init__(message)


@dataclass
class NonFiniteInfo:
    """Where and when a simulation went non-finite."""

    time: float
    signal: str
    batch_index: int
    state: dict = field(default_factory=dict)


class SimulationError(WorkbenchError):
    """A run went non-finite (or otherwise cannot continue).

    Attributes
    ----------
    time : float
        Simulation time [s] of the last finite state.
    signal : str
        The first non-finite signal, by name.
    batch_index : int
        Which member of the batch failed.
    state : dict
        The last finite state, name -> value (SI).
    partial : object
        Whatever was computed before the failure (not lost).
    """

    def __init__(self, message: str, time: float = float("nan"), signal: str = "",
                 batch_index: int = 0, state: dict | None = None, partial=None):
        self.time = time
        self.signal = signal
        self.batch_index = batch_index
        self.state = dict(state or {})
        self.partial = partial
        super().__init__(message)


class WorkbenchWarning(UserWarning):
    """Base class of subsim-ctrl's warnings: something works but may not be what was meant
    (for example a design at a speed other than its linear model's). Filter with
    ``warnings.simplefilter("error", WorkbenchWarning)`` to make them errors."""
