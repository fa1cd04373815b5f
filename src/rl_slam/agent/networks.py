"""The paper's actor and critic (Lillicrap et al. style)."""

from __future__ import annotations

import math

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


class Actor(nn.Module):
    """state -> normalised action: linear in [0, 1] (sigmoid), angular in [-1, 1] (tanh).

    `scale` maps it to actuator units (m/s, rad/s); the critic and the noise work on the normalised action.
    """

    def __init__(self, state_dim: int, params: DDPGParams) -> None:
        super().__init__()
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
        raw = self.head(self.body(state))
        return torch.stack([torch.sigmoid(raw[..., 0]), torch.tanh(raw[..., 1])], dim=-1)


class Critic(nn.Module):
    """(state, normalised action) -> Q. The action joins at the second hidden layer."""

    def __init__(self, state_dim: int, params: DDPGParams, action_dim: int = 2) -> None:
        super().__init__()
        self.first = nn.Linear(state_dim, params.hidden_units)
        _init_hidden(self.first)
        rest = []
        width = params.hidden_units + action_dim
        for _ in range(params.hidden_layers - 1):
            layer = nn.Linear(width, params.hidden_units)
            _init_hidden(layer)
            rest += [layer, nn.ReLU()]
            width = params.hidden_units
        self.rest = nn.Sequential(*rest)
        self.head = nn.Linear(width, 1)
        _init_output(self.head, params.init_final_layer)

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        hidden = torch.relu(self.first(state))
        return self.head(self.rest(torch.cat([hidden, action], dim=-1))).squeeze(-1)
