"""A backend as data: the one declaration of an output language (SymForce's backend configs are
the model). The C, Python and LaTeX backends are `derive.backends.c`, `.python` and `.latex`.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path

from derive import naming
from derive.backends.render import render
from derive.ir import Derivation


@dataclass(frozen=True)
class Backend:
    """One output language, declared as data: its reserved identifiers, whether its generated names
    fold case (C's parameter macros are upper case, so two names differing only in case would be
    one), the render model it needs and the templates it renders with, each with its output path.

    `model` builds the render model from a derive.ir.Derivation and this config (a function, or a
    "module:function" for a backend that lives outside the package), `context` its extra keyword
    arguments, `outputs` pairs (template, path) with `{robot}` for the robot's name,
    `templates` an extra template folder for a backend that lives outside the package, and `comment`
    its comment syntax for the generated-file preamble (first, middle, last line) where the file's
    suffix is not one the renderer knows.
    """

    name: str
    reserved: frozenset
    folds_case: bool
    model: Callable | str = ""
    context: tuple = ()
    outputs: tuple = ()
    templates: Path | None = None
    comment: tuple | None = None

    def check_identifier(self, name: str, where: str) -> None:
        """Refuse a name that is not an identifier of the description grammar or is reserved here."""
        naming.check_name(name, where, self.name, self.reserved)

    def render_model(self, derivation: Derivation):
        """The render model of `derivation` for this backend's templates."""
        build = self.model
        if isinstance(build, str):
            module, function = build.split(":")
            build = getattr(import_module(module), function)
        return build(derivation, self, **dict(self.context))

    def files(self, robot: str, model) -> dict:
        """{output path: text} of every template of this backend, rendered with `model` (a dataclass
        or a dict)."""
        return {path.format(robot=robot): render(template, model, self.templates, self.comment)
                for template, path in self.outputs}
