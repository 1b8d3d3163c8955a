"""The algorithm registry: an algorithm defined here, outside the package, joins with one call and trains through
the one loop, resuming exactly; recipes are data (stages of registered algorithms)."""

from dataclasses import dataclass, replace

import numpy as np
import pytest
import torch
from rl_standins import make_standin_envs, standin_run

from symnav.errors import SymnavError
from symnav.experiments.spec import StageSpec, TrainingSpec
from symnav.rl.algorithm import ALGORITHMS, Algorithm, make_algorithm, register_algorithm
from symnav.rl.imitation import DAgger
from symnav.rl.loop import run_training
from symnav.rl.ppo import PPO
from symnav.rl.rollout import check_episode_end, compute_gae

ROUND = 2 * 100  # envs x episode_steps of standin_run()


@dataclass(frozen=True)
class ReinforceConfig:
    lr: float = 1e-3
    adam_eps: float = 1e-8
    gamma: float = 0.9


class Reinforce(Algorithm):
    """REINFORCE on whole episodes: one collection a round, the returns from the shared GAE (lambda 1, no
    critic), one Adam step on ``-log pi(a) * return``."""

    name = "reinforce"
    config = ReinforceConfig

    def horizon(self, decisions: int) -> int:
        return decisions

    def round(self, loop, rng: np.random.Generator) -> None:
        with loop.timed("collect"):
            rollout, _ = loop.sampler.collect(loop.on_decision)
        check_episode_end(rollout.dones, ends=True, decisions=loop.run_spec.decisions_per_episode)
        with loop.timed("update"):
            zeros = torch.zeros_like(rollout.rewards)
            returns = compute_gae(rollout.rewards, zeros, rollout.dones, zeros[0], self.cfg.gamma, 1.0)[0]
            step = loop.model.act(rollout.states.flatten(0, 1).float(), None, rollout.actions.flatten())
            loss = -(step.log_prob * returns.flatten()).mean()
            loop.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            loop.optimizer.step()
        loop.count_update(loop.round_steps, {"loss": loss.item()})


@pytest.fixture(scope="module")
def registered():
    if "reinforce" not in ALGORITHMS:
        register_algorithm("reinforce", Reinforce)
    return make_algorithm("reinforce", {"lr": 5e-3})


def train(out, run, steps):
    return run_training(out, run, steps, lambda n: make_standin_envs(run.env, n), progress=False)


def test_an_algorithm_registered_from_outside_trains_and_resumes_exactly(tmp_path, registered):
    assert isinstance(registered, Reinforce) and registered.cfg.lr == 5e-3
    run = replace(standin_run(), algorithm=registered)
    first = train(tmp_path / "resumed", run, ROUND)
    assert (first.state.episode, first.state.updates) == (1, 1)
    resumed = train(tmp_path / "resumed", run, 3 * ROUND)
    straight = train(tmp_path / "straight", run, 3 * ROUND)
    assert resumed.state.updates == straight.state.updates == 3
    a, b = resumed.model.state_dict(), straight.model.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], v) for k, v in first.model.state_dict().items())  # it learnt something
    assert [row[:2] for row in resumed.state.curve] == [row[:2] for row in straight.state.curve]
    with pytest.raises(SymnavError, match="different"):  # other settings: not this run's folder
        train(tmp_path / "resumed", replace(run, algorithm=make_algorithm("reinforce", {"lr": 1e-2})), 4 * ROUND)


def test_a_recipe_is_stages_of_registered_algorithms(registered):
    training = TrainingSpec(stages=(StageSpec("imitation", 400, {"teacher": "frontier", "batch": 8}),
                                    StageSpec("reinforce", 200, {"gamma": 0.5})))
    assert training.recipe_name == "imitation-reinforce"
    dagger, reinforce = training.algorithms()
    assert isinstance(dagger, DAgger) and (dagger.teacher, dagger.cfg.batch) == ("frontier", 8)
    assert isinstance(reinforce, Reinforce) and reinforce.cfg.gamma == 0.5
    flat = TrainingSpec(recipe="imitation-ppo", imitation_steps=300, steps=100, teacher="oracle")
    assert [(s.algorithm, s.steps) for s in flat.recipe_stages] == [("imitation", 300), ("ppo", 100)]
    assert [type(a) for a in flat.algorithms()] == [DAgger, PPO]


@pytest.mark.parametrize("name, settings, words", [
    ("dagger", {}, "unknown training algorithm 'dagger'"),
    ("ppo", {"lr2": 1.0}, "ppo.lr2"),
    ("imitation", {"teacher": "fbe"}, "unknown teacher 'fbe'"),
])
def test_a_bad_stage_is_one_sentence(name, settings, words):
    with pytest.raises(SymnavError, match=words):
        make_algorithm(name, settings)


def test_a_taken_or_dashed_name_is_refused():
    with pytest.raises(SymnavError, match="taken"):
        register_algorithm("ppo", Reinforce)
    with pytest.raises(SymnavError, match="holds a '-'"):
        register_algorithm("my-algo", Reinforce)
