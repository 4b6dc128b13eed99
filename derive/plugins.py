"""Knowledge of one source or one family of robots, registered by name and looked up here, so that
the generic pipeline never names a paper or a robot.

- `PAPERS`: a description's `paper = "NAME"`, found as the subpackage derive/NAME/ with a module
  `plugin`; the package gives `check(robot, where)` (is this the paper's robot?), the plug-in
  `derive(robot, dynamics, ik, stages)` (its results), `supplement(robot, dynamics, results)` (its sections of the document),
  `files(robot, results, rendered, models, stages)` (its own outputs) and `summary(results)` (lines
  for the command line).
- `INVERSE_KINEMATICS`: a description's `inverse_kinematics = "FAMILY"`, found as the module
  derive/algorithms/ik/FAMILY.py. It gives `derive(robot, free=None)` (the closed form, with the
  1-based joint `free` an input where given; ModelError when the robot is not of the family) and
  `program(robot, ik)` (its steps, ready to print, in the family's templates
  templates/c/ik/FAMILY.j2 and templates/python/ik/FAMILY.py.j2).

Adding a paper is adding its subpackage; adding an inverse-kinematics family is adding its module
and its two templates. The description reader accepts exactly these names. Plug-ins are imported
by name when a description asks for one: the only imports the layers contract (tests/test_layers.py)
does not read, since a plug-in may sit above the reader that looks it up.
"""
from __future__ import annotations

import pkgutil
from collections.abc import Callable
from importlib import import_module
from pathlib import Path
from types import ModuleType

# A paper is a subpackage of derive with a `plugin` module, named as descriptions name it.
_PACKAGE = Path(__file__).parent
PAPERS = {info.name: f"derive.{info.name}.plugin" for info in pkgutil.iter_modules([str(_PACKAGE)])
          if info.ispkg and (_PACKAGE / info.name / "plugin.py").is_file()}
# An inverse-kinematics family is a module of derive/algorithms/ik/, named as descriptions name it.
_FAMILIES = _PACKAGE / "algorithms" / "ik"
INVERSE_KINEMATICS = {info.name: f"derive.algorithms.ik.{info.name}" for info in pkgutil.iter_modules([str(_FAMILIES)])
                      if not info.ispkg}


def paper(name: str) -> ModuleType:
    """The plug-in of the paper `name` (a key of PAPERS)."""
    return import_module(PAPERS[name])


def paper_check(name: str) -> Callable:
    """The check of the paper `name`, `check(robot, where)`: from its package, which imports nothing
    of the derivation, so that the description reader can ask it while it reads."""
    return import_module(f"derive.{name}").check


def inverse_kinematics(family: str) -> ModuleType:
    """The plug-in of the inverse-kinematics family `family` (a key of INVERSE_KINEMATICS)."""
    return import_module(INVERSE_KINEMATICS[family])
