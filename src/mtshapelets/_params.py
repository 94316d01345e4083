"""The hyperparameters of :class:`~mtshapelets.ShapeletEventDetector`, declared once.

Every hyperparameter has one :class:`Param` row in :data:`PARAMS`: its name,
domain (type and allowed values), default, command-line flag, help text and
key in the model JSON's ``params`` object.  Everything else is derived from
the table:

- the estimator's validation in ``fit`` (:func:`validate_params`),
- the ``fit``/``evaluate`` learning options (:mod:`mtshapelets.cli._params`),
- the ``params`` check when a model file is loaded (:mod:`mtshapelets.model_io`),
- the parameter table of ``docs/formats.md`` (:func:`params_markdown`, written by
  ``scripts/params_doc.py`` and compared by the test suite).

The order of :data:`PARAMS` is the order of the ``__init__`` signature and of
the model JSON (a test holds the three together).  This module imports only
the standard library, so the command line can parse options before numpy or
numba are loaded.
"""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "PARAMS",
    "Choice",
    "Domain",
    "FloatRange",
    "IntRange",
    "NoiseFloor",
    "NonZeroInt",
    "Optional",
    "Param",
    "param",
    "params_markdown",
    "validate_params",
]


class Domain:
    """The values a parameter may take: checked in Python, parsed from the CLI, documented."""

    def check(self, name: str, value: object) -> None:
        """Raise ``ValueError`` naming ``name`` unless ``value`` is allowed."""
        raise NotImplementedError

    def parse(self, text: str) -> Any:
        """Return the value of command-line ``text``; raise ``ValueError`` if it is bad."""
        raise NotImplementedError

    def describe(self) -> str:
        """Short Markdown description of the type and range, for the docs."""
        raise NotImplementedError

    @property
    def choices(self) -> tuple[str, ...] | None:
        """The allowed strings of a closed set (argparse ``choices``), else ``None``."""
        return None


def _is_int(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _is_real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _parse(convert: Callable[[str], Any], text: str, ok: Callable[[Any], bool], what: str) -> Any:
    """Convert a command-line ``text``; one message names ``what`` was expected."""
    try:
        value = convert(text)
    except ValueError:
        value = None
    if value is None or not ok(value):
        raise ValueError(f"expected {what}, got {text!r}")
    return value


@dataclass(frozen=True)
class IntRange(Domain):
    """An integer ``>= minimum`` (Python ints and numpy integers; never a bool).

    Examples
    --------
    >>> IntRange(1).check("w_ext", 0)
    Traceback (most recent call last):
    ...
    ValueError: w_ext must be an integer >= 1, got 0
    >>> IntRange(1).parse("40")
    40
    """

    minimum: int

    def check(self, name: str, value: object) -> None:
        if not _is_int(value) or value < self.minimum:  # type: ignore[operator]
            raise ValueError(f"{name} must be an integer >= {self.minimum}, got {value!r}")

    def _what(self) -> str:
        if self.minimum == 1:
            return "a positive integer"
        if self.minimum == 0:
            return "a non-negative integer"
        return f"an integer >= {self.minimum}"

    def parse(self, text: str) -> int:
        return _parse(int, text, lambda v: v >= self.minimum, self._what())

    def describe(self) -> str:
        return f"int ≥ {self.minimum}"


@dataclass(frozen=True)
class NonZeroInt(Domain):
    """A non-zero integer (thread counts: ``-1`` all, ``-2`` all but one, ``k`` exactly ``k``)."""

    def check(self, name: str, value: object) -> None:
        if not _is_int(value) or value == 0:
            raise ValueError(f"{name} must be None or a non-zero integer, got {value!r}")

    def parse(self, text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value == 0:
            raise ValueError(f"expected a non-zero integer (-1: all cores), got {text!r}")
        return value

    def describe(self) -> str:
        return "int ≠ 0"


@dataclass(frozen=True)
class FloatRange(Domain):
    """A finite real number ``> low`` (``strict``) or ``>= low``.

    Examples
    --------
    >>> FloatRange(0.0, strict=True).check("minima_window", 0)
    Traceback (most recent call last):
    ...
    ValueError: minima_window must be a finite number > 0, got 0
    >>> FloatRange(0.0).parse("inf")
    Traceback (most recent call last):
    ...
    ValueError: expected a number >= 0, got 'inf'
    """

    low: float
    strict: bool = False

    def _ok(self, value: float) -> bool:
        return math.isfinite(value) and (value > self.low if self.strict else value >= self.low)

    def _bound(self) -> str:
        return f"{'>' if self.strict else '>='} {self.low:g}"

    def check(self, name: str, value: object) -> None:
        if not _is_real(value) or not self._ok(float(value)):  # type: ignore[arg-type]
            raise ValueError(f"{name} must be a finite number {self._bound()}, got {value!r}")

    def parse(self, text: str) -> float:
        positive = self.strict and self.low == 0
        what = "a positive number" if positive else f"a number {self._bound()}"
        return _parse(float, text, self._ok, what)

    def describe(self) -> str:
        return f"number {'>' if self.strict else '≥'} {self.low:g}"


@dataclass(frozen=True)
class Choice(Domain):
    """One string of a closed set."""

    values: tuple[str, ...]

    def check(self, name: str, value: object) -> None:
        if not isinstance(value, str) or value not in self.values:
            raise ValueError(f"{name} must be one of {self.values}, got {value!r}")

    def parse(self, text: str) -> str:
        if text not in self.values:
            raise ValueError(f"expected one of {', '.join(self.values)}, got {text!r}")
        return text

    def describe(self) -> str:
        return "string: " + ", ".join(f'`"{v}"`' for v in self.values)

    @property
    def choices(self) -> tuple[str, ...]:
        return self.values


@dataclass(frozen=True)
class Optional(Domain):
    """``None`` or a value of ``inner`` (``None`` cannot be given on the command line)."""

    inner: Domain

    def check(self, name: str, value: object) -> None:
        if value is not None:
            self.inner.check(name, value)

    def parse(self, text: str) -> Any:
        return self.inner.parse(text)

    def describe(self) -> str:
        return f"{self.inner.describe()} or null"

    @property
    def choices(self) -> tuple[str, ...] | None:
        return self.inner.choices


@dataclass(frozen=True)
class NoiseFloor(Domain):
    """``sigma_min``: a number ``> 0``, one number ``> 0`` per channel, or an estimate's name.

    On the command line a per-channel floor is comma-separated.  The length
    of a sequence is checked against the data (``fit``) or the model's
    ``n_dims`` (loading), not here.

    Examples
    --------
    >>> NoiseFloor(("per-channel",)).parse("0.3,0.3,0.02")
    (0.3, 0.3, 0.02)
    >>> NoiseFloor().check("sigma_min", [0.3, 0])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: sigma_min must be a finite number > 0 or a sequence ... got [0.3, 0]
    """

    estimates: tuple[str, ...] = ()

    @staticmethod
    def _ok(value: object) -> bool:
        return _is_real(value) and math.isfinite(float(value)) and float(value) > 0  # type: ignore[arg-type]

    def check(self, name: str, value: object) -> None:
        if isinstance(value, str) and value in self.estimates:
            return
        if _is_real(value) and self._ok(value):
            return
        seq = value.tolist() if hasattr(value, "tolist") and not _is_real(value) else value
        if isinstance(seq, list | tuple) and seq and all(self._ok(v) for v in seq):
            return
        names = "".join(f" or {e!r}" for e in self.estimates)
        raise ValueError(
            f"{name} must be a finite number > 0 or a sequence of them (one per channel)"
            f"{names}, got {value!r}"
        )

    def parse(self, text: str) -> float | tuple[float, ...] | str:
        if text in self.estimates:
            return text
        names = "".join(f" or {e}" for e in self.estimates)
        what = f"a positive number, one per channel separated by commas{names}"
        try:
            values = tuple(_parse(float, p, self._ok, what) for p in text.split(","))
        except ValueError:
            raise ValueError(f"expected {what}, got {text!r}") from None
        return values[0] if len(values) == 1 else values

    def describe(self) -> str:
        names = "".join(f', `"{e}"`' for e in self.estimates)
        return f"number > 0, list of numbers > 0 (one per channel){names}"


@dataclass(frozen=True)
class Param:
    """One hyperparameter.

    Attributes
    ----------
    name : str
        Keyword of ``ShapeletEventDetector.__init__``.
    domain : Domain
        Allowed values.
    default : object
        Default of ``__init__`` (JSON-native: int, float, str or None).
    help : str
        One line: what it does (CLI help, docs).
    flag : str or None
        Command-line option of ``fit`` and ``evaluate``; ``None``: not on the CLI.
    metavar : str or None
        Placeholder in the CLI help (``None`` for a choice).
    default_text : str or None
        How the CLI help states the default; ``None``: ``(default <default>)``.
    json_key : str or None
        Key in the model JSON's ``params``; ``None``: the name.
    omit_default : bool
        Leave the key out of the model JSON while the value is the default.
        Every parameter added after the first release sets it: its default
        must reproduce the behaviour from before it existed, so models fitted
        without it stay byte-identical and files written before it load with
        the default.
    """

    name: str
    domain: Domain
    default: Any
    help: str
    flag: str | None
    metavar: str | None = None
    default_text: str | None = None
    json_key: str | None = None
    omit_default: bool = False

    @property
    def key(self) -> str:
        """Key of the parameter in the model JSON's ``params`` object."""
        return self.json_key or self.name

    def check(self, value: object) -> None:
        """Raise ``ValueError`` naming the parameter unless ``value`` is allowed."""
        self.domain.check(self.name, value)

    def written(self, value: object) -> bool:
        """Return whether ``value`` goes into the model JSON (see ``omit_default``)."""
        if not self.omit_default:
            return True
        return not (type(value) is type(self.default) and value == self.default)

    def cli_help(self) -> str:
        """Return the help line of the command-line option, default included."""
        return f"{self.help} ({self.default_text or f'default {self.default}'})"


#: Every hyperparameter, in the order of ``__init__`` and of the model JSON.
PARAMS: tuple[Param, ...] = (
    Param("sl_max", IntRange(1), 50, "maximum shapelet length in samples", "--sl-max", "L"),
    Param(
        "n_lengths",
        IntRange(1),
        3,
        "number of candidate lengths N_max: floor(sl_max*i/N_max), i=1..N_max",
        "--n-lengths",
        "N",
    ),
    Param(
        "d_max",
        FloatRange(0.0),
        0.5,
        "clustering threshold of the candidate pruning (Alg. 6, BMD units)",
        "--d-max",
        "D",
    ),
    Param(
        "sigma_min",
        Optional(NoiseFloor(("per-channel",))),
        None,
        "z-normalisation noise floor sigma_min (Eq. 2): one value, or one per channel "
        "(floor (x-mean)/max(std, s_d)); null: estimated in fit from the episodes without "
        "events; per-channel: one robust estimate per channel",
        "--sigma-min",
        "S",
        default_text="default: estimated from the training episodes without events",
    ),
    Param(
        "w_ext",
        IntRange(1),
        25,
        "window (samples on each side) of the relative extrema that place candidates (Alg. 5)",
        "--w-ext",
        "W",
    ),
    Param(
        "pruning",
        Choice(("both", "extrema", "cluster", "none")),
        "both",
        "candidate pruning steps to use",
        "--pruning",
    ),
    Param(
        "metric",
        Choice(("manhattan", "euclidean")),
        "manhattan",
        "distance of the best-match distance (Eq. 1)",
        "--metric",
    ),
    Param(
        "minima_window",
        FloatRange(0.0, strict=True),
        0.5,
        "relative-minimum window of detection as a fraction of len(s)",
        "--minima-window",
        "F",
    ),
    Param(
        "tie_density",
        Choice(("positive", "negative")),
        "positive",
        "density at delta that breaks information-gain ties: f_c (positive) or f̄_c (negative)",
        "--tie-density",
    ),
    Param(
        "n_jobs",
        Optional(NonZeroInt()),
        None,
        "threads for learning (-1: all cores, -2: all but one); results do not depend on it",
        "--n-jobs",
        "J",
        default_text="default: all cores",
    ),
    Param(
        "max_subset_size",
        Optional(IntRange(1)),
        None,
        "largest dimension subset searched; null: every subset (at most 12 dimensions)",
        "--max-subset-size",
        "K",
        default_text="default: every subset",
        omit_default=True,
    ),
)


def param(name: str) -> Param:
    """Return the row of parameter ``name``.

    Examples
    --------
    >>> param("d_max").default
    0.5
    """
    for p in PARAMS:
        if p.name == name:
            return p
    raise KeyError(name)


def validate_params(values: Mapping[str, object]) -> None:
    """Check every table parameter present in ``values``; the first bad one raises.

    Examples
    --------
    >>> validate_params({"sl_max": 40, "pruning": "none"})
    >>> validate_params({"pruning": "all"})
    Traceback (most recent call last):
    ...
    ValueError: pruning must be one of ('both', 'extrema', 'cluster', 'none'), got 'all'
    """
    for p in PARAMS:
        if p.name in values:
            p.check(values[p.name])


def _md(text: str) -> str:
    return text.replace("|", "\\|")


def params_markdown() -> str:
    """Return the Markdown table of :data:`PARAMS` that ``docs/formats.md`` holds.

    Examples
    --------
    >>> params_markdown().splitlines()[0]
    '| key | type | default | CLI flag | meaning |'
    """
    rows = [
        "| key | type | default | CLI flag | meaning |",
        "|---|---|---|---|---|",
    ]
    for p in PARAMS:
        flag = f"`{p.flag}`" if p.flag else "—"
        note = " (written only when not the default)" if p.omit_default else ""
        rows.append(
            f"| `{p.key}` | {p.domain.describe()} | `{json.dumps(p.default)}` | {flag} "
            f"| {_md(p.help)}{note} |"
        )
    return "\n".join(rows)
