"""Layers that hold one network per agent, stacked along a leading "member" dimension.

``N`` small per-agent networks evaluated in a Python loop cost ``N`` times the per-op overhead; stacking their
weights as ``[M, in, out]`` tensors runs all of them with one batched matmul (``torch.baddbmm``) per layer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch as th
from torch import nn
from torch.nn import functional as F

#: Activations whose backward pass :func:`activation_backward` knows (the explicit-gradient update needs it).
EXPLICIT_ACTIVATIONS: tuple[type[nn.Module], ...] = (nn.ReLU, nn.Tanh)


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
    the actions in the middle of the network without a copy, and lets a gradient with respect to the actions
    skip the (large) hidden-state part.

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

    def _params(self, members: slice | None, detach: bool) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        weight, bias, extra_weight = self.weight, self.bias, self.extra_weight
        if members is not None:
            weight, bias = weight[members], bias[members]
            extra_weight = None if extra_weight is None else extra_weight[members]
        if detach:
            weight, bias = weight.detach(), bias.detach()
            extra_weight = None if extra_weight is None else extra_weight.detach()
        return weight, bias, extra_weight

    def forward_main(self, x: th.Tensor, members: slice | None = None, detach: bool = False) -> th.Tensor:
        """``x @ weight + bias`` without the second input's term.

        :param x: ``[M, B, in_features]``, or ``[B, in_features]`` when every member gets the same input.
        :param members: a slice of the members to evaluate (default: all); a 3-D ``x`` must match it.
        :param detach: use the parameters detached from autograd (no gradient flows into them).
        :return: ``[M, B, out_features]``.
        """
        weight, bias, _ = self._params(members, detach)
        if x.dim() == 2:
            x = x.unsqueeze(0).expand(weight.shape[0], -1, -1)
        return th.baddbmm(bias, x, weight)

    def add_extra(
        self, out: th.Tensor, extra: th.Tensor, members: slice | None = None, detach: bool = False
    ) -> th.Tensor:
        """``out + extra @ extra_weight`` (a new tensor; ``out`` is left unchanged).

        :param out: ``[M, B, out_features]``, e.g. from :meth:`forward_main`.
        :param extra: ``[M, B, extra_features]``, or ``[B, extra_features]`` shared by all members.
        :param members: a slice of the members (default: all).
        :param detach: use the parameters detached from autograd.
        :return: ``[M, B, out_features]``.
        """
        _, _, extra_weight = self._params(members, detach)
        if extra_weight is None:
            raise ValueError("this layer takes no second input, but one was given")
        if extra.dim() == 2:
            extra = extra.unsqueeze(0).expand(extra_weight.shape[0], -1, -1)
        return th.baddbmm(out, extra, extra_weight)

    def forward(
        self,
        x: th.Tensor,
        extra: th.Tensor | None = None,
        members: slice | None = None,
        detach: bool = False,
    ) -> th.Tensor:
        """Apply the layers.

        :param x: ``[M, B, in_features]``, or ``[B, in_features]`` when every member gets the same input.
        :param extra: the second input, ``[M, B, extra_features]`` or ``[B, extra_features]``; required
            exactly when the layer has ``extra_features > 0``.
        :param members: a slice of the members to evaluate (default: all); the leading size of ``x`` and
            ``extra`` must then match the slice.
        :param detach: use the parameters detached from autograd (no gradient flows into them).
        :return: ``[M, B, out_features]``.
        """
        out = self.forward_main(x, members, detach)
        if self.extra_weight is None:
            if extra is not None:
                raise ValueError("this layer takes no second input, but one was given")
            return out
        if extra is None:
            raise ValueError(f"this layer takes a second input of {self.extra_features} features; none was given")
        return self.add_extra(out, extra, members, detach)

    def member_forward(self, member: int, x: th.Tensor, extra: th.Tensor | None = None) -> th.Tensor:
        """Apply member ``member`` alone to ``x`` of shape ``[B, in_features]`` (``extra``: ``[B, extra]``)."""
        out = th.addmm(self.bias[member], x, self.weight[member])
        if self.extra_weight is not None:
            if extra is None:
                raise ValueError(f"this layer takes a second input of {self.extra_features} features; none was given")
            out = th.addmm(out, extra, self.extra_weight[member])
        return out

    def extra_repr(self) -> str:
        return (
            f"n_members={self.n_members}, in_features={self.in_features}, "
            f"extra_features={self.extra_features}, out_features={self.out_features}"
        )


def activation_backward(grad_output: th.Tensor, output: th.Tensor, activation: nn.Module) -> th.Tensor:
    """Gradient with respect to an activation's input, from its *output* (all ReLU and tanh need).

    :param grad_output: gradient with respect to the activation's output.
    :param output: the activation's output (ReLU: ``> 0`` where the input was; tanh: ``tanh(input)``).
    :param activation: an ``nn.ReLU`` or ``nn.Tanh`` (see ``EXPLICIT_ACTIVATIONS``).
    :return: the gradient with respect to the activation's input (a new tensor).
    """
    kind = type(activation)
    if kind is nn.ReLU:
        # one fused kernel: grad where output > 0, else 0 (what autograd's ReluBackward runs)
        return th.ops.aten.threshold_backward(grad_output, output, 0)
    if kind is nn.Tanh:
        return th.ops.aten.tanh_backward(grad_output, output)
    raise ValueError(f"no explicit backward for activation {activation!r}; supported: {EXPLICIT_ACTIVATIONS}")


def weight_gradient(inputs: th.Tensor, grad_output: th.Tensor) -> th.Tensor:
    """Gradient of a ``BatchedLinear`` weight: ``inputs[m].T @ grad_output[m]`` for every member ``m``.

    :param inputs: the layer's input, ``[M, B, in]``, or ``[B, in]`` when every member got the same input.
    :param grad_output: gradient with respect to the layer's output, ``[M, B, out]``.
    :return: ``[M, in, out]``.
    """
    if inputs.dim() == 2:
        return th.matmul(inputs.T, grad_output)
    return th.bmm(inputs.transpose(1, 2), grad_output)


def input_gradient(weight: th.Tensor, grad_output: th.Tensor) -> th.Tensor:
    """Gradient with respect to a ``BatchedLinear`` input: ``grad_output[m] @ weight[m].T``.

    :param weight: ``[M, in, out]`` (the layer's ``weight``, or ``extra_weight`` for the second input).
    :param grad_output: ``[M, B, out]``.
    :return: ``[M, B, in]``.
    """
    if weight.shape[2] == 1:
        # one output unit: an outer product, cheaper as a broadcast multiply than as a matmul
        return grad_output * weight.transpose(1, 2)
    return th.bmm(grad_output, weight.transpose(1, 2))


def stack_gradients(
    layers: Sequence[BatchedLinear],
    inputs: Sequence[th.Tensor],
    grad_output: th.Tensor,
    activation: nn.Module,
    extra_input: th.Tensor | None = None,
) -> list[th.Tensor]:
    """Gradients of every parameter of a stack of ``BatchedLinear`` layers with ``activation`` between them, by
    the chain rule written out (what autograd computes, without its graph).

    :param layers: the layers, first to last.
    :param inputs: each layer's input from the forward pass (layer ``k > 0``: layer ``k - 1``'s activation output,
        all its backward needs).
    :param grad_output: gradient with respect to the last layer's output (before any output squashing).
    :param activation: the activation between the layers (see ``EXPLICIT_ACTIVATIONS``).
    :param extra_input: the second input of the layer that has one (a critic's action), if any.
    :return: one gradient per parameter, in the order of the layers' ``parameters()``.
    """
    grad = grad_output
    per_layer: list[list[th.Tensor]] = []
    for k in range(len(layers) - 1, -1, -1):
        layer, x = layers[k], inputs[k]
        grads = [weight_gradient(x, grad), grad.sum(dim=1, keepdim=True)]
        if layer.extra_weight is not None:
            if extra_input is None:
                raise ValueError(f"layer {k} takes a second input; stack_gradients needs it as extra_input")
            grads.append(weight_gradient(extra_input, grad))
        per_layer.append(grads)
        if k > 0:
            grad = activation_backward(input_gradient(layer.weight, grad), x, activation)
    return [g for grads in reversed(per_layer) for g in grads]
