"""The notebooks run top to bottom in a kernel of this interpreter (its venv), without an error in any
cell or display hook, and are stored without outputs; Fig. 2 is a valid PNG, the same bytes every call."""
import json
import struct
import sys
import zlib

import nbformat
import pytest
from nbclient import NotebookClient
from paths import ROOT

from derive.padhy1992.figures import fig2_png

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
KERNEL = "scara-venv"
CELL_TIMEOUT = 120  # s; all notebooks together take about half a minute on two cores
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@pytest.fixture(scope="module")
def kernel_dir(tmp_path_factory, monkeypatch_module):
    """A kernelspec that starts ipykernel with this very interpreter, found first on JUPYTER_PATH,
    so that no user-wide 'python3' kernel from another environment is picked up."""
    root = tmp_path_factory.mktemp("jupyter")
    spec = root / "kernels" / KERNEL
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"}))
    monkeypatch_module.setenv("JUPYTER_PATH", str(root))
    # the inline backend renders every figure after its cell, so a figure that cannot draw is an error
    monkeypatch_module.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    return root


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 3, NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert not dirty, f"{path.name}: cells {dirty} carry outputs; clear them before committing"


def _errors(nb) -> list:
    """Error outputs the kernel reported without failing the cell (e.g. from a display hook)."""
    found = []
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            if out.output_type == "error":
                found.append(f"cell {i}: {out.ename}: {out.evalue}")
            elif out.output_type == "stream" and "Error in callback" in out.text:
                found.append(f"cell {i}: {out.text.strip()}")
    return found


@pytest.mark.slow  # a kernel per notebook; the identification one alone is about a minute
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs(path, kernel_dir):
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name=KERNEL,
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()  # raises CellExecutionError, naming the cell, on the first failing cell
    assert not _errors(nb), _errors(nb)


def _chunks(png: bytes):
    """(type, data) of each PNG chunk, checking every CRC."""
    offset = len(PNG_SIGNATURE)
    while offset < len(png):
        (length,) = struct.unpack(">I", png[offset:offset + 4])
        kind, data = png[offset + 4:offset + 8], png[offset + 8:offset + 8 + length]
        (crc,) = struct.unpack(">I", png[offset + 8 + length:offset + 12 + length])
        assert zlib.crc32(kind + data) == crc, f"bad CRC in chunk {kind!r}"
        yield kind, data
        offset += 12 + length


def test_fig2_png_is_deterministic_and_valid():
    first, second = fig2_png(), fig2_png()
    assert first == second
    assert first.startswith(PNG_SIGNATURE)
    chunks = list(_chunks(first))
    kinds = [k for k, _ in chunks]
    assert kinds[0] == b"IHDR" and kinds[-1] == b"IEND" and b"IDAT" in kinds
    width, height = struct.unpack(">II", chunks[0][1][:8])
    assert (width, height) == (900, 540)
    assert not {b"tIME", b"tEXt", b"iTXt", b"zTXt"} & set(kinds), "no timestamps or text metadata"
