"""Expert iteration (training.expert): a whole small run, its resume, and its refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

import agents
from training import expert
from training.expert import ExpertConfig, read_games, targets

TINY = ["--generations", "1", "--games", "4", "--budget", "30", "--curve-games", "4", "--gate-games", "4",
        "--reference", "random", "--workers", "1", "--epochs", "5"]


def test_a_small_run_makes_a_player_a_curve_and_a_gate(tmp_path, capsys):
    out = tmp_path / "run"
    assert expert.main([*TINY, "--out", str(out)]) == 0
    games = read_games(out / "data" / "gen_000.jsonl")
    assert [g["game"] for g in games] == [0, 1, 2, 3]
    assert all(len(g["tables"]) == len(g["results"]) == len(g["searched"]) for g in games)
    fit = json.loads((out / "gen_001" / "fit.json").read_text())
    assert fit["tables"] == sum(len(g["tables"]) for g in games) and fit["trained_on"] == [0]
    player = agents.make(str(out / "gen_001"), seed=0)
    assert player.budget == 30.0
    curve = (out / "curve.csv").read_text().splitlines()
    assert curve[0] == "generation,win_rate,games" and [r.split(",")[0] for r in curve[1:]] == ["0", "1"]
    best = json.loads((out / "best.json").read_text())
    gate = best["gates"][0]
    assert gate["generation"] == 1 and gate["against"] == 0 and gate["games"] <= 4
    assert best["generation"] == (1 if gate["accepted"] else 0)
    assert list((out / "tb").iterdir())
    spent = json.loads((out / "cost.json").read_text())
    assert spent["selfplay_games"] == 4 and spent["selfplay_games_without_cpu"] == spent["fits_without_cpu"] == 0
    assert spent["selfplay_cpu_s"] > 0 and spent["curve_cpu_s"] > 0 and spent["total_cpu_h"] > 0
    # resumed: nothing is played again, the stored settings hold
    lines = (out / "data" / "gen_000.jsonl").read_text()
    assert expert.main(["--out", str(out), "--resume"]) == 0
    assert (out / "data" / "gen_000.jsonl").read_text() == lines
    assert json.loads((out / "best.json").read_text()) == best


def test_refusals_are_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "x").write_text("")
    assert expert.main([*TINY, "--out", str(out)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert expert.main(["--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no run to resume" in capsys.readouterr().err
    for bad, what in ((["--games", "6"], "multiple of 4"), (["--target-mix", "2"], "in [0, 1]"),
                      (["--rules", "snooker"], "snooker"), (["--gate-elo", "5,1"], "elo0 < elo1"),
                      (["--seeds", "0,0"], "distinct"), (["--start", "x"], "expected one of")):
        assert expert.main([*bad, "--out", str(tmp_path / "new")]) == 2
        err = capsys.readouterr().err
        assert what in err and len(err.strip().splitlines()) == 1, err


def test_resume_refuses_other_settings(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.json").write_text(json.dumps(ExpertConfig().to_dict()))
    assert expert.main(["--out", str(out), "--resume", "--budget", "100"]) == 2
    assert "other settings (budget)" in capsys.readouterr().err


def test_a_game_cut_short_is_played_again(tmp_path):
    path = tmp_path / "gen.jsonl"
    path.write_text(json.dumps({"game": 1, "tables": [], "results": []}) + "\n" + '{"game": 0, "tab')
    assert [g["game"] for g in read_games(path)] == [1]


def test_targets_mix_the_result_and_the_search():
    games = [(0, {"results": [1.0, 0.0, 1.0], "searched": [0.5, None, 1.7]})]
    assert np.allclose(targets(games, 0.5), [0.75, 0.0, 1.0])
    assert np.allclose(targets(games, 1.0), [1.0, 0.0, 1.0])
    assert np.allclose(targets([(0, {"results": [0.5]})], 0.0), [0.5])


def test_config_checks_its_fields():
    with pytest.raises(ValueError, match="window"):
        ExpertConfig(window=0)


@pytest.mark.slow
def test_self_play_on_workers_plays_the_games_of_one_process(tmp_path):
    """Its own pool of 2, a pool it is given and this process: the same seeded games."""
    two, one = ExpertConfig(games=4, budget=5, workers=2), ExpertConfig(games=4, budget=5, workers=1)
    played = []
    with expert.spawn_pool(2) as pool:
        for name, c, p in (("own", two, None), ("given", one, pool), ("here", one, None)):
            path = tmp_path / f"{name}.jsonl"
            games = expert.selfplay(path, "champion-no-position", {"budget": 5.0}, c, 0, pool=p)
            assert [g["game"] for g in games] == [0, 1, 2, 3] == [g["game"] for g in read_games(path)]
            played.append([(g["winner"], g["tables"], g["results"]) for g in games])
    assert played[0] == played[1] == played[2]
