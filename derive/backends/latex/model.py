"""The LaTeX backend's render model: the document's sections (derive.backends.latex.document, and the
recursion's listing, derive.backends.latex.listing) in the order the template places them."""
from __future__ import annotations

from dataclasses import dataclass

from derive.backends.latex.document import (
    REFERENCES,
    Latex,
    all_solutions,
    base_parameter_section,
    coriolis_and_energies,
    dh_table,
    forward_kinematics,
    general_split,
    generated_functions,
    inertial_table,
    inverse_kinematics,
    joint_table,
    joint_variables,
    short_forms_section,
    text,
    title_page,
)
from derive.backends.latex.listing import listing_section, using_the_code
from derive.ir import Decomposition, Derivation, Supplement

# the forward dynamics' methods (derive.algorithms.articulated.METHODS) in the document's words
METHODS = {"articulated_body": "articulated-body", "ltdl_solve": r"$L^{T} D L$ solve",
           "inverse_times_forces": r"$M^{-1}(\tau - h)$"}


@dataclass(frozen=True)
class LatexModel:
    """Render model of generated/latex/<robot>.tex, section by section (None where a robot has no
    such section): the title page, the joint vector and gravity, the DH table or the URDF joints,
    the kinematics, the inverse kinematics, the closed-form dynamics of small robots (`general`,
    `energies`), the short closed forms of larger ones (`short`), the base parameters, the
    recursion's listing, the inertial data after lumping, the generated functions' signatures
    (`api`) and operation counts (`functions`), a supplement's parts and the references."""

    robot: str
    front: dict
    n: int
    joints: str
    gravity: str
    dh: list | None
    origins: dict | None
    kinematics: dict
    ik: dict | None
    ik_all: dict | None
    axes: str
    general: dict | None
    energies: dict | None
    short: dict | None
    base: dict | None
    recursion: dict | None
    mass_listing: dict | None
    forward_listing: dict | None
    forward_method: str
    inertials: list | None
    api: list
    functions: list | None
    parts: list
    references: list


def latex_model(derivation: Derivation, backend=None) -> LatexModel:
    """Render model of generated/latex/<robot>.tex from a derive.ir.Derivation: kinematics
    always; the inverse kinematics when derived; M, c, g when the closed forms were derived
    (`dynamics`); and whatever sections a `supplement` (e.g. a paper's) adds, in its notation."""
    robot, title, dynamics, ik = derivation.robot, derivation.title, derivation.dynamics, derivation.closed_ik
    ik = None if isinstance(ik, Decomposition) else ik  # a family with every branch: `ik_all`
    supplement = derivation.supplement or Supplement()
    tex = Latex(robot, supplement.notation)
    expanded = derivation.expanded_arm
    return LatexModel(**{
        "robot": robot.name,
        "front": title_page(robot, title, supplement, derivation.source),
        "n": robot.n,
        "joints": joint_variables(robot, tex),
        "gravity": r"\left(" + ", ".join(tex.expr(c) for c in robot.gravity) + r"\right)^{T}",
        "dh": dh_table(robot, tex) if robot.is_dh else None,
        "origins": None if robot.is_dh else joint_table(robot, tex, derivation.repairs),
        "kinematics": forward_kinematics(robot, tex, derivation.link_transforms, derivation.arm),
        "ik": inverse_kinematics(ik, tex) if ik else None,
        "ik_all": all_solutions(derivation, tex),
        "axes": text(derivation.axes),
        "general": general_split(robot, dynamics, tex) if dynamics else None,
        "energies": coriolis_and_energies(robot, dynamics, derivation.coriolis, derivation.potential, tex)
        if dynamics and derivation.coriolis is not None and derivation.potential is not None else None,
        "short": short_forms_section(robot, derivation.short, tex),
        "base": base_parameter_section(derivation.base, tex),
        "recursion": listing_section(derivation.listing, robot, supplement.notation,
                                     next((p for p in derivation.programs if p.spec.name == "inverse_dynamics"), None)),
        "mass_listing": listing_section(derivation.mass_listing, robot, supplement.notation,
                                        next((p for p in derivation.programs if p.spec.name == "mass_matrix"), None)),
        "forward_listing": listing_section(derivation.forward_listing, robot, supplement.notation, None),
        "forward_method": METHODS.get(next((p.method for p in derivation.programs
                                            if p.spec.name == "forward_dynamics"), ""), ""),
        "inertials": None if robot.is_dh else inertial_table(robot, tex),
        "api": using_the_code(robot, derivation.programs),
        # where neither T nor the closed forms are printed, what the generated code computes, and at what cost
        "functions": None if expanded else generated_functions(robot, derivation.programs),
        "parts": supplement.parts(tex),
        # the source's own references first: the document is about it
        "references": [{"key": k, "entry": e} for k, e in tuple(supplement.references) + REFERENCES],
    })
