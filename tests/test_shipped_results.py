"""The shipped policies and the baseline evaluate exactly as recorded: a regression check of the
README's table on its first two trials per row, through ``training/evaluate.py`` itself.

The recorded distances were produced by the code before the environment-contract refactor
(``EnvConfig``): they must not change while the dynamics do not. MuJoCo and the controller are
bitwise reproducible across the x86-64 machines we ran on for the default gait; torch's float32
kernels are not (an AVX2 machine rounds the policy's actions differently, which a 17 s walk
amplifies to about 0.2 % in distance, and an AMD EPYC that torch also reports as AVX512 gave
0.4 %). torch's CPU capability does not tell which machines agree to the bit, so the baseline
rows are compared exactly and the learned rows to 1 % everywhere.
"""

from __future__ import annotations

import json

import pytest
from conftest import REPO_ROOT, load_script

#: First two trials of each row of ``python training/evaluate.py`` (test seeds 20000, 20001,
#: reset seeds 1000, 1001, 17 s), distances along the start heading [m].
RECORDED = {
    "Baseline | flat": [4.800057226730693, 4.808808918976029],
    "Baseline | rough L4 (held out)": [4.7240258750932105, 4.619407263989416],
    "Adaptive RL | rough L4 (held out)": [21.655467861113188, 21.566164187717316],
    "Adaptive RL | flat": [21.947831193248714, 22.230794930939503],
    "Residual RL | rough L4 (held out)": [10.379032393445147, 10.83083222663331],
}


@pytest.mark.skipif(
    not (REPO_ROOT / "policies" / "adaptive_gait" / "final_model.zip").is_file(), reason="no shipped policies"
)
def test_evaluate_reproduces_the_recorded_trials(tmp_path):
    evaluate = load_script("training/evaluate.py")
    out = tmp_path / "evaluation.json"
    assert evaluate.main(["--trials", "2", "--json", str(out), "--plot", str(tmp_path / "xt.png")]) == 0
    detail = json.loads(out.read_text())["trials_detail"]
    assert sorted(detail) == sorted(RECORDED)
    for row, expected in RECORDED.items():
        got = [t["distance"] for t in detail[row]]
        assert not any(t["fell"] for t in detail[row]), row
        if row.startswith("Baseline"):
            assert got == expected, row  # to the last bit
        else:
            assert got == pytest.approx(expected, rel=0.01), row
