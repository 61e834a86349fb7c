"""Sensitivity indices with confidence intervals, by SALib, from the results table.

* sobol: S1 and ST (and S2 when ``second_order``), bootstrap confidence half-widths;
* morris: mu_star (with its confidence half-width), mu and sigma; elementary effects are in
  units of output per unit of the *normalised* input (the design's unit hypercube), so
  parameters of different units compare;
* montecarlo: first-order S1 from the given data (SALib ``delta.analyze(method="sobol")``),
  which needs no special design. The moment-independent delta of the same function is
  left out: ~1.5 s per factor for 200 samples here, too slow for per-muscle factors.

The bootstrap is seeded from the design seed (never 0: SALib's ``if seed:`` treats 0 as
"unseeded" and draws from numpy's global RNG), so the indices are as reproducible as the
table. SALib sees neutral factor names (``f0``, ``f1``...: its delta method rejects names
ending in ``_conf``, ``_raw``...), and runs in a sandbox that restores what its delta
method changes globally (``np.random.seed``, ``warnings.formatwarning``, the warning
filters) and swallows what it prints. An output with a failed or missing sample gets no
indices (a note says why): Sobol' and Morris estimators need every row of their design.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd

from jawport.sweep.design import Design, unit_problem
from jawport.sweep.spec import SweepSpec

COLUMNS = ("output", "factor", "index", "value", "conf")


@dataclass(frozen=True)
class Analysis:
    """The indices of a sweep and what kept some outputs from having them."""

    indices: pd.DataFrame          # long form: output, factor, index, value, conf
    notes: tuple[str, ...] = ()


def _rows(output: str, factors, index: str, values, confs) -> list[tuple]:
    confs = [np.nan] * len(values) if confs is None else confs
    return [(output, f, index, float(v), float(c)) for f, v, c in zip(factors, values, confs)]


@contextlib.contextmanager
def _salib_sandbox() -> Iterator[None]:
    random_state = np.random.get_state()
    formatwarning = warnings.formatwarning
    try:
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            yield
    finally:
        warnings.formatwarning = formatwarning
        np.random.set_state(random_state)


def analysis_seed(design_seed: int) -> int:
    """A nonzero bootstrap seed derived from the design seed."""
    return int(np.random.SeedSequence(design_seed).generate_state(1)[0]) | 1


def _sobol(problem, design: Design, y, output: str, names, spec: SweepSpec, seed: int) -> list[tuple]:
    from SALib.analyze import sobol

    options = spec.design
    si = sobol.analyze(problem, y, calc_second_order=options.second_order, num_resamples=options.resamples,
                       conf_level=options.confidence, seed=seed)
    rows = _rows(output, names, "S1", si["S1"], si["S1_conf"]) + _rows(output, names, "ST", si["ST"], si["ST_conf"])
    if options.second_order:
        rows += [(output, f"{names[i]},{names[j]}", "S2", float(si["S2"][i, j]), float(si["S2_conf"][i, j]))
                 for i in range(len(names)) for j in range(i + 1, len(names))]
    return rows


def _morris(problem, design: Design, y, output: str, names, spec: SweepSpec, seed: int) -> list[tuple]:
    from SALib.analyze import morris

    options = spec.design
    si = morris.analyze(problem, design.unit, y, num_resamples=options.resamples, conf_level=options.confidence,
                        num_levels=options.levels, seed=seed)
    return (_rows(output, names, "mu_star", si["mu_star"], si["mu_star_conf"])
            + _rows(output, names, "mu", si["mu"], None) + _rows(output, names, "sigma", si["sigma"], None))


def _monte_carlo(problem, design: Design, y, output: str, names, spec: SweepSpec, seed: int) -> list[tuple]:
    from SALib.analyze import delta

    options = spec.design
    si = delta.analyze(problem, design.unit, y, num_resamples=options.resamples, conf_level=options.confidence,
                       seed=seed, method="sobol")
    return _rows(output, names, "S1", si["S1"], si["S1_conf"])


ANALYSES = {"sobol": _sobol, "morris": _morris, "montecarlo": _monte_carlo}


def analyze(spec: SweepSpec, design: Design, table: pd.DataFrame) -> Analysis:
    """The indices of every output column (none, with a note, for a column with a missing value)."""
    problem = unit_problem(spec)
    problem["names"] = [f"f{k}" for k in range(len(spec.factors))]
    names = list(spec.factor_names)
    seed = analysis_seed(spec.design.seed)
    rows: list[tuple] = []
    notes: list[str] = []
    for output in spec.columns:
        y = table[output].to_numpy(dtype=float)
        bad = int(np.count_nonzero(~np.isfinite(y)))
        if bad:
            notes.append(f"{output}: no indices, {bad} of {len(y)} samples have no finite value")
            continue
        with _salib_sandbox():
            rows += ANALYSES[spec.design.method](problem, design, y, output, names, spec, seed)
    return Analysis(indices=pd.DataFrame(rows, columns=list(COLUMNS)), notes=tuple(notes))
