"""One game configuration: noise read in one place, the same value for the environment
and the Gymnasium adapter, written back as the command-line options that rebuild it."""

from __future__ import annotations

import argparse

import pytest

from pool_marl import GameConfig, NoiseModel, eight_ball_v0
from pool_marl.config import OPTIONS, add_game_options
from pool_marl.noise import TABLE_I, noise_spec, noise_text
from pool_marl.wrappers import SingleAgentEnv

LAYOUT = {"cue": (0.5, 0.5), "1": (0.5, 1.2), "9": (0.3, 1.5), "8": (0.7, 1.6)}


@pytest.mark.parametrize("text,value", [
    ("on", True), ("off", False), ("0", False), ("1", 1.0), ("0.5", 0.5), ('{"V0": 0.2}', {"V0": 0.2}),
    (" TRUE ", True), ("none", None),
])
def test_noise_text_reads_as_the_value_it_names(text, value):
    assert NoiseModel.from_spec(text) == NoiseModel.from_spec(value)


@pytest.mark.parametrize("spec", [True, False, 0.0, 0.5, 2.0, 1 / 3, {"V0": 0.2}, {"phi": 0.0, "b": 0.01},
                                  NoiseModel((0.1, 0.2, 0.3, 0.004, 0.005))])
def test_noise_is_written_as_what_reads_back_to_the_same_model(spec):
    model = NoiseModel.from_spec(spec)
    assert NoiseModel.from_spec(noise_spec(model)) == model
    assert NoiseModel.from_spec(noise_text(model)) == model


def test_table_i_and_its_scales_stay_short_on_disk():
    assert noise_spec(NoiseModel()) is True and noise_spec(None) is False
    assert noise_spec(NoiseModel.from_spec(0.5)) == 0.5
    assert noise_spec(NoiseModel.from_spec({"V0": 0.2})) == {**TABLE_I, "V0": 0.2}


@pytest.mark.parametrize("spec,needle", [
    (float("nan"), "noise: nan is not a scale"), (-1, "noise: -1.0 is not a scale"), ("inf", "noise: inf"),
    ({"speed": 1}, "noise: unknown fields ['speed']"), ({"V0": "x"}, "noise['V0']: expected"),
    ("loud", "noise: on, off"), ("{1: 2}", "noise: not a JSON object"), ("[1]", "noise: on, off"),
])
def test_bad_noise_is_one_line_naming_the_field(spec, needle):
    with pytest.raises(ValueError) as e:
        GameConfig(noise=spec)
    assert needle in str(e.value) and "\n" not in str(e.value)


def test_the_environment_takes_the_config_and_keywords_replace_its_fields():
    config = GameConfig(noise=False, layout=LAYOUT, max_events=300)
    env = eight_ball_v0.env(config=config, rules="standard")
    raw = env.unwrapped
    assert raw.config == GameConfig(noise=False, layout=LAYOUT, max_events=300, rules="standard")
    assert raw.noise is None and raw.max_events == 300 and raw.rules.name == "standard"
    env.reset(seed=1)
    assert set(raw.table_state.to_layout()) == set(LAYOUT)  # every game starts from the config's layout
    env.reset(seed=1, options={"layout": {"cue": (0.5, 0.5), "8": (0.7, 1.6)}})
    assert set(raw.table_state.to_layout()) == {"cue", "8"}  # a reset option wins
    with pytest.raises(TypeError, match="unknown arguments \\['nosie'\\]"):
        eight_ball_v0.raw_env(nosie=False)


def shoot_up(observation):
    return [2.0, 90.0, 0.0, 0.0, 0.0]


def test_the_adapter_takes_the_same_config():
    env = SingleAgentEnv(shoot_up, seat=0, config=GameConfig(noise=False, layout=LAYOUT, reward="shaped"))
    env.reset(seed=2)
    assert env.game.config.layout == LAYOUT and env.game.reward_mode == "shaped" and env.game.noise is None
    assert SingleAgentEnv(shoot_up, noise=0.5).game.noise == NoiseModel.from_spec(0.5)


def test_every_field_is_an_option_and_round_trips():
    parser = argparse.ArgumentParser()
    add_game_options(parser, tuple(OPTIONS))
    config = GameConfig(noise={"b": 0.01}, rules="standard", layout=LAYOUT, max_events=7, reward="shaped",
                        shaped_scale=0.25)
    assert GameConfig.from_args(parser.parse_args(config.to_args())) == config
    assert GameConfig().to_args() == []


def test_a_stored_config_reads_back_and_old_forms_still_read():
    config = GameConfig(noise=0.5, layout=LAYOUT)
    assert GameConfig.from_dict(config.to_dict()) == config
    assert GameConfig.from_dict({"noise": 0, "rules": "classroom", "layout": None}).noise == NoiseModel.from_spec(0.0)
    with pytest.raises(ValueError, match="unknown fields \\['speed'\\]"):
        GameConfig.from_dict({"speed": 1})


def test_layout_text_too_long_for_a_file_name_is_read_as_json():
    import json

    layout = {"cue": [0.5, 0.5], "8": [0.5, 1.5]}
    text = json.dumps(layout) + " " * 5000  # longer than any file name
    assert OPTIONS["layout"].from_text(text) == layout
    with pytest.raises(ValueError, match="nested too deep"):
        OPTIONS["layout"].from_text("[" * 100_000)
