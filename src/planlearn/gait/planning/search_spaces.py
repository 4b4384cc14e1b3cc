"""The search spaces a learner can be given, by name: what the plan's constraints are worth, measured by ablation.

- ``constrained``: the plan-constrained space (the free parameters the constraint solver leaves, 7 for the walking
  domain), the paper's.
- ``symmetric``: the middle ablation. Only the mirror-image and run-up ties are kept (a right step is the left
  step's mirror image, the run-up into the loop uses the loop's parameters); every other constraint of the plan is
  dropped, so the space is the joint box of one parameter per tied class.
- ``box``: the full joint box, every plan parameter (43) independent within its joint range.

Each is a :class:`~planlearn.gait.planning.parameter_space.ParameterSpace`, so ``to_assignment`` maps a point back to
the full parameter vector the controller needs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from planlearn.errors import OptionError

if TYPE_CHECKING:  # the command line reads SPACES for its choices: the names load without the solvers
    from planlearn.gait.planning.constraints import PlanConstraints
    from planlearn.gait.planning.parameter_space import ParameterSpace


def _constrained(constraints: PlanConstraints) -> ParameterSpace:
    return constraints.space


def _box(constraints: PlanConstraints) -> ParameterSpace:
    return constraints.space.box_space()


def tie_pairs(constraints: PlanConstraints) -> list[tuple[str, str]]:
    """The (parameter, parameter) equalities the tie options added (their sources say "prefix tie"/"symmetry tie")."""
    pairs = set()
    for state in constraints.states:
        for c in state.constraints:
            if " tie: " in c.source:
                names = [t.functor for t in c.literal.symbols]
                if len(names) == 2:
                    pairs.add((names[0], names[1]))
    return sorted(pairs)


def _classes(names: tuple[str, ...], pairs: Iterable[tuple[str, str]]) -> list[list[int]]:
    """Union–find: the indices of ``names`` grouped by the ties, each class in name order, classes by first index."""
    parent = list(range(len(names)))
    index = {n: i for i, n in enumerate(names)}

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in pairs:
        ra, rb = root(index[a]), root(index[b])
        parent[max(ra, rb)] = min(ra, rb)
    groups: dict[int, list[int]] = {}
    for i in range(len(names)):
        groups.setdefault(root(i), []).append(i)
    return [groups[r] for r in sorted(groups)]


def tied_box_space(constraints: PlanConstraints) -> ParameterSpace:
    """The joint box of the tied parameters: one free parameter per class of tied plan parameters, within the
    intersection of its members' joint ranges (mirror images share their ranges, so it is theirs)."""
    from planlearn.gait.planning.parameter_space import ParameterSpace

    box = constraints.space.box_space()
    names, bounds = box.names, box.param_bounds
    classes = _classes(names, tie_pairs(constraints))
    # the class's latest parameter is the free one, as the constraint solver keeps the latest
    free = tuple(names[c[-1]] for c in classes)
    lower = np.array([max(bounds[i, 0] for i in c) for c in classes])
    upper = np.array([min(bounds[i, 1] for i in c) for c in classes])
    mapping = np.zeros((len(names), len(classes)))
    for col, members in enumerate(classes):
        mapping[members, col] = 1.0
    k = len(classes)
    g, h = np.r_[np.eye(k), -np.eye(k)], np.r_[upper, -lower]
    return ParameterSpace(
        names, free, lower, upper, lower.copy(), upper.copy(), mapping, np.zeros(len(names)), free,
        g, h, np.zeros((0, k)), np.zeros(0), g, h, param_bounds=bounds,
    )  # fmt: skip


SPACES: Mapping[str, Callable[[PlanConstraints], ParameterSpace]] = MappingProxyType(
    {"constrained": _constrained, "symmetric": tied_box_space, "box": _box}
)
"""The search spaces by name (``constrained``, ``symmetric``, ``box``), each made from the plan's constraints."""


def check_space_names(names: Iterable[str]) -> None:
    """Refuse an unknown space in one line naming the known ones."""
    unknown = [n for n in names if n not in SPACES]
    if unknown:
        raise OptionError(f"unknown search space {', '.join(unknown)}; known: {', '.join(SPACES)}")


def search_space(name: str, constraints: PlanConstraints) -> ParameterSpace:
    """A search space of the plan, by name.

    Args:
        name: ``constrained`` (the plan-constrained space, the paper's), ``symmetric`` (only the mirror-image and
            run-up ties kept) or ``box`` (every plan parameter independent within its joint range).
        constraints: the solved plan (``solve_plan``).

    Returns:
        The space a learner searches.

    Raises:
        OptionError: an unknown name.
    """
    check_space_names([name])
    return SPACES[name](constraints)
