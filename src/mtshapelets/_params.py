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

import itertools
import json
import math
import numbers
import re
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
    "Samples",
    "Switch",
    "TuneGrid",
    "param",
    "params_markdown",
    "to_samples",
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

    @property
    def metavar(self) -> str | None:
        """Placeholder of the value in the CLI help, where the domain names one."""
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


_SECONDS = re.compile(r"^(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?s$")


def _seconds(value: object) -> float | None:
    """Return the seconds of a string like ``"2s"`` or ``"0.6s"``, else ``None``."""
    if not isinstance(value, str) or not _SECONDS.match(value):
        return None
    sec = float(value[:-1])
    return sec if math.isfinite(sec) and sec > 0 else None


@dataclass(frozen=True)
class Samples(Domain):
    """A length in samples (an integer ``>= minimum``) or in seconds (a string ``"2.0s"``).

    Seconds are turned into samples with the data's sampling rate when
    ``fit`` runs (:func:`to_samples`), so one setting carries across rates.

    Examples
    --------
    >>> Samples(1).parse("2s"), Samples(1).parse("50")
    ('2s', 50)
    >>> Samples(1).check("sl_max", "-2s")
    Traceback (most recent call last):
    ...
    ValueError: sl_max must be an integer >= 1 or seconds like "2.0s", got '-2s'
    """

    minimum: int

    def check(self, name: str, value: object) -> None:
        if isinstance(value, str) and _seconds(value) is not None:
            return
        if not _is_int(value) or value < self.minimum:  # type: ignore[operator]
            raise ValueError(
                f'{name} must be an integer >= {self.minimum} or seconds like "2.0s", got {value!r}'
            )

    def parse(self, text: str) -> int | str:
        if text.endswith("s"):
            if _seconds(text) is None:
                raise ValueError(f"expected a positive number of seconds like 2.0s, got {text!r}")
            return text
        try:
            value = int(text)
        except ValueError:
            value = self.minimum - 1
        if value < self.minimum:
            what = "a positive integer" if self.minimum == 1 else f"an integer >= {self.minimum}"
            raise ValueError(f"expected {what} (samples) or seconds like 2.0s, got {text!r}")
        return value

    def describe(self) -> str:
        return f'int ≥ {self.minimum} (samples) or string of seconds (`"2.0s"`)'


def to_samples(name: str, value: int | str, rate: float | None, minimum: int = 1) -> int:
    """Return a :class:`Samples` value in samples: seconds times ``rate``, rounded.

    Parameters
    ----------
    name : str
        The parameter, for the message.
    value : int or str
        Samples (an int) or seconds (``"2.0s"``).
    rate : float or None
        Sampling rate in Hz; needed only for seconds.
    minimum : int, default 1
        The result is at least this.

    Raises
    ------
    ValueError
        Seconds without a rate.

    Examples
    --------
    >>> to_samples("sl_max", "2s", 25.0), to_samples("w_ext", "0.6s", 25.0)
    (50, 15)
    >>> to_samples("w_ext", 7, None)
    7
    >>> to_samples("sl_max", "2s", None)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: sl_max='2s' is in seconds and needs the sampling rate: fit with rate=... ...
    """
    sec = _seconds(value)
    if sec is None:
        return int(value)
    if rate is None:
        raise ValueError(
            f"{name}={value!r} is in seconds and needs the sampling rate: "
            "fit with rate=... or a Dataset"
        )
    return max(int(minimum), math.floor(sec * float(rate) + 0.5))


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
    ValueError: expected a finite number >= 0, got 'inf'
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
        what = "a finite positive number" if positive else f"a finite number {self._bound()}"
        return _parse(float, text, self._ok, what)

    def describe(self) -> str:
        return f"number {'>' if self.strict else '≥'} {self.low:g}"


@dataclass(frozen=True)
class Choice(Domain):
    """One string of a closed set.

    With a ``noun`` the command line parses the option itself (no argparse
    ``choices``), so a bad value gets one line that names it.

    Examples
    --------
    >>> Choice(("default", "paper"), noun="method").parse("best")
    Traceback (most recent call last):
    ...
    ValueError: unknown method 'best': choose one of default, paper
    """

    values: tuple[str, ...]
    noun: str | None = None

    def check(self, name: str, value: object) -> None:
        if not isinstance(value, str) or value not in self.values:
            raise ValueError(f"{name} must be one of {self.values}, got {value!r}")

    def parse(self, text: str) -> str:
        if text not in self.values:
            if self.noun is not None:
                raise ValueError(
                    f"unknown {self.noun} {text!r}: choose one of {', '.join(self.values)}"
                )
            raise ValueError(f"expected one of {', '.join(self.values)}, got {text!r}")
        return text

    def describe(self) -> str:
        return "string: " + ", ".join(f'`"{v}"`' for v in self.values)

    @property
    def choices(self) -> tuple[str, ...] | None:
        return None if self.noun is not None else self.values

    @property
    def metavar(self) -> str | None:
        """``{a,b}`` where the command line parses the value itself (argparse's own form)."""
        return "{" + ",".join(self.values) + "}" if self.noun is not None else None


@dataclass(frozen=True)
class Switch(Domain):
    """``True`` or ``False`` (``on`` / ``off`` on the command line).

    Examples
    --------
    >>> Switch().parse("on")
    True
    >>> Switch().check("count_cap", 1)
    Traceback (most recent call last):
    ...
    ValueError: count_cap must be True or False, got 1
    """

    def check(self, name: str, value: object) -> None:
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be True or False, got {value!r}")

    def parse(self, text: str) -> bool:
        if text not in ("on", "off"):
            raise ValueError(f"expected on or off, got {text!r}")
        return text == "on"

    def describe(self) -> str:
        return "bool"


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


#: the parameters a ``tune`` grid may vary (learning only: detection never reads them)
TUNABLE = ("sl_max", "n_lengths", "d_max", "w_ext", "pruning")
#: the most points a ``tune`` grid may have
MAX_TUNE_POINTS = 64
#: the grid of ``tune=True`` / ``"auto"`` (``docs/decisions/tuning.md``): the paper's values first
AUTO_GRID: dict[str, list[Any]] = {"d_max": [0.5, 0.3], "w_ext": ["1s", "0.6s"]}


@dataclass(frozen=True)
class TuneGrid(Domain):
    """``True``/``"auto"`` (the grid :data:`AUTO_GRID`) or a grid ``{param: [values]}``.

    The parameters of a grid are those of :data:`TUNABLE`; each value is
    checked by its own row.  On the command line a grid is
    ``NAME=V1,V2[;NAME=V1,V2...]`` (``;`` or spaces between parameters).

    Examples
    --------
    >>> TuneGrid().parse("d_max=0.3,0.5;w_ext=15,1s")
    {'d_max': [0.3, 0.5], 'w_ext': [15, '1s']}
    >>> TuneGrid().check("tune", {"metric": ["euclidean"]})
    Traceback (most recent call last):
    ...
    ValueError: tune: cannot tune 'metric'; a grid varies sl_max, n_lengths, d_max, w_ext, pruning
    """

    def check(self, name: str, value: object) -> None:
        if value is True or (isinstance(value, str) and value == "auto"):
            return
        if not isinstance(value, Mapping) or not value:
            raise ValueError(
                f'{name} must be None, True, "auto" or a grid {{param: [values]}}, got {value!r}'
            )
        size = 1
        for key, values in value.items():
            if key not in TUNABLE:
                raise ValueError(f"{name}: cannot tune {key!r}; a grid varies {', '.join(TUNABLE)}")
            if not isinstance(values, list | tuple) or not values:
                raise ValueError(f"{name}: {key} needs a non-empty list of values, got {values!r}")
            for v in values:
                try:
                    param(key).check(v)
                except ValueError as exc:
                    raise ValueError(f"{name}: {exc}") from None
            if len({json.dumps(v) for v in values}) != len(values):
                raise ValueError(f"{name}: {key} repeats a value in {list(values)!r}")
            size *= len(values)
        if size > MAX_TUNE_POINTS:
            raise ValueError(f"{name}: the grid has {size} points, at most {MAX_TUNE_POINTS}")

    def parse(self, text: str) -> Any:
        if text == "auto":
            return "auto"
        grid: dict[str, list[Any]] = {}
        for item in re.split(r"[;\s]+", text.strip()):
            key, sep, values = item.partition("=")
            if not sep or key not in TUNABLE or not values:
                raise ValueError(
                    f"expected auto or NAME=V1,V2;... with NAME one of {', '.join(TUNABLE)}, "
                    f"got {text!r}"
                )
            grid[key] = [param(key).domain.parse(v) for v in values.split(",")]
        self.check("tune", grid)
        return grid

    def describe(self) -> str:
        return f'`true`, `"auto"` or object {{param: [values]}} ({", ".join(TUNABLE)})'


def tune_grid(tune: object) -> dict[str, list[Any]]:
    """Return the grid of a ``tune`` value (``True``/``"auto"``: :data:`AUTO_GRID`).

    Examples
    --------
    >>> tune_grid("auto")
    {'d_max': [0.5, 0.3], 'w_ext': ['1s', '0.6s']}
    """
    if tune is True or tune == "auto":
        return {k: list(v) for k, v in AUTO_GRID.items()}
    assert isinstance(tune, Mapping)
    return {str(k): list(v) for k, v in tune.items()}


def tune_points(tune: object) -> list[dict[str, Any]]:
    """Every point of the grid of ``tune``, the first parameter varying slowest.

    Examples
    --------
    >>> tune_points({"d_max": [0.5, 0.3], "n_lengths": [3]})
    [{'d_max': 0.5, 'n_lengths': 3}, {'d_max': 0.3, 'n_lengths': 3}]
    """
    grid = tune_grid(tune)
    return [dict(zip(grid, combo, strict=True)) for combo in itertools.product(*grid.values())]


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
        Placeholder in the CLI help; ``None``: the domain's (``{a,b}`` for a
        choice, see :attr:`cli_metavar`).
    default_text : str or None
        How the CLI help states the default; ``None``: ``(default <default>)``.
    json_key : str or None
        Key in the model JSON's ``params``; ``None``: the name.
    const : object
        Value of the command-line flag given without a value (``--tune``);
        ``None``: the flag needs a value.
    omit_default : bool
        Leave the key out of the model JSON while the value is the default.
        Every parameter added after the first release sets it: its default
        must reproduce the behaviour from before it existed, so models fitted
        without it stay byte-identical and files written before it load with
        the default.
    legacy : object or None
        The value that reproduces the behaviour from before the parameter
        existed, where the default does not (``method``: ``"paper"``; the
        default is the newer learner).  With ``omit_default`` the key is left
        out while the value is ``legacy`` instead of the default, and a model
        file without the key loads with ``legacy``.  ``None``: the default.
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
    const: Any = None
    legacy: Any = None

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
        return not (type(value) is type(self.absent) and value == self.absent)

    @property
    def absent(self) -> Any:
        """The value of a model file without the key (``legacy``, else the default)."""
        return self.default if self.legacy is None else self.legacy

    @property
    def cli_metavar(self) -> str | None:
        """Placeholder of the value in the CLI help: ``metavar``, else the domain's."""
        return self.metavar or self.domain.metavar

    def cli_help(self) -> str:
        """Return the help line of the command-line option, default included."""
        return f"{self.help} ({self.default_text or f'default {self.default}'})"


def _choice_param(name: str, values: tuple[str, ...], *, help: str, legacy: Any = None) -> Param:
    """Declare a parameter, added after the first release, that picks one of ``values``.

    The default is the first value.  The command line parses it as
    ``--<name> {a,b}`` and names the parameter in the
    error on a bad value (``unknown method 'x': choose one of ...``).
    """
    flag = "--" + name.replace("_", "-")
    choice = Choice(values, noun=name)
    return Param(name, choice, values[0], help, flag, omit_default=True, legacy=legacy)


#: Every hyperparameter, in the order of ``__init__`` and of the model JSON.
PARAMS: tuple[Param, ...] = (
    Param(
        "sl_max",
        Samples(1),
        50,
        "maximum shapelet length in samples, or in seconds (2.0s)",
        "--sl-max",
        "L",
    ),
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
        Optional(FloatRange(0.0)),
        None,
        "clustering threshold of the candidate pruning (Alg. 6, BMD units); the method's "
        "unless given: paper 0.5, default 0.3",
        "--d-max",
        "D",
        default_text="default: the method's",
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
        Samples(1),
        25,
        "window (samples, or seconds like 1s, on each side) of the relative extrema that "
        "place candidates (Alg. 5)",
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
    Param(
        "tune",
        Optional(TuneGrid()),
        None,
        "choose pruning/length parameters by inner cross-validation on the training data "
        '(event F1): auto, or a grid "d_max=0.3,0.5;w_ext=15,25"',
        "--tune",
        "GRID",
        default_text="default: no tuning; --tune alone: auto",
        omit_default=True,
        const="auto",
    ),
    Param(
        "tune_folds",
        IntRange(2),
        3,
        "folds of the inner cross-validation of tune",
        "--tune-folds",
        "K",
        omit_default=True,
    ),
    # the learner (issue 12, docs/decisions/learner-rules.md); method "paper"
    # is the paper's method exactly, and its models leave every key below out
    _choice_param(
        "method",
        ("default", "paper"),
        legacy="paper",
        help="learner: default (the rules chosen by measurement) or paper (the paper's method "
        "exactly)",
    ),
    Param(
        "selection",
        Optional(Choice(("gain", "count", "nearest"))),
        None,
        "override the method's selection: gain (highest information gain), count "
        "(match counts per training episode among near-ties) or nearest (near-ties "
        "also scored against the nearest other class)",
        "--selection",
        default_text="default: the method's",
        omit_default=True,
    ),
    Param(
        "detection",
        Optional(Choice(("minima", "excursion"))),
        None,
        "override the method's detection: minima (Alg. 4's relative minima) or excursion "
        "(one event per below-delta excursion)",
        "--detection",
        default_text="default: the method's",
        omit_default=True,
    ),
    Param(
        "count_cap",
        Optional(Switch()),
        None,
        "override the method's per-series count cap (at most the most matches of a "
        "training episode)",
        "--count-cap",
        "on|off",
        default_text="default: the method's",
        omit_default=True,
    ),
    Param(
        "merge_window",
        FloatRange(0.0),
        0.5,
        "gap the excursion rule bridges, as a fraction of len(s)",
        "--merge-window",
        "F",
        omit_default=True,
    ),
    Param(
        "gain_slack",
        FloatRange(0.0),
        0.05,
        "near-tie margin (bits of information gain) of the count and nearest selections",
        "--gain-slack",
        "B",
        omit_default=True,
    ),
    Param(
        "pool_size",
        IntRange(1),
        64,
        "most near-ties per class that the count and nearest selections compare",
        "--pool-size",
        "P",
        omit_default=True,
    ),
    _choice_param(
        "supervision",
        ("presence", "timestamps", "auto"),
        help="what fit learns from: presence (label sets, and counts of label multisets), "
        "timestamps (the event times too: candidates at them, matches scored by place) or "
        "auto (what each episode carries: its times where it has them, presence elsewhere)",
    ),
    Param(
        "max_shapelets",
        Optional(IntRange(1)),
        None,
        "override the method's most shapelets per class: further ones are searched on the "
        "training episodes the class's shapelets miss (docs/decisions/disjunction.md)",
        "--max-shapelets",
        "K",
        default_text="default: the method's",
        omit_default=True,
    ),
)


def param(name: str) -> Param:
    """Return the row of parameter ``name``.

    Examples
    --------
    >>> param("n_lengths").default
    3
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


#: the estimator's parameters in four groups, as its docstring and
#: ``docs/formats.md`` show them: every name of :data:`PARAMS` in one group
GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "the paper's",
        (
            "sl_max",
            "n_lengths",
            "d_max",
            "sigma_min",
            "w_ext",
            "pruning",
            "metric",
            "minima_window",
            "tie_density",
            "max_subset_size",
        ),
    ),
    (
        "the default learner's rules (overrides of the method's)",
        (
            "method",
            "selection",
            "detection",
            "count_cap",
            "merge_window",
            "gain_slack",
            "pool_size",
            "max_shapelets",
        ),
    ),
    ("supervision and tuning", ("supervision", "tune", "tune_folds")),
    ("execution", ("n_jobs",)),
)


def grouped_params() -> list[tuple[str, list[Param]]]:
    """Return :data:`PARAMS` by :data:`GROUPS`; raise if a parameter is in none or two.

    Examples
    --------
    >>> [(title, len(ps)) for title, ps in grouped_params()][-1]
    ('execution', 1)
    """
    by_name = {p.name: p for p in PARAMS}
    names = [n for _, group in GROUPS for n in group]
    if sorted(names) != sorted(by_name):
        raise AssertionError(f"GROUPS must hold every parameter once: {sorted(names)}")
    return [(title, [by_name[n] for n in group]) for title, group in GROUPS]


def params_markdown() -> str:
    """Return the Markdown table of :data:`PARAMS` that ``docs/formats.md`` holds.

    One row per parameter, under a row that names its group (:data:`GROUPS`).

    Examples
    --------
    >>> params_markdown().splitlines()[0]
    '| key | type | default | CLI flag | meaning |'
    >>> params_markdown().splitlines()[2]
    "| **the paper's** | | | | |"
    """
    rows = [
        "| key | type | default | CLI flag | meaning |",
        "|---|---|---|---|---|",
    ]
    for title, group in grouped_params():
        rows.append(f"| **{title}** | | | | |")
        rows.extend(_markdown_row(p) for p in group)
    return "\n".join(rows)


def _markdown_row(p: Param) -> str:
    flag = f"`{p.flag}`" if p.flag else "—"
    note = ""
    if p.omit_default:
        absent = "the default" if p.legacy is None else f"`{json.dumps(p.legacy)}`"
        note = f" (written only when not {absent}"
        note += "; a file without it means it)" if p.legacy is not None else ")"
    return (
        f"| `{p.key}` | {p.domain.describe()} | `{json.dumps(p.default)}` | {flag} "
        f"| {_md(p.help)}{note} |"
    )
