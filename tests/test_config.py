"""Typed configs: YAML and overrides fill nested dataclasses; unknown keys and wrong types are named."""

import pytest

from symnav.config import from_dict, load_config, to_dict
from symnav.env import AgentConfig, EnvConfig
from symnav.errors import SymnavError


def test_round_trip_of_the_defaults():
    cfg = EnvConfig()
    assert from_dict(EnvConfig, to_dict(cfg)) == cfg


def test_yaml_then_overrides(tmp_path):
    path = tmp_path / "agent.yaml"
    path.write_text("sim:\n  noise: false\nmapper:\n  map_size: 481\n")
    cfg = load_config(AgentConfig, path, ["mapper.pose_mode=oracle"])
    assert cfg.sim.noise is False and cfg.mapper.map_size == 481 and cfg.mapper.pose_mode == "oracle"


@pytest.mark.parametrize("override", ["sim.nosie=false", "mapper.map_size=big", "nonsense"])
def test_bad_keys_are_named(override):
    with pytest.raises(SymnavError) as err:
        load_config(AgentConfig, None, [override])
    assert override.split("=")[0].split(".")[-1] in str(err.value)


def test_a_float_written_without_a_dot_is_a_float():
    from symnav.config import load_config
    from symnav.rl.trainer import TrainSettings

    settings = load_config(TrainSettings, None, ["ppo.lr=5e-05", "imitation.lr=1e-3"])
    assert settings.ppo.lr == 5e-05 and settings.imitation.lr == 1e-3
    with pytest.raises(SymnavError, match="'ppo.lr' must be a number"):
        load_config(TrainSettings, None, ["ppo.lr=fast"])
