"""Execute notebooks in place, so that their stored outputs are a fresh, clean run.

    python tools/run_notebooks.py chapters/*.ipynb

Every chapter notebook is stored with its outputs; nbval later re-runs it and compares.
Running them through this script (and not by hand in Jupyter) keeps the stored files
free of timings and widget state that differ from run to run. The kernelspec is stored
exactly as JupyterLab writes it, so that opening a notebook there does not change the file.
"""

import argparse
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient

# What JupyterLab 4 stores for the ipykernel kernel; anything else it rewrites on opening.
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}


def coalesce_streams(outputs):
    """Merge consecutive stream outputs of the same stream, as JupyterLab does when it saves.

    How a kernel splits printed text into messages depends on timing, so unmerged streams
    would differ from run to run (and from what JupyterLab writes back).
    """
    merged = []
    for output in outputs:
        last = merged[-1] if merged else None
        if (
            output.output_type == "stream"
            and last is not None
            and last.output_type == "stream"
            and last.name == output.name
        ):
            last.text += output.text
        else:
            merged.append(output)
    return merged


def run(path: Path, timeout: int) -> None:
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
        record_timing=False,
    )
    client.execute()
    # nbclient needs widget state while it runs (Output widgets break without it), but
    # stored state would differ on every run and the static book cannot use it.
    nb.metadata.pop("widgets", None)
    nb.metadata["kernelspec"] = KERNELSPEC
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell.outputs = coalesce_streams(cell.outputs)
    nbformat.write(nb, path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--timeout", type=int, default=600, help="seconds allowed per cell")
    args = parser.parse_args(argv)
    for path in args.notebooks:
        print(f"running {path}", flush=True)
        run(path, args.timeout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
