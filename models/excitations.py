"""Excitations named as a user names them: muscles, the model's muscle groups, one side of a group.

``jawport simulate --excite NAME=VALUE`` takes, for NAME:

- a muscle of the model (``lip``);
- a group of the model's ``muscleGroupsInfo.txt`` by its abbreviation (``close``, ``hopen``) or its
  full name in lower case with hyphens for spaces (``closers``, ``openers``, ``hinge-open``),
  nested groups expanded to their muscles;
- one side of a group: ``l`` or ``r`` before either form (``lclose``, ``rlateral-pterygoid``), the
  group's muscles whose names begin with that letter, as ArtiSynth names sides (``lat``, ``rat``).

A name that is none of these, the same name twice, or a muscle reached by two names is a
ModelError in one line: a value is never silently kept over another. :func:`excitation_values` is
the engines' rule for the resolved names.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jawport.ground.errors import ModelError
from jawport.models.types import JawModel

SIDES = ("l", "r")
# The thesis's opener set: bilateral inferior lateral pterygoid, superior lateral pterygoid, anterior
# digastric and geniohyoid (ip, sp, ad, gh), each at full excitation in its maximal opening.
THESIS_OPENERS = tuple(f"{side}{abbreviation}" for side in SIDES for abbreviation in ("ip", "sp", "ad", "gh"))


def group_aliases(model: JawModel) -> dict[str, tuple[str, ...]]:
    """Every name of every group (abbreviation and full name) -> its muscles."""
    names = {}
    for group in model.groups:
        names[group.name] = group.muscles
        names.setdefault(group.full_name.lower().replace(" ", "-"), group.muscles)
    return names


def muscles_named(model: JawModel, name: str, option: str = "--excite") -> tuple[str, ...]:
    """The muscles ``name`` stands for (a muscle, a group, or one side of a group); ``option`` names the
    command-line option in the refusal."""
    if name in {m.name for m in model.muscles}:
        return (name,)
    groups = group_aliases(model)
    if name in groups:
        return groups[name]
    if name[:1] in SIDES and name[1:] in groups:
        return tuple(m for m in groups[name[1:]] if m.startswith(name[0]))
    raise ModelError(f"{option} {name}: no muscle named {name} and no muscle group of that name in the model "
                     f"(groups: {', '.join(sorted(groups))}; l or r before a group takes one side)")


def excitations_by_muscle(model: JawModel, requested: Sequence[tuple[str, float]],
                          option: str = "--excite") -> dict[str, float]:
    """Muscle -> excitation of ``requested`` (name, value) pairs, each muscle named once; ``option``
    names the command-line option in the refusals."""
    found: dict[str, tuple[str, float]] = {}
    seen: set[str] = set()
    for name, value in requested:
        if name in seen:
            raise ModelError(f"{option} {name} is given twice; give each muscle or group once")
        seen.add(name)
        for muscle in muscles_named(model, name, option):
            if muscle in found:
                raise ModelError(f"{option}: muscle {muscle} is named by both {found[muscle][0]} and {name}; "
                                 "give each muscle one value")
            found[muscle] = (name, value)
    return {muscle: value for muscle, (_, value) in found.items()}


def excitation_values(names: Sequence[str], excitations: Mapping[str, float]) -> np.ndarray:
    """An engine's excitation per muscle of ``names`` (its order) from muscle name -> value in [0, 1]
    (muscles not named: 0); a name the model lacks or a value outside [0, 1] is a ModelError."""
    unknown = sorted(set(excitations) - set(names))
    if unknown:
        raise ModelError(f"no muscle named {', '.join(unknown)} in the model (muscles: {', '.join(names)})")
    values = np.array([float(excitations.get(name, 0.0)) for name in names])
    bad = [f"{n}={v:g}" for n, v in zip(names, values) if not 0 <= v <= 1]
    if bad:
        raise ModelError(f"excitations must be in [0, 1]: {', '.join(bad)}")
    return values
