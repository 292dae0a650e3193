"""k MLPs evaluated as one batched network (``torch.bmm``) instead of k separate modules.

TD3's twin critics (and the HRA heads, which are the output units of each critic) are
``n_members`` MLPs of identical shape. :class:`EnsembleMLP` stores layer ``l`` of all members
as one weight tensor ``(n_members, in_l, out_l)`` and one bias ``(n_members, 1, out_l)``, and
runs a layer for every member in one batched matmul, so an update issues one op per layer
instead of one per layer and member (and Adam / Polyak averaging touch 2 tensors per layer
instead of ``2 n_members``). Member ``m`` computes exactly ``nn.Sequential(Linear, act, ...,
Linear)`` with ``weight = weights[l][m].T`` and ``bias = biases[l][m, 0]``:
:meth:`EnsembleMLP.from_sequentials` copies separate modules in (the same initial values as
SB3's ``create_mlp`` for the same seed) and :meth:`EnsembleMLP.member_state` gives them back.
Equivalence of Q values and gradients to the separate modules is tested in
``tests/test_training_ensemble.py``.
"""

from __future__ import annotations

import torch as th
from torch import nn

__all__ = ["EnsembleMLP"]


class EnsembleMLP(nn.Module):
    """``n_members`` MLPs ``in_dim -> hidden... -> out_dim`` (activation between layers)."""

    def __init__(self, n_members: int, dims: list[int], activation_fn: type[nn.Module] = nn.ReLU):
        super().__init__()
        if n_members < 1 or len(dims) < 2:
            raise ValueError(f"need n_members >= 1 and >= 2 dims, got {n_members}, {dims}")
        self.n_members = n_members
        self.dims = list(dims)
        self.weights = nn.ParameterList(
            nn.Parameter(th.empty(n_members, i, o))
            for i, o in zip(dims[:-1], dims[1:], strict=True)
        )
        self.biases = nn.ParameterList(nn.Parameter(th.empty(n_members, 1, o)) for o in dims[1:])
        self.activation = activation_fn()

    @classmethod
    def from_sequentials(
        cls, nets: list[nn.Sequential], activation_fn: type[nn.Module] = nn.ReLU
    ) -> EnsembleMLP:
        """An ensemble holding copies of the ``nn.Linear`` weights of ``nets`` (same shapes)."""
        linears = [[m for m in net if isinstance(m, nn.Linear)] for net in nets]
        dims = [linears[0][0].in_features] + [lin.out_features for lin in linears[0]]
        ens = cls(len(nets), dims, activation_fn)
        with th.no_grad():
            for layer, (w, b) in enumerate(zip(ens.weights, ens.biases, strict=True)):
                w.copy_(th.stack([lins[layer].weight.T for lins in linears]))
                b.copy_(th.stack([lins[layer].bias[None, :] for lins in linears]))
        return ens

    def member_state(self, member: int) -> dict[str, th.Tensor]:
        """State dict of member ``member`` as an ``nn.Sequential`` of ``create_mlp`` layers."""
        out = {}
        for layer, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            out[f"{2 * layer}.weight"] = w[member].T.detach().clone()
            out[f"{2 * layer}.bias"] = b[member, 0].detach().clone()
        return out

    def forward(self, x: th.Tensor, members: slice | None = None) -> th.Tensor:
        """(n, batch, out_dim) for input (batch, in_dim) (shared by all members) or
        (n, batch, in_dim); ``members`` selects a slice of the members (n of them)."""
        sel = slice(None) if members is None else members
        last = len(self.weights) - 1
        h = x
        for layer, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            w, b = w[sel], b[sel]
            # (batch, in) @ (n, in, out) broadcasts to one bmm over the members.
            h = th.baddbmm(b, h.expand(w.shape[0], *h.shape) if h.dim() == 2 else h, w)
            if layer < last:
                h = self.activation(h)
        return h
