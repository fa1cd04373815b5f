"""The paper's actor and critic (Lillicrap et al. style)."""

from __future__ import annotations

import math
from typing import Optional, Sequence

import torch
from torch import nn

from .params import DDPGParams


def _init_hidden(layer: nn.Linear) -> None:
    bound = 1.0 / math.sqrt(layer.in_features)
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.uniform_(layer.bias, -bound, bound)


def _init_output(layer: nn.Linear, bound: float) -> None:
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.uniform_(layer.bias, -bound, bound)


def _input_scale(state_dim: int, observation_scale: Optional[Sequence[float]]) -> torch.Tensor:
    scale = torch.ones(state_dim) if observation_scale is None else torch.as_tensor(observation_scale,
                                                                                   dtype=torch.float32)
    if scale.shape != (state_dim,) or not bool(torch.all(scale > 0)):
        raise ValueError(f"observation_scale must hold {state_dim} positive numbers")
    return scale


class Actor(nn.Module):
    """state -> normalised action: linear in [0, 1] (sigmoid), angular in [-1, 1] (tanh).

    The state is divided by `observation_scale` first (inputs of order 1; part of the saved weights, so an exported
    actor takes the physical observation). `scale` maps the action to actuator units (m/s, rad/s); the critic and
    the noise work on the normalised action.
    """

    def __init__(self, state_dim: int, params: DDPGParams, observation_scale: Optional[Sequence[float]] = None) -> None:
        super().__init__()
        self.register_buffer("input_scale", _input_scale(state_dim, observation_scale))
        layers = []
        width = state_dim
        for _ in range(params.hidden_layers):
            layer = nn.Linear(width, params.hidden_units)
            _init_hidden(layer)
            layers += [layer, nn.ReLU()]
            width = params.hidden_units
        self.body = nn.Sequential(*layers)
        self.head = nn.Linear(width, 2)
        _init_output(self.head, params.init_final_layer)
        self.register_buffer("scale", torch.tensor([params.max_linear_speed, params.max_angular_speed]))

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        return self.squash(self.preactivation(state))

    def preactivation(self, state: torch.Tensor) -> torch.Tensor:
        """The heads' inputs, before sigmoid and tanh."""
        return self.head(self.body(state / self.input_scale))

    @staticmethod
    def squash(raw: torch.Tensor) -> torch.Tensor:
        return torch.stack([torch.sigmoid(raw[..., 0]), torch.tanh(raw[..., 1])], dim=-1)


class Critic(nn.Module):
    """(state, normalised action) -> Q. The action joins at the second hidden layer; with
    params.critic_layer_norm each hidden Linear is followed by a LayerNorm before its ReLU."""

    def __init__(self, state_dim: int, params: DDPGParams, observation_scale: Optional[Sequence[float]] = None,
                 action_dim: int = 2) -> None:
        super().__init__()
        self.register_buffer("input_scale", _input_scale(state_dim, observation_scale))
        self.first = nn.Linear(state_dim, params.hidden_units)
        _init_hidden(self.first)
        self.first_norm = nn.LayerNorm(params.hidden_units) if params.critic_layer_norm else nn.Identity()
        rest = []
        width = params.hidden_units + action_dim
        for _ in range(params.hidden_layers - 1):
            layer = nn.Linear(width, params.hidden_units)
            _init_hidden(layer)
            rest.append(layer)
            if params.critic_layer_norm:  # appended only then, so that the paper's critic keeps its weights' names
                rest.append(nn.LayerNorm(params.hidden_units))
            rest.append(nn.ReLU())
            width = params.hidden_units
        self.rest = nn.Sequential(*rest)
        self.head = nn.Linear(width, 1)
        _init_output(self.head, params.init_final_layer)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        hidden = torch.relu(self.first_norm(self.first(state / self.input_scale)))
        return self.head(self.rest(torch.cat([hidden, action], dim=-1))).squeeze(-1)
