"""The example notebook docs/examples/quickstart.ipynb: executed here at a few simulated seconds (nbclient), and
committed with the outputs of a real execution so that the docs site renders them without running it.

To execute it again and save its outputs (at the notebook's own durations, a few minutes on two cores):
``python tests/test_notebook.py`` from the repository root.
"""

import os
import shutil
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parents[1] / "docs" / "examples" / "quickstart.ipynb"
SECONDS = "CPGCTL_QUICKSTART_SECONDS"
"""The environment variable the notebook's parameter cell reads: simulated seconds of its training."""


def execute(folder: Path, seconds: str | None = None, timeout: int = 600):
    """The notebook executed in ``folder`` (its run folder is made there), ``seconds`` of training if given."""
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    previous = os.environ.get(SECONDS)
    if seconds is not None:
        os.environ[SECONDS] = seconds  # the kernel inherits this process's environment
    try:
        NotebookClient(notebook, timeout=timeout, kernel_name="python3", resources={"metadata": {"path": str(folder)}}).execute()
    finally:
        if previous is None:
            os.environ.pop(SECONDS, None)
        else:
            os.environ[SECONDS] = previous
    return notebook


def _images(notebook) -> int:
    return sum("image/png" in out.get("data", {}) for cell in notebook.cells if cell.cell_type == "code"
               for out in cell.outputs)


def _check_outputs(notebook) -> None:
    for cell in notebook.cells:
        if cell.cell_type != "code":
            continue
        assert cell.execution_count is not None, cell.source[:60]
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source[:60]
    assert _images(notebook) >= 2  # the pose error and the custom figure


def test_notebook_runs_at_reduced_duration(tmp_path):
    notebook = execute(tmp_path, seconds="4")
    _check_outputs(notebook)
    assert (tmp_path / "results" / "quickstart" / "phase-shift.h5").is_file()
    assert (tmp_path / "results" / "quickstart" / "export" / "phase-shift.nc").is_file()


def test_committed_notebook_holds_the_outputs_of_a_run():
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    _check_outputs(notebook)
    counts = [c.execution_count for c in notebook.cells if c.cell_type == "code"]
    assert counts == list(range(1, len(counts) + 1))  # one execution from the top, in order
    text = NOTEBOOK.read_text()
    for machine_path in ("/tmp/", "/work/", "/home/", "/root/"):
        assert machine_path not in text


if __name__ == "__main__":
    work = Path(sys.argv[1] if len(sys.argv) > 1 else "results/notebook-run")
    shutil.rmtree(work / "results" / "quickstart", ignore_errors=True)
    work.mkdir(parents=True, exist_ok=True)
    executed = execute(work.resolve(), timeout=3600)
    _check_outputs(executed)
    nbformat.write(executed, NOTEBOOK)
    print(f"wrote {NOTEBOOK} (executed in {work})")
