"""Saving and loading fitted models as versioned JSON (docs/formats.md, "Model JSON").  No pickle.

Schema (version 1)::

    {"format": "mtshapelets-model", "schema_version": 1,
     "library_version": "0.1.0",
     "params": {... every row of mtshapelets._params.PARAMS ...},
     "sigma_min": 0.33, "n_dims": 3, "rate": 25.0, "dim_names": ["x", "y", "z"],
     "lengths": [16, 33, 50],
     "training": {"n_episodes": 414, "n_candidates": 1982, "n_windows": 5788041,
                  "fit_seconds": 1.2, "class_counts": {"wipe_start": 333, ...},
                  "unlearned_classes": []},
     "classes": {"wipe_start": {"dims": [2], "length": 16, "values": [[...], ...],
                                "delta": 0.41, "info_gain": 0.97, "density": 0.12,
                                "provenance": {"episode": 17, "start": 40, ...},
                                "count_cap": 2}}},
     "tuning": {...}}    # only when fitted with tune (see docs/formats.md)

``count_cap`` (the most events of the class per series) is written only
when the model has one (``count_cap`` on, ``docs/decisions/learner-rules.md``);
``more`` (a list of further shapelets of the class, each an object like the
class entry without ``count_cap``) only for a class with several shapelets
(``max_shapelets``, ``docs/decisions/disjunction.md``).

``sigma_min`` is a number, or a list of ``n_dims`` numbers (one floor per
channel).  Floats are written with ``repr`` precision, so a loaded model equals the saved
one bit for bit.  A non-finite density (degenerate threshold) is written as
the string ``"inf"``.  The full schema and what loading checks are in
``docs/formats.md``.
"""

from __future__ import annotations

import json
import math
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from mtshapelets._atomic import atomic_open
from mtshapelets._bank import SigmaMin, sigma_json
from mtshapelets._config import MODEL_SCHEMA_VERSION
from mtshapelets._params import PARAMS, TuneGrid, tune_points
from mtshapelets.errors import ModelError
from mtshapelets.learning.rules import METHOD_VALUED, METHODS, rules
from mtshapelets.learning.tuning import tuning_to_dict
from mtshapelets.shapelet import Shapelet

FORMAT = "mtshapelets-model"

__all__ = ["FORMAT", "load_model", "model_from_dict", "model_to_dict", "save_model"]


def _float_out(v: float) -> float | str:
    return float(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def _param_out(value: Any) -> Any:
    """Return a parameter value as JSON (a per-channel ``sigma_min`` as a list of floats)."""
    if isinstance(value, tuple | list | np.ndarray):
        return [float(v) for v in value]
    return value


def _params_out(det: Any) -> dict[str, Any]:
    """Return the model JSON's ``params``: every parameter the table writes.

    A :data:`~mtshapelets.learning.rules.METHOD_VALUED` parameter left to the method
    (None) is written as the method's value, so a paper model reads as it
    always did; :func:`_read_params` turns the method's value back into None.
    """
    given = det.get_params()
    method_values = rules(given)
    out = {}
    for p in PARAMS:
        value = getattr(det, p.name)
        if value is None and p.name in METHOD_VALUED:
            value = method_values[p.name]
        if p.written(value):
            out[p.key] = _param_out(value)
    return out


def _shapelet_out(s: Shapelet) -> dict[str, Any]:
    return {
        "dims": list(s.dims),
        "length": s.length,
        "values": s.values.tolist(),
        "delta": float(s.delta),
        "info_gain": float(s.info_gain),
        "density": _float_out(s.density),
        "provenance": dict(s.provenance),
    }


def model_to_dict(det: Any) -> dict[str, Any]:
    """JSON-ready dict of a fitted :class:`~mtshapelets.ShapeletEventDetector`."""
    from mtshapelets import __version__

    classes = {}
    more = getattr(det, "more_shapelets_", {})
    for c in det.classes_:
        classes[c] = _shapelet_out(det.shapelets_[c])
        cap = getattr(det, "count_caps_", {}).get(c)
        if cap is not None:
            classes[c]["count_cap"] = int(cap)
        if more.get(c):  # only classes with several shapelets have it
            classes[c]["more"] = [_shapelet_out(s) for s in more[c]]
    out = {
        "format": FORMAT,
        "schema_version": MODEL_SCHEMA_VERSION,
        "library_version": __version__,
        "params": _params_out(det),
        "sigma_min": sigma_json(det.sigma_min_),
        "n_dims": int(det.n_dims_),
        "rate": det.rate_,
        "dim_names": None if det.dim_names_ is None else list(det.dim_names_),
        "lengths": [int(v) for v in det.lengths_],
        "training": {
            "n_episodes": int(det.n_train_),
            "n_candidates": int(det.n_candidates_),
            "n_windows": int(det.n_windows_),
            "fit_seconds": float(det.fit_seconds_),
            "class_counts": dict(det.class_counts_),
            "unlearned_classes": list(det.unlearned_classes_),
        },
        "classes": classes,
    }
    if det.method != "paper":  # paper models stay byte-identical to earlier releases
        out["rules"] = rules(det.get_params())
    tuning = tuning_to_dict(det)
    if tuning is not None:  # only tuned models have it: others stay byte-identical
        out["tuning"] = tuning
    return out


def save_model(det, path: str | PathLike[str]) -> None:
    """Write ``det`` to ``path`` as JSON; nothing is written if it fails."""
    text = json.dumps(model_to_dict(det), indent=1, allow_nan=False)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text + "\n")


# ---------------------------------------------------------------- validation
def _get(obj: dict, key: str, where: str) -> Any:
    if not isinstance(obj, dict):
        raise ModelError(f"{where}: expected an object, got {type(obj).__name__}")
    if key not in obj:
        raise ModelError(f"{where}: missing field {key!r}")
    return obj[key]


def _num(v: Any, where: str, *, finite: bool = True, allow_inf_str: bool = False) -> float:
    if allow_inf_str and v == "inf":
        return math.inf
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ModelError(f"{where}: expected a number, got {v!r}")
    if finite and not math.isfinite(v):
        raise ModelError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _int(v: Any, where: str, minimum: int = 0) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise ModelError(f"{where}: expected an integer >= {minimum}, got {v!r}")
    return int(v)


def _read_params(data: dict, where: str) -> dict[str, Any]:
    """Return ``params`` as ``__init__`` keywords, each checked by the parameter table."""
    params = _get(data, "params", where)
    if not isinstance(params, dict):
        raise ModelError(f"{where}: 'params' must be an object")
    by_key = {p.key: p for p in PARAMS}
    unknown = set(params) - set(by_key)
    if unknown:
        raise ModelError(f"{where}: unknown parameters {sorted(unknown)}")
    out = {}
    for key, value in params.items():
        p = by_key[key]
        try:
            p.check(value)
        except ValueError as exc:
            raise ModelError(f"{where}: params: {exc}") from None
        out[p.name] = value
    for p in PARAMS:
        if p.key not in params and p.legacy is not None:
            out[p.name] = p.legacy  # written before the parameter existed
    method = METHODS[out["method"]]  # checked above; a file without it is the paper's (legacy)
    for name in METHOD_VALUED:
        if name in out and _same(out[name], method[name]):
            out[name] = None  # the method's value (see _params_out)
    return out


def _same(a: Any, b: Any) -> bool:
    """Return whether two parameter values are equal and of one type (``25`` is not ``25.0``)."""
    return type(a) is type(b) and a == b


def _read_dims(spec: dict, n_dims: int, w: str) -> tuple[int, ...]:
    dims = _get(spec, "dims", w)
    if not isinstance(dims, list) or not dims:
        raise ModelError(f"{w}: 'dims' must be a non-empty list")
    dims_t = tuple(_int(d, f"{w}: dims", 0) for d in dims)
    if max(dims_t) >= n_dims:
        raise ModelError(f"{w}: dims {list(dims_t)} out of range for n_dims={n_dims}")
    if len(set(dims_t)) != len(dims_t):
        raise ModelError(f"{w}: dims {list(dims_t)} repeat a dimension")
    return dims_t


def _read_values(spec: dict, length: int, n: int, w: str) -> np.ndarray:
    values = _get(spec, "values", w)
    if not isinstance(values, list) or len(values) != length:
        raise ModelError(f"{w}: 'values' must be a list of {length} rows")
    for r, row in enumerate(values):
        if not isinstance(row, list) or len(row) != n:
            raise ModelError(f"{w}: values row {r} must hold {n} numbers")
        for v in row:
            _num(v, f"{w}: values row {r}")
    return np.array(values, dtype=np.float64).reshape(length, n)


def _read_density(spec: dict, w: str) -> float:
    density = _num(_get(spec, "density", w), f"{w}: density", finite=False, allow_inf_str=True)
    if math.isnan(density) or density < 0:
        raise ModelError(f'{w}: density must be a number >= 0 or "inf", got {density!r}')
    return density


def _read_class(label: str, spec: Any, n_dims: int, where: str) -> Shapelet:
    """Return one ``classes.<label>`` entry as a :class:`Shapelet`, every field checked."""
    w = f"{where}: class {label!r}"
    dims = _read_dims(spec, n_dims, w)
    length = _int(_get(spec, "length", w), f"{w}: length", 1)
    values = _read_values(spec, length, len(dims), w)
    delta = _num(_get(spec, "delta", w), f"{w}: delta")
    if delta < 0:
        raise ModelError(f"{w}: delta must be a finite number >= 0, got {delta!r}")
    provenance = spec.get("provenance", {})
    if not isinstance(provenance, dict):
        raise ModelError(f"{w}: 'provenance' must be an object")
    return Shapelet(
        label=label,
        values=values,
        dims=dims,
        delta=delta,
        info_gain=_num(_get(spec, "info_gain", w), f"{w}: info_gain"),
        density=_read_density(spec, w),
        provenance=provenance,
    )


def _read_training(det: Any, training: Any, where: str) -> None:
    if not isinstance(training, dict):
        raise ModelError(f"{where}: 'training' must be an object")
    det.n_candidates_ = _int(training.get("n_candidates", 0), f"{where}: n_candidates")
    det.n_windows_ = _int(training.get("n_windows", 0), f"{where}: n_windows")
    det.n_train_ = _int(training.get("n_episodes", 0), f"{where}: n_episodes")
    det.fit_seconds_ = _num(training.get("fit_seconds", 0.0), f"{where}: fit_seconds")
    counts = training.get("class_counts", {})
    if not isinstance(counts, dict):
        raise ModelError(f"{where}: 'class_counts' must be an object")
    det.class_counts_ = {str(k): _int(v, f"{where}: class_counts") for k, v in counts.items()}
    unlearned = training.get("unlearned_classes", [])
    if not isinstance(unlearned, list):
        raise ModelError(f"{where}: 'unlearned_classes' must be a list")
    det.unlearned_classes_ = tuple(str(v) for v in unlearned)


def _read_tuning(det: Any, data: dict, where: str) -> None:
    """Set ``tuned_params_``, ``tune_scores_`` and ``tune_grid_`` from ``tuning`` (if any)."""
    det.tuned_params_ = det.tune_scores_ = None
    tuning = data.get("tuning")
    if tuning is None:
        return
    w = f"{where}: tuning"
    grid = _get(tuning, "grid", w)
    try:
        TuneGrid().check("tuning: grid", grid)
    except ValueError as exc:
        raise ModelError(f"{where}: {exc}") from None
    chosen = _get(tuning, "chosen", w)
    if chosen not in tune_points(grid):
        raise ModelError(f"{w}: chosen {chosen!r} is not a point of the grid")
    scores = _get(tuning, "scores", w)
    if not isinstance(scores, list) or len(scores) != len(tune_points(grid)):
        raise ModelError(f"{w}: 'scores' must be a list with one object per grid point")
    if not all(isinstance(v, dict) for v in scores):
        raise ModelError(f"{w}: every entry of 'scores' must be an object")
    det.tune_grid_ = {k: list(v) for k, v in grid.items()}
    det.tuned_params_ = dict(chosen)
    det.tune_scores_ = [dict(v) for v in scores]


def _read_sigma_min(value: Any, n_dims: int, where: str) -> SigmaMin:
    """Read ``sigma_min``: a number > 0, or a list of ``n_dims`` numbers > 0 (one per channel)."""
    if not isinstance(value, list):
        sigma_min = _num(value, f"{where}: sigma_min")
        if sigma_min <= 0:
            raise ModelError(f"{where}: sigma_min must be a finite number > 0, got {sigma_min!r}")
        return sigma_min
    if len(value) != n_dims:
        raise ModelError(
            f"{where}: sigma_min has {len(value)} values (one per channel) but n_dims is {n_dims}"
        )
    out = []
    for v in value:
        f = _num(v, f"{where}: sigma_min")
        if f <= 0:
            raise ModelError(f"{where}: sigma_min values must be finite numbers > 0, got {v!r}")
        out.append(f)
    return tuple(out)


def _read_rate(data: dict, where: str) -> float | None:
    rate = data.get("rate")
    if rate is None:
        return None
    value = _num(rate, f"{where}: rate")
    if value <= 0:
        raise ModelError(f"{where}: rate must be positive, got {value}")
    return value


def _read_dim_names(data: dict, n_dims: int, where: str) -> tuple[str, ...] | None:
    names = data.get("dim_names")
    if names is None:
        return None
    if (
        not isinstance(names, list)
        or len(names) != n_dims
        or not all(isinstance(v, str) for v in names)
    ):
        raise ModelError(f"{where}: 'dim_names' must be a list of {n_dims} strings")
    return tuple(names)


def _read_more(classes: dict, n_dims: int, where: str) -> dict[str, tuple[Shapelet, ...]]:
    """Return the further shapelets (``more``) of the classes that have them."""
    out = {}
    for label, spec in classes.items():
        if not isinstance(spec, dict) or "more" not in spec:
            continue
        more = spec["more"]
        w = f"{where}: class {str(label)!r}: more"
        if not isinstance(more, list) or not more:
            raise ModelError(f"{w}: must be a non-empty list of shapelets")
        out[str(label)] = tuple(
            _read_class(str(label), m, n_dims, f"{w}[{k}]") for k, m in enumerate(more)
        )
    return out


def _read_caps(classes: dict, where: str) -> dict[str, int]:
    """Return the ``count_cap`` of the classes that have one (an integer >= 1)."""
    return {
        str(label): _int(spec["count_cap"], f"{where}: class {str(label)!r}: count_cap", 1)
        for label, spec in classes.items()
        if isinstance(spec, dict) and "count_cap" in spec
    }


def _pin_rules(params: dict[str, Any], data: dict, where: str) -> dict[str, Any]:
    """Return ``params`` with the rules the file was fitted with pinned as overrides.

    A model stores the rules its method stood for when it was written
    (``rules``); where this library's method now stands for other ones, the
    stored rule is set as an override, so a loaded model detects as it did.
    """
    stored = data.get("rules")
    if stored is None:
        return params
    if not isinstance(stored, dict):
        raise ModelError(f"{where}: 'rules' must be an object")
    now = rules({"method": "paper", **params})
    unknown = sorted(set(stored) - set(now))
    if unknown:
        raise ModelError(f"{where}: rules: unknown rules {unknown}; known: {sorted(now)}")
    by_name = {p.name: p for p in PARAMS}
    out = dict(params)
    for name, value in stored.items():
        try:
            by_name[name].check(value)
        except ValueError as exc:
            raise ModelError(f"{where}: rules: {exc}") from None
        if value is None:
            raise ModelError(f"{where}: rules: {name} must not be null")
        if value != now[name]:
            out[name] = value
    return out


def _check_header(data: Any, where: str) -> None:
    if not isinstance(data, dict):
        raise ModelError(f"{where}: top level must be a JSON object")
    if data.get("format") != FORMAT:
        raise ModelError(f"{where}: not an mtshapelets model (format {data.get('format')!r})")
    version = _get(data, "schema_version", where)
    if version != MODEL_SCHEMA_VERSION:
        raise ModelError(
            f"{where}: schema_version {version!r} is not supported "
            f"(this library reads version {MODEL_SCHEMA_VERSION})"
        )


def model_from_dict(data: Any, cls: type, where: str = "model"):
    """Build a fitted ``cls`` from :func:`model_to_dict` output, validating everything.

    ``cls`` is the estimator class (:class:`~mtshapelets.ShapeletEventDetector`
    or a subclass): this module knows the JSON, not the estimator, so it
    never imports it.  A model that is well-formed JSON but means nothing
    (``delta < 0``, ``sigma_min <= 0``, dimensions out of range or repeated,
    an empty shapelet, a NaN density, ...) is refused with one
    :class:`~mtshapelets.ModelError` line that names the field.
    """
    _check_header(data, where)
    det = cls(**_pin_rules(_read_params(data, where), data, where))
    n_dims = _int(_get(data, "n_dims", where), f"{where}: n_dims", 1)
    sigma_min = _read_sigma_min(_get(data, "sigma_min", where), n_dims, where)
    if isinstance(det.sigma_min, list) and len(det.sigma_min) != n_dims:
        raise ModelError(
            f"{where}: params: sigma_min has {len(det.sigma_min)} values (one per channel) "
            f"but n_dims is {n_dims}"
        )
    lengths = _get(data, "lengths", where)
    if not isinstance(lengths, list) or not lengths:
        raise ModelError(f"{where}: 'lengths' must be a non-empty list")
    lengths = tuple(_int(v, f"{where}: lengths", 1) for v in lengths)
    training = _get(data, "training", where)
    classes = _get(data, "classes", where)
    if not isinstance(classes, dict) or not classes:
        raise ModelError(f"{where}: 'classes' must be a non-empty object")
    shapelets = {
        str(label): _read_class(str(label), spec, n_dims, where) for label, spec in classes.items()
    }
    det.classes_ = tuple(sorted(shapelets))
    det.shapelets_ = {c: shapelets[c] for c in det.classes_}
    det.count_caps_ = _read_caps(classes, where)
    det.more_shapelets_ = _read_more(classes, n_dims, where)
    det.sigma_min_ = sigma_min
    det.n_dims_ = n_dims
    det.rate_ = _read_rate(data, where)
    det.dim_names_ = _read_dim_names(data, n_dims, where)
    det.lengths_ = lengths
    _read_training(det, training, where)
    _read_tuning(det, data, where)
    return det


def load_model(path: str | PathLike[str], cls: type):
    """Read and validate a model JSON file as a fitted ``cls`` (see :func:`model_from_dict`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ModelError(f"{p}: not a UTF-8 text file") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ModelError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise ModelError(f"{p}: JSON nested too deeply") from None
    return model_from_dict(data, cls, where=str(p))
