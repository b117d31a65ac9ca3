"""``plansys sim approach``: JSON output, exit codes, pictures, usage errors."""

import json

import pytest

from plansys.cli.main import main
from plansys.skills.navigation.metrics import TrialMetrics


def test_json_output_and_success_exit_code(capsys):
    code = main(
        ["sim", "approach", "--controller", "dwb", "--person-yaw", "3.14159", "--seed", "2", "--json"]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    metric_keys = [k for k in TrialMetrics.__dataclass_fields__ if k != "cost_series"]
    assert list(out) == [*metric_keys, "wall_time_s"]
    assert out["success"] is True and out["collisions"] == 0
    assert out["tau"] > 3.5 / 0.3 and out["d_min"] > 0.45


def test_plot_writes_a_png(tmp_path, capsys):
    png = tmp_path / "trial.png"
    assert main(["sim", "approach", "--person-yaw", "0", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "succeeded" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["sim", "approach", "--dt", "0"],
        ["sim", "approach", "--plot", "x.jpg"],
        ["sim", "approach", "--person-yaw", "nan"],
    ],
)
def test_bad_values_are_usage_errors(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("plansys: error:") and "Traceback" not in err


def test_navigation_failure_exits_1(monkeypatch, capsys):
    from plansys.skills.navigation import trial

    real = trial.run_trial
    monkeypatch.setattr(trial, "run_trial", lambda *a, **k: real(*a, **{**k, "timeout": 2.0}))
    assert main(["sim", "approach", "--person-yaw", "0", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["success"] is False
