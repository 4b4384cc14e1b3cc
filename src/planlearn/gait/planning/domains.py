"""A domain file read and checked: its syntax, names and types (the language room), then the planner's reasoning
(a satisfiable initial state, satisfiable add lists)."""

from __future__ import annotations

from pathlib import Path

from planlearn.gait.language.domain import Domain
from planlearn.gait.language.parser import build_domain, read_domain_text
from planlearn.gait.planning.planner import validate_domain


def load_domain(path: str | Path) -> Domain:
    """Parse and check the domain file at ``path``.

    Args:
        path: a ``.domain`` file (the action-domain language).

    Returns:
        The checked domain.

    Raises:
        InputError: naming the file, line and column of what is wrong.
    """
    return parse_domain(read_domain_text(path), str(Path(path)))


def parse_domain(text: str, path: str = "<string>") -> Domain:
    """Parse and check domain text.

    Args:
        text: the domain in the action-domain language.
        path: what errors call the text.

    Returns:
        The checked domain.
    """
    domain = build_domain(text, path)
    validate_domain(domain)
    return domain
