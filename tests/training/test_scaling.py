"""experiment scaling: the data-scaling curve collected from several transfer runs' results.json."""

from __future__ import annotations

import json

import pytest

from synthgen.errors import UsageError
from training.cli import main
from training.experiment.scaling import load_runs, scaling_markdown, scaling_points


def fake_results(views: int, abs_rel: float, seeds: int = 2) -> dict:
    """The parts of an experiment transfer results.json that the scaling curve reads."""
    block = {"mean": {"abs_rel": abs_rel, "rmse": 10 * abs_rel, "delta1": 1 - abs_rel},
             "sd": {"abs_rel": 0.01, "rmse": 0.1, "delta1": 0.01},
             "ci95": {"abs_rel": [abs_rel - 0.02, abs_rel + 0.02]}}
    people = {"none": {"count": 40, "ground_error_m_median": [abs_rel * 4, 0.2], "depth_rel_median": [abs_rel, 0.01],
                       "by_distance": {"10-25 m": {"count": 20, "ground_error_m_median": [abs_rel * 3, 0.1]},
                                       "25-50 m": {"count": 10, "ground_error_m_median": [abs_rel * 6, 0.3]}}}}
    models = [{"arm": "k", "phase": "pretrain", "seed": s,
               "by_align": {"metric": {"error_3d_median": abs_rel * 5 + s, "depth_abs_rel": abs_rel,
                                       "spearman": None if s else 0.8}}} for s in range(seeds)]
    return {"experiment": "transfer", "budget": "tiny", "seeds": list(range(seeds)), "views": {"n": views, "groups": {}},
            "data": {"synthetic_frames": {"outdoor": views}},
            "arms": {"k": {"label": "new recipe", "n_seeds": seeds,
                           "evals": {"pre_zs_outdoor_lidar": {"none": block, "lsq": block, "n_seeds": seeds}},
                           "people": {"pre_people": people}}},
            "people_v1": {"street_people": {"models": models}}}


def write_run(tmp_path, name: str, results: dict):
    folder = tmp_path / name
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps(results))
    return folder


def test_points_follow_each_run_and_average_people_v1_over_seeds(tmp_path):
    runs = load_runs([write_run(tmp_path, "big", fake_results(3000, 0.3)),
                      write_run(tmp_path, "small", fake_results(300, 0.5))])
    assert [v for v, _, _ in runs] == [300, 3000]          # sorted by size
    rows = scaling_points(runs)
    pick = {(r["views"], r["source"], r["align"], r["metric"]): r for r in rows}
    assert pick[(300, "pre_zs_outdoor_lidar", "lsq", "abs_rel")]["mean"] == 0.5
    assert pick[(3000, "pre_zs_outdoor_lidar", "lsq", "abs_rel")]["ci95"] == pytest.approx([0.28, 0.32])
    assert pick[(3000, "pre_people", "none", "ground_error_m_median [25-50 m]")]["mean"] == pytest.approx(1.8)
    v1 = pick[(300, "pv1_pretrain:street_people", "metric", "error_3d_median")]
    assert v1["mean"] == pytest.approx(3.0) and v1["n_seeds"] == 2      # seeds 2.5 and 3.5
    assert pick[(300, "pv1_pretrain:street_people", "metric", "spearman")]["n_seeds"] == 1   # a None is left out
    text = scaling_markdown(rows, runs)
    assert "| (k) new recipe | 0.500 ± 0.010 [0.480, 0.520] | 0.300 ± 0.010 [0.280, 0.320] |" in text


def test_cli_writes_table_json_and_plot(tmp_path, capsys):
    a = write_run(tmp_path, "a", fake_results(300, 0.5))
    b = write_run(tmp_path, "b", fake_results(10000, 0.25))
    out = tmp_path / "curve"
    assert main(["experiment", "scaling", str(a), str(b), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"scaling.md", "scaling.json", "scaling.png"}
    assert json.loads((out / "scaling.json").read_text())["runs"][1]["views"] == 10000
    assert "2 runs (300, 10000 views)" in capsys.readouterr().out


@pytest.mark.parametrize("case, word", [("missing", "no results.json"), ("same", "same number of views"),
                                        ("foreign", "not from 'experiment transfer'")])
def test_bad_runs_are_one_line_errors(tmp_path, case, word):
    a = write_run(tmp_path, "a", fake_results(300, 0.5))
    other = {"missing": tmp_path / "nope",
             "same": write_run(tmp_path, "b", fake_results(300, 0.4)),
             "foreign": write_run(tmp_path, "c", {"experiment": "other"})}[case]
    with pytest.raises(UsageError, match=word):
        load_runs([a, other])


def test_one_run_is_not_a_curve(tmp_path, capsys):
    a = write_run(tmp_path, "a", fake_results(300, 0.5))
    assert main(["experiment", "scaling", str(a), "--out", str(tmp_path / "o")]) == 2
    assert "at least two runs" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
