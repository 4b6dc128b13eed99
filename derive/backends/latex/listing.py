"""The document's sections for every robot whatever its size: the inverse dynamics as the customized
recursion's listing (derive.algorithms.listing), printed link by link, forward then backward, each
named intermediate on its own short equation; and "Using the code", each generated function with its
C and Python signature.
"""
from __future__ import annotations

import re

from derive.backends.c.model import array_size, output_size
from derive.backends.latex.document import BUDGET, EQUALS, Latex, text, width
from derive.ir import Listing, Program, operation_count
from derive.model import Robot

# the LaTeX of each labelled quantity of the recursion (derive.ir.Listing.labels), link i in frame i
QUANTITIES = {"omega": r"\omega", "omegad": r"\dot\omega", "vdot": r"\dot v", "u": "U", "F": "F", "N": "N",
              "f": "f", "n": "n", "mc": "m^{c}", "hc": "h^{c}", "Ic": "I^{c}"}
MATRICES = ("u", "Ic")  # quantities labelled by their 3x3 entries (row-major), the others by axis
AXES = "xyz"
OUTPUT = re.compile(r"([A-Za-z]+)(\d+)(?:_(\d+))?")  # a listing's output: tau3, M2_5
PER_ROW = 3  # equations side by side, when they are short enough
GAP = 4.0  # the \qquad between two equations of a row, in letters


def notation(listing: Listing) -> dict:
    """{symbol name: LaTeX} of every name in the listing: the recursion's vectors by quantity, link
    and axis (omega_{3,z}, U_{2,xy}); the parameter groups K_k; the other intermediates W_k."""
    names, helpers, groups = {}, 0, 0
    for kind, _, lines in listing.blocks:
        for symbol, _ in lines:
            if symbol in listing.labels:
                quantity, link, k = listing.labels[symbol]
                axis = AXES[k // 3] + AXES[k % 3] if quantity in MATRICES else "" if quantity == "mc" else AXES[k]
                names[symbol.name] = f"{QUANTITIES[quantity]}_{{{link + 1}{',' + axis if axis else ''}}}"
            elif kind == "parameters":
                groups += 1
                names[symbol.name] = f"K_{{{groups}}}"
            else:
                helpers += 1
                names[symbol.name] = f"W_{{{helpers}}}"
    for symbol, _ in listing.outputs:  # tau3 -> tau_3, M2_5 -> M_25; the robot's own (q1_dd) as they are
        match = OUTPUT.fullmatch(symbol.name)
        if match is None:
            continue
        base, i, j = match.groups()
        names[symbol.name] = (r"\tau" if base == "tau" else base) + f"_{{{i}{j or ''}}}"
    return names


def _rows(tex: Latex, lines) -> list:
    """The equations packed into align* rows: up to PER_ROW short ones side by side while the row
    fits the line (a \\qquad between them), a long one on its own row, broken into lines after its
    first."""
    rows: list[dict] = []
    for symbol, expr in lines:
        lhs, rhs = tex.expr(symbol), tex.expr(expr)
        size = width(lhs) + EQUALS + width(rhs)
        last = rows[-1] if rows else None
        if (last and not last["more"] and len(last["cells"]) < PER_ROW
                and last["width"] + GAP + size <= BUDGET - GAP):
            # side by side, aligned with nothing: align* would add up every column's widest entry
            last["cells"][-1] += rf" \qquad {lhs} = {rhs}"
            last["width"] += GAP + size
        elif size <= BUDGET:
            rows.append({"cells": [f"{lhs} &= {rhs}"], "more": [], "width": size})
        else:
            first, *more = tex.lines(expr, width(lhs))
            rows.append({"cells": [f"{lhs} &= {first}"], "more": more, "width": BUDGET})
    return rows


def _title(kind: str, link: int | None) -> str:
    if kind == "program":
        return "The program"
    if kind == "parameters" or link is None:
        return "Parameter groups"
    i = link + 1
    if kind == "composite":
        return rf"Composite body {i} (links {i} to $n$): $m^{{c}}_{{{i}}}$, $h^{{c}}_{{{i}}}$, $I^{{c}}_{{{i}}}$"
    if kind == "column":
        return rf"Column {i}: joint {i}'s unit acceleration, carried inwards"
    if kind == "forward":
        return rf"Forward, link {i}: $\omega_{{{i}}}$, $\dot\omega_{{{i}}}$, $\dot v_{{{i}}}$, $U_{{{i}}}$"
    return rf"Backward, link {i}: $F_{{{i}}}$, $N_{{{i}}}$, $f_{{{i}}}$, $n_{{{i}}}$"


def listing_section(listing: Listing | None, robot: Robot, extra: dict, program: Program | None) -> dict | None:
    """The listing as the template places it: blocks {"title", "rows"} (a link's loads and backward
    pass in one block), the joint forces, the operation counts of the listing and of the generated
    code (`program`, after CSE); and `equations` ((symbol, expression), ...) in the order printed,
    the very expressions behind the text (tests/test_document.py evaluates them)."""
    if listing is None:
        return None
    tex = Latex(robot, {**extra, **notation(listing)})
    blocks: list[dict] = []
    for kind, link, lines in listing.blocks:
        title = _title("backward" if kind == "loads" else kind, link)
        if blocks and blocks[-1]["title"] == title:
            blocks[-1]["lines"] += lines
        else:
            blocks.append({"title": title, "lines": list(lines)})
    equations = tuple(e for block in blocks for e in block["lines"]) + listing.outputs
    counts = dict(listing.counts)
    return {"blocks": [{"title": b["title"], "rows": _rows(tex, b["lines"])} for b in blocks],
            "outputs": _rows(tex, listing.outputs), "mul": counts.get("mul", 0), "add": counts.get("add", 0),
            "lines": len(equations), "code": _code_counts(program), "equations": equations}


def _code_counts(program: Program | None) -> dict | None:
    # the generated inverse_dynamics after CSE, for comparison with the listing
    if program is None:
        return None
    counts = operation_count(program)
    return {"mul": counts["mul"], "add": counts["add"]}


def _row(robot: Robot, name: str, returns: str, inputs: list, outputs: list, vector: str, doc: str, code: str) -> dict:
    # one function's C prototype and Python call, broken after its commas (\allowbreak) so that a
    # long one fits the page
    prefix = robot.name.upper()
    size = f"{prefix}_{'NP' if vector == 'p' else 'NG'}"
    c_args = [f"const double {vector}[{size}]"] + [f"const double {a}[{length}]" for a, length in inputs]
    c_args += [f"double {o}[{s}]" for o, s in outputs]
    return {"c": text(f"{code} {robot.name}_{name}(") + r",\allowbreak{} ".join(map(text, c_args)) + ")",
            "python": text(f"{name}(") + r",\allowbreak{} ".join(map(text, [*(a for a, _ in inputs), vector])) + ")",
            "returns": text(returns), "doc": text(doc)}


# The functions the templates write around the generated kernels: (name, inputs with their dimension,
# outputs, doc, returns); each returns PREFIX_OK, PREFIX_SINGULAR (a pivot of M below its threshold) or
# PREFIX_INVALID_INPUT in C. NV is the velocity's length (NQ's unless the base floats).
CHECKED = (
    ("forward_dynamics", [("q", "NQ"), ("qd", "NV"), ("tau", "NV")], [("qdd", "NV")],
     "Joint accelerations qdd = M(q)^-1 (tau - h(q, qd)); refuses a singular M.", "qdd: rad/s^2, m/s^2"),
    ("mass_matrix_inverse", [("q", "NQ")], [("minv", "NV * NV")], "M(q)^-1 in closed form; refuses a singular M.",
     "minv: NV x NV, row-major"),
    ("forward_dynamics_derivatives", [("q", "NQ"), ("qd", "NQ"), ("tau", "NQ")],
     [("dqdd_dq", "NQ * NQ"), ("dqdd_dqd", "NQ * NQ"), ("minv", "NQ * NQ")],
     "d qdd / d q, d qdd / d qd and M^-1 at qdd = forward_dynamics(q, qd, tau); refuses a singular M.",
     "NQ x NQ each, row-major"),
)


def using_the_code(robot: Robot, programs) -> list:
    """One row per public function: its C prototype and Python call (TeX-escaped), and what it
    returns with its units (the spec's own words). The internal kernels (whose pivots the templates
    check) are listed as the checked functions that call them."""
    rows = []
    for program in programs:
        spec = program.spec
        if spec.internal:
            continue
        rows.append(_row(robot, spec.name, "; ".join(f"{o.name}: {o.doc}" for o in spec.outputs),
                         [(a.name, array_size(robot, a.dims)[0]) for a in spec.inputs],
                         [(o.name, output_size(robot, o)) for o in spec.outputs],
                         spec.vector, spec.doc, "void"))
    derivatives = any(p.spec.name == "inverse_dynamics_derivatives" for p in programs)
    prefix = robot.name.upper()
    velocity = "NQ" if robot.nv == robot.nq else "NV"

    def sized(pairs):  # the dimensions as the header's macros
        return [(a, " * ".join(f"{prefix}_{velocity if d == 'NV' else d}" for d in size.split(" * ")))
                for a, size in pairs]
    for name, inputs, outputs, doc, returns in CHECKED:
        if name.endswith("_derivatives") and not derivatives:
            continue
        returns = returns.replace("NV x NV", f"{velocity} x {velocity}")
        rows.append(_row(robot, name, f"{returns}; in C the status {prefix}_OK, {prefix}_SINGULAR or "
                         f"{prefix}_INVALID_INPUT (outputs untouched)", sized(inputs), sized(outputs), "p", doc,
                         "int"))
    return rows
