"""The Gradescope autograder end to end: `dynlib-grade gradescope` writes the zip; its setup.sh
builds a venv in a temporary AUTOGRADER_ROOT (from PyPI by the pins); run_autograder grades a
correct and a wrong submission and writes Gradescope's results.json."""

import json
import os
import subprocess
import zipfile

import pytest
from class_submissions import EXERCISE, RIGHT, student_blank

from dynlib.grading.build import answer_notebook
from dynlib.grading.cli import main

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="the full sandbox (own user, namespaces) needs root")


@pytest.fixture(scope="module")
def autograder(tmp_path_factory, two_link_key):
    work = tmp_path_factory.mktemp("gradescope")
    key = two_link_key
    archive = work / "autograder.zip"
    assert main(["gradescope", key, "--out", str(archive)]) == 0
    root = work / "autograder"
    with zipfile.ZipFile(archive) as handle:
        handle.extractall(root / "source")
        names = handle.namelist()
    for name in ("setup.sh", "run_autograder"):
        os.chmod(root / "source" / name, 0o755)
    env = {**os.environ, "AUTOGRADER_ROOT": str(root)}
    env.pop("VIRTUAL_ENV", None)
    setup = subprocess.run(
        ["bash", str(root / "source" / "setup.sh")],
        cwd=root / "source",
        env=env,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert setup.returncode == 0, setup.stdout[-2000:] + setup.stderr[-2000:]
    return {"root": root, "names": names, "env": env, "key": key}


def grade(autograder, notebook, metadata):
    root = autograder["root"]
    subprocess.run(["rm", "-rf", str(root / "submission"), str(root / "results")], check=True)
    (root / "submission").mkdir()
    (root / "results").mkdir()
    import nbformat

    nbformat.write(notebook, str(root / "submission" / f"{EXERCISE}.ipynb"))
    (root / "submission_metadata.json").write_text(json.dumps(metadata))
    done = subprocess.run(
        [str(root / "source" / "run_autograder")], env=autograder["env"], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    with open(root / "results" / "results.json", encoding="utf-8") as handle:
        return json.load(handle)


def test_zip_holds_the_scripts_key_wheel_and_pins_at_its_top(autograder):
    names = autograder["names"]
    assert {"setup.sh", "run_autograder", "key.json", "requirements.txt"} <= set(names)
    assert any(n.startswith("robot_dynamics_executable-") and n.endswith(".whl") for n in names)
    assert all("/" not in n for n in names)
    pins = (autograder["root"] / "source" / "requirements.txt").read_text().split()
    assert all("==" in p for p in pins) and any(p.lower().startswith("sympy==") for p in pins)
    assert os.path.exists(autograder["root"] / "venv" / "bin" / "python")


def test_a_correct_submission_gets_full_marks(autograder):
    metadata = {"users": [{"email": "ada@example.edu", "name": "Ada", "sid": "s1001"}], "id": 1}
    data = grade(autograder, answer_notebook(student_blank(), RIGHT, student_id="s1001"), metadata)
    assert data["score"] == 9
    assert [t["name"] for t in data["tests"]] == ["M_arm", "G_arm", "inverse_dynamics"]
    assert [t["max_score"] for t in data["tests"]] == [3, 2, 4]
    assert all(t["score"] == t["max_score"] and t["visibility"] == "visible" and "output" in t for t in data["tests"])


def test_a_wrong_submission_gets_only_its_right_part(autograder):
    wrong = {**RIGHT, "G_arm": RIGHT["G_arm"].replace("= sp.Matrix([", "= -sp.Matrix([")}
    notebook = answer_notebook(student_blank(), wrong, student_id="bo_example.edu")  # the id Gradescope's email gives
    data = grade(autograder, notebook, {"users": [{"email": "bo@example.edu"}]})
    assert data["score"] == 7
    assert [t["score"] for t in data["tests"]] == [3, 0, 4]
    assert data["tests"][1]["output"]


def test_a_chinese_notebook_gets_chinese_results_in_the_autograders_own_venv(autograder):
    """The venv setup.sh built holds what Chinese feedback needs (polib, the wheel's catalogue)."""
    wrong = {**RIGHT, "G_arm": RIGHT["G_arm"].replace("= sp.Matrix([", "= -sp.Matrix([")}
    notebook = answer_notebook(student_blank(), wrong, student_id="zhang_example.edu")
    notebook.metadata["dynlib"] = {"language": "zh_CN"}
    data = grade(autograder, notebook, {"users": [{"email": "zhang@example.edu"}]})
    assert [t["score"] for t in data["tests"]] == [3, 0, 4]
    assert data["tests"][1]["output"] == "符号错误：你的答案是正确答案的相反数"
    assert data["tests"][0]["output"] == "正确"
