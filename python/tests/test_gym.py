"""attitude.gym: every registered environment passes Gymnasium's own checker, its
spaces come from the model's declared ranges and the actuator limits, a seed gives
the same episode, and a PD law completes each task (the rewards and terminations
mean what they say)."""

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import attitude
import attitude.gym as agym

IDS = [id_ for id_, _, _ in agym.ENVIRONMENTS]


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasiums_checker_passes(env_id):
    env = gymnasium.make(env_id)
    with warnings.catch_warnings():
        # The spaces are the models' declared ranges, unbounded where the model
        # declares none; the checker's advice to normalise them is advice.
        warnings.filterwarnings("ignore", message=".*Box (observation|action) space.*")
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_spaces_are_the_declared_ranges_within_the_actuator_limits(env_id):
    env = gymnasium.make(env_id).unwrapped
    model = attitude.model(env.model)
    for k, name in enumerate(env.actuated):
        v = model[name]
        assert env.action_space.low[k] == np.float32(max(v.min, -env.action_limits[k]))
        assert env.action_space.high[k] == np.float32(min(v.max, env.action_limits[k]))
    for k, name in enumerate(env.observed):
        v = model[name]
        assert (env.observation_space.low[k], env.observation_space.high[k]) == (np.float32(v.min), np.float32(v.max))


@pytest.mark.parametrize("env_id", IDS)
def test_a_seed_gives_the_same_episode_and_seeds_disperse(env_id):
    env = gymnasium.make(env_id)
    first, _ = env.reset(seed=7)
    actions = [env.action_space.sample() for _ in range(20)]
    trace = [env.step(a)[:2] for a in actions]
    again, _ = env.reset(seed=7)
    assert np.array_equal(first, again)
    for a, (obs, reward) in zip(actions, trace):
        o, r = env.step(a)[:2]
        assert np.array_equal(o, obs) and r == reward
    other, _ = env.reset(seed=8)
    assert not np.array_equal(other, first)


def pd_action(env, obs):
    """A PD law on the observation, within the action space."""
    if isinstance(env, agym.AircraftPitchHold):
        u, alpha, theta, q, command = obs
        action = np.array([0.5 * (theta - command) + 0.2 * q])
    else:
        quaternion, rate = obs[:4], obs[4:7]
        sign = 1.0 if quaternion[3] >= 0 else -1.0
        torque = -(2 * 0.3**2 * sign * quaternion[:3] + 2 * 0.9 * 0.3 * rate) * np.array(env.inertia)
        # A wheel's motor torque acts on the body as its reaction.
        action = -torque if isinstance(env, agym.ReactionWheelSlew) else torque
    return np.clip(action, env.action_space.low, env.action_space.high).astype(np.float32)


@pytest.mark.parametrize("env_id", IDS)
def test_a_pd_law_completes_the_task(env_id):
    env = gymnasium.make(env_id)
    inner = env.unwrapped
    if not isinstance(inner, agym.AircraftPitchHold):
        inner.inertia = [inner.plant[n] for n in ("J_xx", "J_yy", "J_zz")]
    obs, info = env.reset(seed=1)
    total, rewards = 0.0, []
    for _ in range(inner.max_steps):
        obs, reward, terminated, truncated, info = env.step(pd_action(inner, obs))
        rewards.append(reward)
        if terminated or truncated:
            break
    assert all(r <= 0 for r in rewards)
    if isinstance(inner, agym.AircraftPitchHold):
        assert truncated and abs(info["pitch_error"]) < math.radians(0.5), info
    else:
        assert terminated and not truncated, info
        assert info["attitude_error"] < inner.done_angle and info["rate"] < inner.done_rate
    idle, _ = env.reset(seed=1)
    idle_return = sum(env.step(np.zeros(env.action_space.shape, np.float32))[1] for _ in range(len(rewards)))
    assert sum(rewards) > idle_return, "the law should earn more than doing nothing"


@pytest.mark.parametrize("env_id", IDS)
def test_an_action_of_the_wrong_shape_is_refused_with_the_inputs_named(env_id):
    env = gymnasium.make(env_id).unwrapped
    env.reset(seed=1)
    before = env.plant.save()
    n = env.action_space.shape[0]
    for action in (np.zeros(n + 1), np.zeros((n, 1)), 0.0 if n > 1 else np.zeros(2)):
        with pytest.raises(ValueError, match="one value per actuated input"):
            env.step(action)
    assert env.plant.save() == before
