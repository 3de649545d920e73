"""Layers that hold one network per agent, stacked along a leading "member" dimension.

``N`` small per-agent networks evaluated in a Python loop cost ``N`` times the per-op overhead; stacking their
weights as ``[M, in, out]`` tensors runs all of them with one batched matmul (``torch.baddbmm``) per layer.
"""

from __future__ import annotations

import math

import torch as th
from torch import nn
from torch.nn import functional as F


def activate(x: th.Tensor, activation: nn.Module) -> th.Tensor:
    """Apply ``activation`` to ``x``, in place for ReLU/Tanh/LeakyReLU/ELU.

    In place is safe on the fresh output of a (batched) matmul, whose backward does not need it; it saves an
    allocation and a pass over memory per layer.

    :param x: a freshly computed pre-activation (not a leaf, not needed elsewhere).
    :param activation: the activation module.
    :return: the activated tensor.
    """
    kind = type(activation)
    if kind is nn.ReLU:
        return x.relu_()
    if kind is nn.Tanh:
        return x.tanh_()
    if kind is nn.LeakyReLU:
        return F.leaky_relu_(x, activation.negative_slope)
    if kind is nn.ELU:
        return F.elu_(x, activation.alpha)
    return activation(x)


class BatchedLinear(nn.Module):
    """``M`` independent affine layers, one per member, applied with one batched matmul.

    Member ``m`` computes ``y = x @ weight[m] + extra @ extra_weight[m] + bias[m]``, i.e. the same as an
    ``nn.Linear(in_features + extra_features, out_features)`` applied to ``cat([x, extra], -1)`` whose weight
    is ``cat([weight[m], extra_weight[m]], 0).T``. The second input (``extra``) is how a critic concatenates
    the actions in the middle of the network without a copy.

    Initialisation is PyTorch's ``nn.Linear`` default: every weight and bias uniform in
    ``[-1/sqrt(fan_in), 1/sqrt(fan_in)]`` with ``fan_in = in_features + extra_features``.

    :param n_members: number of stacked layers ``M`` (agents, or agents times critic copies).
    :param in_features: size of the main input.
    :param out_features: size of the output.
    :param extra_features: size of the optional second input (0: none).
    """

    def __init__(self, n_members: int, in_features: int, out_features: int, extra_features: int = 0) -> None:
        super().__init__()
        for name, value, low in (
            ("n_members", n_members, 1),
            ("in_features", in_features, 0),
            ("out_features", out_features, 1),
            ("extra_features", extra_features, 0),
        ):
            if not isinstance(value, int) or value < low:
                raise ValueError(f"{name} must be an int >= {low}, got {value!r}")
        if in_features + extra_features == 0:
            raise ValueError("a BatchedLinear layer needs at least one input feature")
        self.n_members = n_members
        self.in_features = in_features
        self.out_features = out_features
        self.extra_features = extra_features
        self.weight = nn.Parameter(th.empty(n_members, in_features, out_features))
        self.bias = nn.Parameter(th.empty(n_members, 1, out_features))
        self.extra_weight: nn.Parameter | None = None
        if extra_features > 0:
            self.extra_weight = nn.Parameter(th.empty(n_members, extra_features, out_features))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """Draw the weights like ``nn.Linear``: uniform in ``[-1/sqrt(fan_in), 1/sqrt(fan_in)]``."""
        bound = 1.0 / math.sqrt(self.in_features + self.extra_features)
        with th.no_grad():
            self.weight.uniform_(-bound, bound)
            self.bias.uniform_(-bound, bound)
            if self.extra_weight is not None:
                self.extra_weight.uniform_(-bound, bound)

    def orthogonal_(self, gain: float) -> None:
        """Redraw every member as an orthogonal matrix times ``gain`` with zero bias (``nn.init.orthogonal_`` on the
        ``nn.Linear`` this member equals, extra input included), the initialisation of PPO implementations and of
        AgileRL's networks (gain ``sqrt(2)`` for ReLU layers)."""
        with th.no_grad():
            for member in range(self.n_members):
                linear_weight = th.empty(self.out_features, self.in_features + self.extra_features)
                nn.init.orthogonal_(linear_weight, gain)
                self.weight[member] = linear_weight[:, : self.in_features].T
                if self.extra_weight is not None:
                    self.extra_weight[member] = linear_weight[:, self.in_features :].T
            self.bias.zero_()

    def forward(self, x: th.Tensor, extra: th.Tensor | None = None, members: slice | None = None) -> th.Tensor:
        """Apply the layers: ``x @ weight + extra @ extra_weight + bias`` per member.

        :param x: ``[M, B, in_features]``, or ``[B, in_features]`` when every member gets the same input; a
            single-member layer also takes ``[G, B, in_features]`` and applies its one member to each of the
            ``G`` groups.
        :param extra: the second input, ``[M, B, extra_features]`` or ``[B, extra_features]``; required
            exactly when the layer has ``extra_features > 0``.
        :param members: a slice of the members to evaluate (default: all); the leading size of ``x`` and
            ``extra`` must then match the slice.
        :return: ``[M, B, out_features]`` (``[G, B, out_features]`` for a broadcast single member).
        """
        weight, bias = self.weight, self.bias
        if members is not None:
            weight, bias = weight[members], bias[members]
        if x.dim() == 2:
            x = x.unsqueeze(0).expand(weight.shape[0], -1, -1)
        elif members is None and weight.shape[0] == 1 < x.shape[0]:
            # one member shared by several groups of rows (a shared actor run per agent): broadcast it
            weight = weight.expand(x.shape[0], -1, -1)
        out = th.baddbmm(bias, x, weight)
        if self.extra_weight is None:
            if extra is not None:
                raise ValueError("this layer takes no second input, but one was given")
            return out
        if extra is None:
            raise ValueError(f"this layer takes a second input of {self.extra_features} features; none was given")
        extra_weight = self.extra_weight if members is None else self.extra_weight[members]
        if extra.dim() == 2:
            extra = extra.unsqueeze(0).expand(extra_weight.shape[0], -1, -1)
        elif members is None and extra_weight.shape[0] == 1 < extra.shape[0]:
            extra_weight = extra_weight.expand(extra.shape[0], -1, -1)
        return th.baddbmm(out, extra, extra_weight)

    def extra_repr(self) -> str:
        return (
            f"n_members={self.n_members}, in_features={self.in_features}, "
            f"extra_features={self.extra_features}, out_features={self.out_features}"
        )


class BatchedLayerNorm(nn.Module):
    """``M`` independent ``nn.LayerNorm(features)``, one per member: normalise the last dimension, then scale
    and shift with member ``m``'s ``weight[m]`` and ``bias[m]`` (initialised to 1 and 0, as ``nn.LayerNorm``).

    :param n_members: number of stacked layers ``M``.
    :param features: size of the normalised (last) dimension.
    :param eps: added to the variance, as ``nn.LayerNorm``.
    """

    def __init__(self, n_members: int, features: int, eps: float = 1e-5) -> None:
        super().__init__()
        self.features = features
        self.eps = eps
        self.weight = nn.Parameter(th.ones(n_members, 1, features))
        self.bias = nn.Parameter(th.zeros(n_members, 1, features))

    def forward(self, x: th.Tensor, members: slice | None = None) -> th.Tensor:
        """:param x: ``[M, B, features]`` (``M``: the members of ``members``), or ``[G, B, features]`` for a
        single-member norm applied to each of ``G`` groups. :return: the same shape."""
        weight, bias = (self.weight, self.bias) if members is None else (self.weight[members], self.bias[members])
        return th.addcmul(bias, F.layer_norm(x, (self.features,), eps=self.eps), weight)
