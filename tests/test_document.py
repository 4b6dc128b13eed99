"""The LaTeX documents under generated/latex/: each builds with pdflatex to a clean log (no overfull
line wider than 10 pt, no rerun or undefined-reference warning) and keeps every formula inside the
text block; they hold mathematics, not program text; the generic document names no paper, whose
notation reaches the printer as data."""
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import sympy as sp
from generated_code import find_tool
from paths import GENERATED, ROOT

from derive.backends.latex.document import BUDGET, Latex, width
from derive.backends.latex.printer import DocumentLatexPrinter
from derive.padhy1992 import document as padhy
from derive.padhy1992 import errata
from derive.padhy1992.scara import d2, l3, scara

DOCUMENTS = sorted(p.stem for p in (GENERATED / "latex").glob("*.tex"))
MARGIN_PT = 2 / 2.54 * 72  # the template's geometry margin, 2 cm
OVERFULL = re.compile(r"Overfull \\hbox \(([\d.]+)pt too wide\)")
PROBLEMS = re.compile(r"Rerun|undefined|There were multiply-defined", re.I)
PROGRAM_TEXT = re.compile(r"\bTrue\b|\bFalse\b|_dd|theta\d|_d\b|d3dd|\bm_eff\b|\bsqrt\(|\*\*")


def pdflatex_log(tex: Path, cwd: Path) -> str:
    """The log of pdflatex on `tex`, run in `cwd` until the cross-references settle (at most four
    times, as latexmk would); a failing run fails the test with pdflatex's last output."""
    pdflatex = find_tool("pdflatex")
    for _ in range(4):
        run = subprocess.run([pdflatex, "-interaction=nonstopmode", "-halt-on-error", str(tex)], cwd=cwd,
                             capture_output=True, text=True)
        assert run.returncode == 0, f"{tex.name}: pdflatex failed\n{run.stdout[-3000:]}"
        log = (cwd / f"{tex.stem}.log").read_text(errors="replace")
        if "Rerun" not in log:
            break
    return log


def assert_clean(log: str, name: str) -> None:
    """No line overfull by more than 10 pt, no unsettled or undefined reference."""
    wide = [float(w) for w in OVERFULL.findall(log)]
    assert not [w for w in wide if w > 10.0], f"{name}: overfull lines {wide} pt"
    assert not PROBLEMS.findall(log), f"{name}: " + "; ".join(line for line in log.splitlines() if PROBLEMS.search(line))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Every generated document built with pdflatex, in a copy of generated/'s layout (figures
    next to latex/, as the documents' \\graphicspath expects); run until the cross-references settle,
    as latexmk would. Returns {name: (log text, pdf path)}."""
    root = tmp_path_factory.mktemp("documents")
    shutil.copytree(GENERATED / "latex", root / "latex")
    shutil.copytree(GENERATED / "figures", root / "figures")
    return {name: (pdflatex_log(root / "latex" / f"{name}.tex", root / "latex"), root / "latex" / f"{name}.pdf")
            for name in DOCUMENTS}


@pytest.mark.slow  # every generated document through pdflatex (the module's `built`)
@pytest.mark.xdist_group("documents")  # one worker builds them all once
@pytest.mark.parametrize("name", DOCUMENTS)
def test_document_builds_with_a_clean_log(built, name):
    log, pdf = built[name]
    assert pdf.stat().st_size > 10000
    assert_clean(log, name)


@pytest.mark.slow  # every generated document through pdflatex (the module's `built`)
@pytest.mark.xdist_group("documents")  # one worker builds them all once
@pytest.mark.parametrize("name", DOCUMENTS)
def test_every_formula_lies_inside_the_text_block(built, name):
    # amsmath's align* moves a too-wide display into the margin without an overfull warning: the
    # words' boxes in the PDF show it
    pdftotext = find_tool("pdftotext")
    _, pdf = built[name]
    boxes = subprocess.run([pdftotext, "-bbox", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
    for number, page in enumerate(boxes.split("<page ")[1:], start=1):
        page_width = float(re.search(r'width="([\d.]+)"', page).group(1))
        for x_min, x_max in re.findall(r'xMin="([\d.]+)" yMin="[\d.]+" xMax="([\d.]+)"', page):
            assert float(x_min) > MARGIN_PT - 10 and float(x_max) < page_width - MARGIN_PT + 10, \
                f"{name}, page {number}: a word at x = {x_min}..{x_max} pt lies outside the text block"


@pytest.mark.parametrize("name", DOCUMENTS)
def test_document_holds_no_program_text(name):
    body = (GENERATED / "latex" / f"{name}.tex").read_text()
    found = sorted({m.group(0) for m in PROGRAM_TEXT.finditer(body)})
    assert not found, f"{name}.tex: program text {found}"


def test_scara_document_has_the_paper_title_page_figure_and_bibliography():
    tex = (GENERATED / "latex" / "scara.tex").read_text()
    assert "Robotics and Autonomous Systems 10 (1992) 71--78" in tex.split(r"\end{titlepage}")[0]
    assert r"\tableofcontents" in tex
    assert r"\includegraphics[width=0.9\textwidth]{fig2_torques.png}" in tex
    assert (GENERATED / "figures" / "fig2_torques.png").is_file()
    cited = set(re.findall(r"\\cite\{([^}]+)\}", tex))
    listed = set(re.findall(r"\\bibitem\{([^}]+)\}", tex))
    assert {"padhy1992", "luh1980", "featherstone2008", "khalil2002"} <= cited == listed
    # Omega wherever the moments carry its definition (links 1 and 2)
    recursion = tex.split(r"\section{Newton--Euler recursion")[1].split(r"\section{Joint forces}")[0]
    assert recursion.count(r"\Omega") >= 4 and "2 d_2 m_{\\mathrm{eff}} + 2 m_{\\mathrm{eff}} d_3" not in recursion


def test_other_documents_take_their_title_from_the_description_and_name_no_paper():
    for name in set(DOCUMENTS) - {"scara"}:
        tex = (GENERATED / "latex" / f"{name}.tex").read_text()
        assert "padhy" not in tex.lower(), name
        assert rf"\texttt{{{name}.toml}}" in tex


def test_generic_document_code_names_no_paper():
    for rel in ("derive/backends/latex/document.py", "derive/backends/latex/printer.py", "templates/latex/robot.tex.j2",
                "templates/latex/macros.tex.j2"):
        assert "padhy" not in (ROOT / rel).read_text().lower(), rel


def test_notation_reaches_the_printer_as_data():
    lam, q1d, q3dd, q1 = sp.symbols("Lambda q1_d q3_dd q1")
    assert DocumentLatexPrinter().doprint(lam) == "Lambda"
    printer = DocumentLatexPrinter({3}, {"Lambda": r"\Lambda"})
    assert printer.doprint(lam * q1d) == r"\Lambda \dot\theta_1"
    assert printer.doprint(q3dd) == r"\ddot d_3"
    assert printer.doprint(sp.atan2(q1, q1d)) == r"\operatorname{atan2}(\theta_1, \dot\theta_1)"


def test_long_sums_break_into_lines_that_fit():
    robot = scara()
    tex = Latex(robot)
    long_sum = sp.Add(*[sp.Symbol(f"m{i}") * sp.Symbol(f"l{i}") * q for i in range(1, 5) for q in robot.qd + robot.qdd])
    lines = tex.lines(long_sum, width("M_{11}"))
    assert len(lines) > 1 and all(width(line) <= BUDGET for line in lines)
    assert width(r"\frac{a + b}{c}") == pytest.approx(width("a + b") + 0.4)


def test_omega_replaces_its_definition_only_where_it_is_defined():
    m_eff, d3, m3, om, x = padhy.paper.m_eff, padhy.paper.d3, padhy.paper.m3, padhy.paper.Omega, sp.Symbol("x")
    assert padhy.with_omega(sp.expand(x * ((d2 + d3) * m_eff - m3 * l3 / 2))) == om * x
    third = sp.expand(x * (d3 * m_eff - m3 * l3 / 2))  # link 3's moment has no d2: no Omega there
    assert padhy.with_omega(third) == third


def test_every_erratum_note_and_claim_has_its_latex_form():
    data = json.loads((GENERATED / "errata" / "scara.json").read_text())
    for entry in data["entries"]:
        own = entry["note"].replace(errata.STATIC_NOTE, "").strip("; ")
        assert not own or entry["label"] in padhy.NOTES, entry["label"]
    assert [c["claim"] for c in data["claims"]] == list(padhy.CLAIMS)
    assert set(padhy.STATUS) == {errata.MATCHES, errata.MISPRINT, errata.STATIC_ONLY, errata.OMITTED}


def _listing_sections(name: str) -> tuple:
    # the document's own model of the two listings (inverse dynamics, mass matrix), from a fresh
    # derivation of the shipped robot
    from derive.app import Stages, derive_description
    from derive.backends.latex.model import latex_model
    from derive.readers import ROBOTS, load

    derived = derive_description(load(ROBOTS / f"{name}.toml"), Stages(verbose=False))
    model = latex_model(derived.derivation)
    assert model.recursion is not None and model.mass_listing is not None, name
    return model.recursion, model.mass_listing


def _printed_values(equations, robot, p, q, qd, qdd) -> dict:
    # every printed line evaluated in order from its own expression, at one state
    import numpy as np

    from derive.simplification import trig_pairs

    values: dict = {s: p[s.name] for s in robot.parameters}
    for k in range(robot.n):
        values.update({robot.q[k]: q[k], robot.qd[k]: qd[k], robot.qdd[k]: qdd[k],
                       sp.sign(robot.qd[k]): float(np.sign(qd[k]))})
    for joint, c, s in trig_pairs(robot):
        values[c], values[s] = np.cos(values[joint]), np.sin(values[joint])
    for symbol, expr in equations:
        values[symbol] = float(sp.sympify(expr).xreplace(values))
    return values


@pytest.mark.parametrize("name", [pytest.param(n, marks=() if n == "planar2r" else pytest.mark.slow)
                                  for n in sorted(p.stem for p in (ROOT / "derive" / "robots").glob("*.toml"))])
def test_the_printed_recursion_gives_pinocchios_joint_forces(name):
    # every printed intermediate evaluated in order from the very expressions the document prints
    # (not the generated code), at random states and parameters: the printed tau against
    # pinocchio.rnea, and the printed composite-body M against crba (armature added)
    import numpy as np
    import reference as ref

    from derive.readers import ROBOTS, load

    recursion, mass = _listing_sections(name)
    robot = load(ROBOTS / f"{name}.toml").robot
    rng = np.random.default_rng(11)
    n = robot.n
    for _ in range(3):
        p = ref.random_chain_parameters(rng, robot)
        if name == "scara":
            p["Ia4"] = 1e-3  # the paper's link 4 has no inertia; any value works for inverse dynamics
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)
        values = _printed_values(recursion["equations"], robot, p, q, qd, qdd)
        tau = np.array([values[sp.Symbol(f"tau{i + 1}")] for i in range(n)])
        model, data = ref.pinocchio_model(robot, p)
        want = ref.pinocchio_inverse_dynamics(model, data, ref.numeric_chain(robot, p).links, q, qd, qdd)
        np.testing.assert_allclose(tau, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
        values = _printed_values(mass["equations"], robot, p, q, qd, qdd)
        printed = np.array([[values[sp.Symbol(f"M{min(i, j) + 1}_{max(i, j) + 1}")] for j in range(n)] for i in range(n)])
        want_m = ref.pinocchio_mass_matrix(model, data, q)
        np.testing.assert_allclose(printed, want_m, rtol=1e-9, atol=1e-9 * np.abs(want_m).max())
    assert recursion["lines"] == len(recursion["equations"]) and recursion["mul"] > 0


def _section_pages(toc: str, title: str) -> int:
    # the pages a section spans, from the table of contents: its first page to the next section's
    entries = re.findall(r"\\contentsline \{section\}\{\\numberline \{\d+\}(.*?)\}\{(\d+)\}", toc)
    pages = [(name, int(page)) for name, page in entries]
    k = next(i for i, (name, _) in enumerate(pages) if name.startswith(title))
    return pages[k + 1][1] - pages[k][1] + 1 if k + 1 < len(pages) else 1


@pytest.mark.slow  # the built PDFs (the module's `built`)
def test_the_pumas_inverse_dynamics_fits_six_pages(built):
    _, pdf = built["puma560"]
    toc = pdf.with_suffix(".toc").read_text()
    assert _section_pages(toc, "Inverse dynamics: the customized recursion") <= 6


@pytest.mark.slow  # derives the PUMA and the Stanford arm
@pytest.mark.parametrize("name", ["puma560", "stanford"])
def test_the_short_closed_forms_are_pinocchios(name):
    # every entry the document prints in closed form (gravity, M, C, V) against Pinocchio at random
    # states: computeGeneralizedGravity, crba (armature added), the Coriolis matrix, and the potential
    # energy relative to q = 0
    import numpy as np
    import pinocchio as pin
    import reference as ref

    from derive.app import Stages, derive_description
    from derive.readers import ROBOTS, load
    from derive.simplification import trig_pairs

    robot = load(ROBOTS / f"{name}.toml").robot
    short = derive_description(load(ROBOTS / f"{name}.toml"), Stages(verbose=False)).derivation.short
    assert short is not None and any(e is not None for e in short.mass) and all(e is not None for e in short.gravity)
    rng = np.random.default_rng(5)
    n = robot.n
    for _ in range(3):
        p = ref.random_chain_parameters(rng, robot)
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n)
        values: dict = {s: p[s.name] for s in robot.parameters}
        values.update({**dict(zip(robot.q, q)), **dict(zip(robot.qd, qd))})
        for joint, c, s in trig_pairs(robot):
            values[c], values[s] = np.cos(values[joint]), np.sin(values[joint])

        def value(e, values=values):
            return float(sp.sympify(e).xreplace(values))

        model, data = ref.pinocchio_model(robot, p)
        gravity = pin.computeGeneralizedGravity(model, data, q)
        mass = ref.pinocchio_mass_matrix(model, data, q)
        coriolis = pin.computeCoriolisMatrix(model, data, q, qd)
        energy = pin.computePotentialEnergy(model, data, q) - pin.computePotentialEnergy(model, data, np.zeros(n))
        scale = max(np.abs(mass).max(), np.abs(gravity).max())
        for k, e in enumerate(short.gravity):
            assert abs(value(e) - gravity[k]) <= 1e-9 * scale, (k, e)
        for k, e in enumerate(short.mass):
            if e is not None:
                assert abs(value(e) - mass[k // n, k % n]) <= 1e-9 * scale, (k, e)
        for k, e in enumerate(short.coriolis):
            if e is not None:
                assert abs(value(e) - coriolis[k // n, k % n]) <= 1e-9 * scale, (k, e)
        if short.potential is not None:
            assert abs(value(short.potential) - energy) <= 1e-9 * max(1.0, abs(energy))


@pytest.mark.slow  # derives the robots
@pytest.mark.parametrize("name", ["scara", "cobra600"])
def test_the_printed_forward_dynamics_is_pinocchios_aba(name):
    # the forward dynamics' program as the document prints it, evaluated line by line, against
    # pinocchio.aba with the friction and armature of the same parameters
    import numpy as np
    import pinocchio as pin
    import reference as ref

    from derive.app import Stages, derive_description
    from derive.backends.latex.model import latex_model
    from derive.readers import ROBOTS, load

    robot = load(ROBOTS / f"{name}.toml").robot
    section = latex_model(derive_description(load(ROBOTS / f"{name}.toml"), Stages(verbose=False)).derivation).forward_listing
    assert section is not None
    rng = np.random.default_rng(3)
    n = robot.n
    for _ in range(3):
        p = ref.random_chain_parameters(rng, robot)
        q, qd, tau = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)
        values = _printed_values([], robot, p, q, qd, np.zeros(n))
        values.update({sp.Symbol(f"{s.name}_tau", real=True): t for s, t in zip(robot.q, tau)})
        for symbol, expr in section["equations"]:
            values[symbol] = float(sp.sympify(expr).xreplace(values))
        qdd = np.array([values[s] for s in robot.qdd])
        model, data = ref.pinocchio_model(robot, p)
        links = ref.numeric_chain(robot, p).links
        # aba of tau less the friction (pinocchio's model carries the armature)
        want = pin.aba(model, data, q, qd, tau - ref.friction_numeric(links, qd, np.zeros(n)))
        np.testing.assert_allclose(qdd, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
