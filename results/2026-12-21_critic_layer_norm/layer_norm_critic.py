"""One-off (session 37): the critic with layer normalisation: each hidden layer's Linear is followed by a LayerNorm
before its ReLU (Ba et al. 2016; used by e.g. TD7 and CrossQ to steady off-policy value learning). Same Linear
layers and initialisation as rl_slam.agent.networks.Critic; LayerNorm starts at gain 1, bias 0."""
import torch
from torch import nn

from rl_slam.agent.networks import Critic


class LayerNormCritic(Critic):
    def __init__(self, state_dim, params, observation_scale=None, action_dim=2):
        super().__init__(state_dim, params, observation_scale, action_dim)
        self.first_norm = nn.LayerNorm(params.hidden_units)
        rest = []
        for module in self.rest:
            rest.append(module)
            if isinstance(module, nn.Linear):
                rest.append(nn.LayerNorm(module.out_features))
        self.rest = nn.Sequential(*rest)

    def forward(self, state, action):
        hidden = torch.relu(self.first_norm(self.first(state / self.input_scale)))
        return self.head(self.rest(torch.cat([hidden, action], dim=-1))).squeeze(-1)
