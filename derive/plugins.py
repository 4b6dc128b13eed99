"""Knowledge of one source or one family of robots, registered by name and looked up here, so that
the generic pipeline never names a paper or a robot.

- `PAPERS`: a description's `paper = "NAME"`, found as the subpackage derive/NAME/ with a module
  `plugin`; the package gives `check(robot, where)` (is this the paper's robot?), the plug-in
  `derive(robot, dynamics, ik, stages)` (its results), `supplement(robot, dynamics, results)` (its sections of the document),
  `files(robot, results, rendered, models, stages)` (its own outputs) and `summary(results)` (lines
  for the command line).
- `INVERSE_KINEMATICS`: a description's `inverse_kinematics = "FAMILY"`. The module gives
  `derive(robot)` (the closed form; ModelError when the robot is not of the family) and
  `program(robot, ik)` (its steps, ready to print).

Adding a paper is adding its subpackage; adding an inverse-kinematics family is one entry here and
its module. The description reader accepts exactly these names.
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
INVERSE_KINEMATICS = {"scara": "derive.inverse_kinematics"}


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
