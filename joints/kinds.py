"""The TMJ kinds, told apart in one place: a layer that writes or runs a TMJ does not test which
kind it holds, it hands :func:`visit` the TMJ and a :class:`TmjVisitor` (one method a kind), and
:func:`visit` calls the kind's method. A new kind adds its method to the protocol and its branch to
:func:`visit`, and the type checker names every visitor that lacks it. :func:`two_dof_joint` and
:func:`saloon_door` narrow a TMJ for the engines that realise one kind only, so that they refuse the
others in their own words.
"""

from __future__ import annotations

from typing import Protocol, TypeVar

from jawport.joints.saloon import SaloonTmj
from jawport.joints.two_dof import TwoDofTmj

Tmj = TwoDofTmj | SaloonTmj
T_co = TypeVar("T_co", covariant=True)


class TmjVisitor(Protocol[T_co]):
    """What a layer does with each TMJ kind."""

    def two_dof(self, tmj: TwoDofTmj) -> T_co: ...

    def saloon(self, tmj: SaloonTmj) -> T_co: ...


def visit(tmj: Tmj, visitor: TmjVisitor[T_co]) -> T_co:
    """What ``visitor`` does with ``tmj``'s kind."""
    if isinstance(tmj, SaloonTmj):
        return visitor.saloon(tmj)
    return visitor.two_dof(tmj)


def two_dof_joint(tmj: Tmj) -> TwoDofTmj | None:
    """``tmj`` when it is the two-DOF joint itself, else None (a saloon door holds one behind its pins)."""
    return tmj if isinstance(tmj, TwoDofTmj) else None


def saloon_door(tmj: Tmj) -> SaloonTmj | None:
    """``tmj`` when it is a saloon door (either variant), else None."""
    return tmj if isinstance(tmj, SaloonTmj) else None
