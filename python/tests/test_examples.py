"""The examples run as written: the README's quickstart and the evaluation of the expert and a
random policy (fast tier); Stable-Baselines3's TD3 and the local Ray cluster (slow tier, in
.venv-examples: ``pytest -m slow``), and the expert's clones (slow tier, in .venv too)."""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "python" / "examples"


def run(script: str, *args: str, cwd: pathlib.Path, timeout: float) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert done.returncode == 0, f"{script} failed:\n{done.stdout}\n{done.stderr}"
    return done.stdout


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """One folder for the examples, so that they share its `cache/` of warm starts."""
    return tmp_path_factory.mktemp("examples")


def test_the_readme_quickstart_runs_as_written(workdir):
    out = run("quickstart.py", cwd=workdir, timeout=900)
    assert out.startswith("episode returns [") and "left gauge now" in out
    assert (workdir / "cache").is_dir()


def test_the_expert_and_a_random_policy_through_the_python_api(workdir):
    out = run(
        "evaluate_policies.py", "--case", "test_tiny", "--actions", "200", cwd=workdir,
        timeout=900,
    )
    lines = out.splitlines()
    assert lines[0] == "evaluation on test_tiny (200 actions, eta_mean over the last 10 periods):"
    assert [line.split()[0] for line in lines[2:]] == ["expert", "random"]


@pytest.fixture(scope="module")
def quick_file(workdir, quick) -> pathlib.Path:
    path = workdir / "py_quick.toml"
    path.write_text(quick)
    return path


@pytest.mark.slow
def test_sb3_td3_smoke(workdir, quick_file):
    out = run(
        "sb3_td3.py", "--case", str(quick_file), "--steps", "300", "--learning-starts", "100",
        "--eval-actions", "80", "--eval-periods", "4", cwd=workdir, timeout=1800,
    )
    assert "trained on 300 env-steps" in out
    rows = [line.split()[0] for line in out.splitlines() if line.startswith(("td3", "expert"))]
    assert rows == ["td3", "expert"]


@pytest.mark.slow
def test_ray_local_cluster_with_two_runners(workdir, quick_file):
    out = run(
        "ray_train.py", "--case", str(quick_file), "--num-cpus", "2", "--runners", "2",
        "--rounds", "3", "--round-steps", "20", "--episode-actions", "20", "--batch-size", "32",
        "--eval-actions", "80", "--eval-periods", "4", cwd=workdir, timeout=1800,
    )
    # Round 1 acts at random, rounds 2 and 3 with the actor; every round ends with one
    # gradient step per transition the two runners brought.
    assert "round 3/3: 120 transitions from 2 runners" in out
    assert "120 gradient steps" in out, out
    rows = [line.split()[0] for line in out.splitlines() if line.startswith(("td3", "expert"))]
    assert rows == ["td3", "expert"]



@pytest.mark.slow
def test_the_expert_cloned_from_the_observation_alone_drifts_and_with_its_phase_holds(workdir):
    out = run(
        "expert_clone.py", "--case", "test_tiny", "--actions", "200", cwd=workdir, timeout=1800,
    )
    # The fit recovers the expert's exact law on (u, X_b): a = (cos θ - 1)/0.1 u
    # - 2 tan(θ/2) sin θ/(0.1 t_a) X_b with θ = ω_e t_a, -0.5913 and -23.648 at 1.1 Hz.
    fit = re.search(r"a = (\S+) u \+ (\S+) X_b", out)
    assert fit, out
    assert abs(float(fit[1]) + 0.5913) < 0.01 and abs(float(fit[2]) + 23.648) < 0.3, out
    rows = {
        m[1]: float(m[2])
        for m in re.finditer(r"^(\S.*?)\s+[\d.]+\s+[\d.]+\s+(-?[\d.]+)%", out, re.MULTILINE)
    }
    # The exact clones hold the expert's reduction; the same +3 % gain error ruins the clone
    # that has to carry the phase itself and not the one that is given it.
    assert abs(rows["obs-only exact"] - rows["expert"]) < 5.0, out
    assert abs(rows["with phase exact"] - rows["expert"]) < 1.0, out
    assert rows["with phase +3 %"] - rows["obs-only +3 %"] > 20.0, out
