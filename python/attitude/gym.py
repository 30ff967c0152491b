"""Gymnasium environments over the catalog (the ``attitude[gym]`` extra).

Importing this module registers three environments with Gymnasium::

    import gymnasium, attitude.gym
    env = gymnasium.make("attitude/RigidSpacecraftSlew-v0")

- ``attitude/RigidSpacecraftSlew-v0`` (:class:`RigidSpacecraftSlew`): a rest-to-rest
  slew of RigidSpacecraft (Ex. 13.2's inertia) by body torques ``M_x, M_y, M_z``.
- ``attitude/ReactionWheelSlew-v0`` (:class:`ReactionWheelSlew`): a rest-to-rest
  slew of a small ReactionWheelSpacecraft by its three wheels' motor torques
  ``u_1, u_2, u_3``.
- ``attitude/AircraftPitchHold-v0`` (:class:`AircraftPitchHold`): holding a
  commanded pitch attitude of AircraftLongitudinal (Ex. 13.7's fighter) with the
  elevator ``delta_e``.

Each observes named variables of the plant (and the command, where there is one) and
acts on named inputs. The spaces come from the variables' declared ranges (the
model's ``min``/``max``); where an input's range is unbounded, the environment's
actuator limit bounds it. Observations and actions are float32. Every step holds the
action over ``dt`` seconds in an :class:`attitude.Plant`; ``reset(seed=...)``
disperses the initial state from ``self.np_random``, so a seed gives the same episode.

Rewards (per step, ``dt`` times a rate, so an episode's return does not depend on
``dt``; :meth:`AttitudeEnv.reward` of each class says it in full):

- the slews: ``-dt (phi^2 + w_rate |omega|^2 + w_effort sum (a_i / a_max_i)^2)``, with
  ``phi`` the principal angle of the attitude error [rad] (2 atan2(|q_vec|, |q4|)),
  ``omega`` the body rate [rad/s] and ``a`` the action; an episode terminates when the
  slew is done (``phi`` below ``done_angle`` and ``|omega|`` below ``done_rate``).
- the pitch hold: ``-dt ((Theta - Theta_c)^2 / s_theta^2 + w_rate Q^2 / s_theta^2 + w_effort
  (delta_e / delta_max)^2)``; an episode terminates when the angle of attack leaves
  the small-disturbance range (``|alpha| > alpha_limit``).

Episodes are truncated after ``max_steps`` steps (also by Gymnasium's TimeLimit, set
at registration). A step the integrator cannot take terminates the episode, with the
core's sentence in ``info["error"]`` and a reward of ``-1000 dt``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import IntegrationError, Plant

__all__ = ["AttitudeEnv", "RigidSpacecraftSlew", "ReactionWheelSlew", "AircraftPitchHold", "ENVIRONMENTS"]


def random_rotation(rng: np.random.Generator, angle_range: Tuple[float, float]) -> np.ndarray:
    """A quaternion (q1, q2, q3, q4) of a rotation about a uniformly random axis by an
    angle uniform in ``angle_range`` [rad]."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(*angle_range)
    return np.concatenate([axis * math.sin(angle / 2), [math.cos(angle / 2)]])


def principal_angle(q: np.ndarray) -> float:
    """The principal angle [rad] of the rotation a quaternion stands for, in [0, pi]."""
    return 2.0 * math.atan2(float(np.linalg.norm(q[:3])), abs(float(q[3])))


def declared_box(plant: Plant, names: Sequence[str], limits: Optional[Sequence[float]] = None) -> spaces.Box:
    """A float32 Box over the plant's variables ``names``: each variable's declared
    range, clipped to ``[-limit, limit]`` where ``limits`` gives one."""
    model = plant.description
    low = np.array([model[n].min for n in names], dtype=np.float64)
    high = np.array([model[n].max for n in names], dtype=np.float64)
    if limits is not None:
        bound = np.asarray(limits, dtype=np.float64)
        low, high = np.maximum(low, -bound), np.minimum(high, bound)
    return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


class AttitudeEnv(gymnasium.Env):
    """An environment over one catalog plant: what it observes and acts on by name,
    how it disperses a reset, and its reward. Subclasses give ``model``,
    ``observed``, ``actuated``, ``action_limits`` and the methods
    :meth:`disperse`, :meth:`reward` and :meth:`done`."""

    metadata: Dict[str, Any] = {"render_modes": []}

    #: The catalog model.
    model: str = ""
    #: The plant variables observed, in the observation's order.
    observed: Sequence[str] = ()
    #: The plant inputs the action sets, in the action's order.
    actuated: Sequence[str] = ()
    #: The actuator limit of each action where the input's declared range is unbounded.
    action_limits: Sequence[float] = ()

    def __init__(
        self, dt: float = 0.1, max_steps: int = 600, parameters: Optional[Dict[str, float]] = None
    ) -> None:
        super().__init__()
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be a positive number of seconds, not {dt}")
        #: The control step [s]: each action is held this long.
        self.dt = float(dt)
        #: Steps after which an episode is truncated.
        self.max_steps = int(max_steps)
        #: The plant's parameters over the model's defaults.
        self.parameters = dict(self.default_parameters(), **(parameters or {}))
        self.plant = Plant(self.model, **self.parameters)
        self._created = self.plant.save()
        self._steps = 0
        self._inputs = np.zeros(len(self.plant.input_names))
        self._input_index = [self.plant.input_names.index(n) for n in self.actuated]
        self.action_space = declared_box(self.plant, self.actuated, self.action_limits)
        self.observation_space = self.observation_box()

    def default_parameters(self) -> Dict[str, float]:
        """The parameters this environment sets over the model's defaults."""
        return {}

    def observation_box(self) -> spaces.Box:
        """The observation space: the observed variables' declared ranges."""
        return declared_box(self.plant, self.observed)

    def observation(self) -> np.ndarray:
        """The observed variables now, float32."""
        return np.array([self.plant[n] for n in self.observed], dtype=np.float32)

    def disperse(self, rng: np.random.Generator) -> Dict[str, float]:
        """The initial states (and commands) of an episode, drawn from ``rng``."""
        raise NotImplementedError

    def reward(self, action: np.ndarray) -> float:
        """The reward of the step just taken with ``action``."""
        raise NotImplementedError

    def done(self) -> bool:
        """The episode has ended by itself (the task done, or the plant left the
        range the task is posed in)."""
        raise NotImplementedError

    def info(self) -> Dict[str, Any]:
        """What ``reset`` and ``step`` report beside the observation."""
        return {"time": self.plant.time}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode from a dispersed initial state (``seed`` seeds the
        dispersion; ``options`` may hold ``{"state": {name: value}}`` to start from
        given values instead)."""
        super().reset(seed=seed)
        self.plant.restore(self._created)
        start = dict(options.get("state", {})) if options else {}
        values = start or self.disperse(self.np_random)
        self.plant.set(**values)
        self._inputs[:] = self.plant.inputs
        self._steps = 0
        return self.observation(), self.info()

    def step(self, action: np.ndarray) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Holds ``action`` (clipped to the action space) over ``dt`` and advances."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"the action has shape {a.shape}, but this environment takes {self.action_space.shape}: "
                f"one value per actuated input ({', '.join(self.actuated)})"
            )
        a = np.clip(a, self.action_space.low, self.action_space.high)
        self._inputs[self._input_index] = a
        self._steps += 1
        try:
            self.plant.step(self._inputs, self.dt)
        except IntegrationError as e:
            info = self.info()
            info["error"] = str(e)
            return self.observation(), -self.dt * 1e3, True, False, info
        truncated = self._steps >= self.max_steps
        return self.observation(), float(self.reward(a)), bool(self.done()), truncated, self.info()


class _Slew(AttitudeEnv):
    """A rest-to-rest slew to the reference attitude (q = (0, 0, 0, 1)) from a
    dispersed attitude and nearly rest, by the actuated inputs."""

    #: The range of the initial attitude error's angle [rad].
    initial_angle: Tuple[float, float] = (math.radians(10.0), math.radians(90.0))
    #: The standard deviation of each initial body rate [rad/s].
    initial_rate: float = 1e-3
    #: The reward's weight of |omega|^2 [s^2].
    w_rate: float = 10.0
    #: The reward's weight of the normalised effort.
    w_effort: float = 0.01
    #: The slew is done below this attitude error [rad] ...
    done_angle: float = math.radians(0.5)
    #: ... and this body rate [rad/s].
    done_rate: float = 1e-3

    def disperse(self, rng: np.random.Generator) -> Dict[str, float]:
        q = random_rotation(rng, self.initial_angle)
        w = rng.normal(scale=self.initial_rate, size=3)
        values = {f"q{i + 1}": float(q[i]) for i in range(4)}
        values.update(omega_x=float(w[0]), omega_y=float(w[1]), omega_z=float(w[2]))
        return values

    def _errors(self) -> Tuple[float, float]:
        s = self.plant.state
        return principal_angle(s[3:7]), float(np.linalg.norm(s[0:3]))

    def reward(self, action: np.ndarray) -> float:
        """``-dt (phi^2 + w_rate |omega|^2 + w_effort sum (a_i / a_max_i)^2)``."""
        phi, rate = self._errors()
        effort = float(np.sum((action / self.action_space.high) ** 2))
        return -self.dt * (phi**2 + self.w_rate * rate**2 + self.w_effort * effort)

    def done(self) -> bool:
        """The slew is done: the attitude error and the rate are below their bounds."""
        phi, rate = self._errors()
        return phi < self.done_angle and rate < self.done_rate

    def info(self) -> Dict[str, Any]:
        phi, rate = self._errors()
        return {"time": self.plant.time, "attitude_error": phi, "rate": rate}


class RigidSpacecraftSlew(_Slew):
    """Rest-to-rest slew of RigidSpacecraft (Ex. 13.2's inertia, diag(4000, 7500,
    8500) kg m^2) by body torques of at most ``max_torque`` N m each; observes the
    quaternion and the body rates."""

    model = "RigidSpacecraft"
    observed = ("q1", "q2", "q3", "q4", "omega_x", "omega_y", "omega_z")
    actuated = ("M_x", "M_y", "M_z")

    def __init__(self, max_torque: float = 200.0, **kwargs: Any) -> None:
        self.action_limits = (max_torque,) * 3
        super().__init__(**kwargs)


class ReactionWheelSlew(_Slew):
    """Rest-to-rest slew of a small ReactionWheelSpacecraft (diag(30, 35, 40) kg m^2,
    three wheels on the body axes starting at rest) by wheel motor torques of at most
    ``max_torque`` N m; observes the quaternion, the body rates and the wheel speeds
    relative to the body."""

    model = "ReactionWheelSpacecraft"
    observed = ("q1", "q2", "q3", "q4", "omega_x", "omega_y", "omega_z", "Omega_1", "Omega_2", "Omega_3")
    actuated = ("u_1", "u_2", "u_3")

    def __init__(self, max_torque: float = 0.5, **kwargs: Any) -> None:
        self.action_limits = (max_torque,) * 3
        super().__init__(**kwargs)

    def default_parameters(self) -> Dict[str, float]:
        return {"n_wheels": 3, "J_xx": 30.0, "J_yy": 35.0, "J_zz": 40.0}

    def disperse(self, rng: np.random.Generator) -> Dict[str, float]:
        values = super().disperse(rng)
        values.update(Omega_1=0.0, Omega_2=0.0, Omega_3=0.0)
        return values


class AircraftPitchHold(AttitudeEnv):
    """Holding a commanded pitch attitude of AircraftLongitudinal (Ex. 13.7's
    delta-wing fighter at Mach 0.94, 2000 m) with the elevator, at most
    ``max_elevator`` rad. The chapter's examples give no elevator derivatives, so the
    environment sets ``Cm_de`` and ``Cz_de``. Observes the speed change, the angle
    of attack, the pitch disturbance, the pitch rate and the pitch command; the
    command and the initial angle of attack and pitch rate are dispersed."""

    model = "AircraftLongitudinal"
    observed = ("u", "alpha", "Theta", "Q")
    actuated = ("delta_e",)

    #: The range of the pitch command Theta_c [rad].
    command_range: Tuple[float, float] = (-math.radians(5.0), math.radians(5.0))
    #: The half-width of the initial angle-of-attack dispersion [rad].
    initial_alpha: float = 0.02
    #: The standard deviation of the initial pitch rate [rad/s].
    initial_rate: float = 0.01
    #: The reward's scale of the pitch error [rad].
    s_theta: float = math.radians(1.0)
    #: The reward's weight of Q^2 [s^2].
    w_rate: float = 0.1
    #: The reward's weight of the normalised effort.
    w_effort: float = 0.01
    #: The episode terminates beyond this angle of attack [rad].
    alpha_limit: float = 0.3

    def __init__(self, max_elevator: float = math.radians(10.0), dt: float = 0.05, max_steps: int = 400, **kwargs: Any) -> None:
        self.action_limits = (max_elevator,)
        self.command = 0.0
        super().__init__(dt=dt, max_steps=max_steps, **kwargs)

    def default_parameters(self) -> Dict[str, float]:
        return {"Cm_de": -0.8, "Cz_de": -0.4}

    def observation_box(self) -> spaces.Box:
        plant = declared_box(self.plant, self.observed)
        low = np.append(plant.low, -np.float32(math.pi))
        high = np.append(plant.high, np.float32(math.pi))
        return spaces.Box(low, high, dtype=np.float32)

    def observation(self) -> np.ndarray:
        plant = [self.plant[n] for n in self.observed]
        return np.array(plant + [self.command], dtype=np.float32)

    def disperse(self, rng: np.random.Generator) -> Dict[str, float]:
        self.command = float(rng.uniform(*self.command_range))
        alpha = self.plant.description["alpha"].default
        return {
            "alpha": float(alpha + rng.uniform(-self.initial_alpha, self.initial_alpha)),
            "Q": float(rng.normal(scale=self.initial_rate)),
        }

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """As :meth:`AttitudeEnv.reset`; ``options`` may also hold ``{"command": Theta_c}``."""
        observation, info = super().reset(seed=seed, options=options)
        if options and "command" in options:
            self.command = float(options["command"])
            observation = self.observation()
        return observation, info

    def reward(self, action: np.ndarray) -> float:
        """``-dt ((Theta - Theta_c)^2 / s_theta^2 + w_rate Q^2 / s_theta^2 + w_effort
        (delta_e / delta_max)^2)``."""
        error = self.plant["Theta"] - self.command
        effort = float(np.sum((action / self.action_space.high) ** 2))
        q = self.plant["Q"]
        return -self.dt * (error**2 + self.w_rate * q**2 + self.w_effort * self.s_theta**2 * effort) / self.s_theta**2

    def done(self) -> bool:
        """The angle of attack has left the small-disturbance range."""
        return abs(self.plant["alpha"]) > self.alpha_limit

    def info(self) -> Dict[str, Any]:
        return {"time": self.plant.time, "command": self.command, "pitch_error": self.plant["Theta"] - self.command}


#: Every environment: (id, class, its episode length in steps).
ENVIRONMENTS: List[Tuple[str, type, int]] = [
    ("attitude/RigidSpacecraftSlew-v0", RigidSpacecraftSlew, 600),
    ("attitude/ReactionWheelSlew-v0", ReactionWheelSlew, 600),
    ("attitude/AircraftPitchHold-v0", AircraftPitchHold, 400),
]

for _id, _cls, _steps in ENVIRONMENTS:
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point=f"{__name__}:{_cls.__name__}", max_episode_steps=_steps)
