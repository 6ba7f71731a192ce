"""The sparse bound's N-sized products by hand (NumPy, CPU) against autograd of the same expressions, and
k-means over many rows."""
from __future__ import annotations

import torch
from gp_helpers import paired_views

import rehabgp.models.sparse as sparse_module
from rehabgp.models import SharedGPLVM
from rehabgp.models.sparse import kmeans
from rehabgp.models.sparse_products import inducing_products, uses_numpy_products


def autograd_products(Zs, Xs, L_inv, Y):
    arg = 2.0 * Zs @ Xs.T - (Zs * Zs).sum(1, keepdim=True) - (Xs * Xs).sum(1)[None, :]
    A = L_inv @ torch.exp(arg)
    AAt = A @ A.T
    return AAt, A @ Y, AAt.diagonal().sum()


def test_products_and_gradients_match_autograd():
    gen = torch.Generator().manual_seed(3)
    M, N, Q, D = 7, 53, 3, 5
    Zs = torch.randn(M, Q, generator=gen, dtype=torch.float64)
    Xs = torch.randn(N, Q, generator=gen, dtype=torch.float64)
    K = torch.randn(M, M, generator=gen, dtype=torch.float64)
    L = torch.linalg.cholesky(K @ K.T + M * torch.eye(M, dtype=torch.float64))
    Y = torch.randn(N, D, generator=gen, dtype=torch.float64)
    weights = (torch.randn(M, M, generator=gen, dtype=torch.float64), torch.randn(M, D, generator=gen,
                                                                                    dtype=torch.float64))
    grads = []
    for products in (inducing_products, None):
        z, x = Zs.clone().requires_grad_(), Xs.clone().requires_grad_()
        l_inv = torch.linalg.inv(L).requires_grad_()
        AAt, P, trace = (products(z, x, l_inv, L, Y) if products else autograd_products(z, x, l_inv, Y))
        # a loss that reads both outputs unevenly (and log|B| as the bound does), so every term of the backward counts
        loss = (weights[0] * AAt).sum() + (weights[1] * P).sum() + 0.3 * trace \
            + torch.logdet(AAt + torch.eye(M, dtype=torch.float64))
        loss.backward()
        grads.append((float(loss), z.grad, x.grad, l_inv.grad))
    (f1, *g1), (f0, *g0) = grads
    assert abs(f1 - f0) <= 1e-12 * abs(f0)
    for a, b in zip(g1, g0):
        torch.testing.assert_close(a, b, rtol=1e-9, atol=1e-10 * float(b.abs().max()))


def test_the_sparse_bound_is_the_same_by_either_path(monkeypatch):
    """A fitted sparse model's objective and gradient through the hand-written products against autograd's path."""
    views = paired_views(60)
    model = SharedGPLVM(latent_dim=2, max_iter=6, inducing=10).fit(views, back_view="human")
    params = [p for p in model.parameters() if p.requires_grad]
    assert uses_numpy_products(*params)

    def evaluate():
        for p in params:
            p.grad = None
        loss = model.objective()
        loss.backward()
        return float(loss), torch.cat([p.grad.reshape(-1) for p in params])

    f1, g1 = evaluate()
    monkeypatch.setattr(sparse_module, "uses_numpy_products", lambda *tensors: False)
    f0, g0 = evaluate()
    assert abs(f1 - f0) <= 1e-11 * abs(f0)
    torch.testing.assert_close(g1, g0, rtol=1e-7, atol=1e-8 * float(g0.abs().max()))


def test_kmeans_of_many_rows_runs_on_evenly_spaced_ones(monkeypatch):
    gen = torch.Generator().manual_seed(0)
    X = torch.randn(500, 4, generator=gen, dtype=torch.float64)
    monkeypatch.setattr(sparse_module, "KMEANS_MAX_POINTS", 100)
    rows = torch.linspace(0, 499, 100, dtype=torch.float64).round().long()
    assert torch.equal(kmeans(X, 6, seed=2), kmeans(X[rows], 6, seed=2))
    monkeypatch.setattr(sparse_module, "KMEANS_MAX_POINTS", 10_000)
    assert not torch.equal(kmeans(X, 6, seed=2), kmeans(X[rows], 6, seed=2))


def test_inside_a_workspace_the_blocks_are_reused_and_never_shared_by_two_pending_graphs():
    from rehabgp.models.fused import current_workspace, workspace

    gen = torch.Generator().manual_seed(5)
    M, N, Q, D = 6, 40, 2, 3
    L = torch.linalg.cholesky(torch.eye(M, dtype=torch.float64) * 2.0)
    Y = torch.randn(N, D, generator=gen, dtype=torch.float64)

    def evaluate(Zs, Xs):
        z, x, l_inv = Zs.clone().requires_grad_(), Xs.clone().requires_grad_(), torch.linalg.inv(L).requires_grad_()
        AAt, P, trace = inducing_products(z, x, l_inv, L, Y)
        return (AAt.sum() + P.sum() + trace), (z, x, l_inv)

    inputs = [(torch.randn(M, Q, generator=gen, dtype=torch.float64), torch.randn(N, Q, generator=gen,
                                                                                 dtype=torch.float64))
              for _ in range(3)]
    reference = []
    for Zs, Xs in inputs:  # no workspace: fresh arrays every time
        loss, leaves = evaluate(Zs, Xs)
        loss.backward()
        reference.append([float(loss)] + [t.grad.clone() for t in leaves])
    with workspace():
        first, first_leaves = evaluate(*inputs[0])
        second, second_leaves = evaluate(*inputs[1])  # the first graph still holds its blocks: fresh ones here
        second.backward()
        first.backward()
        third, third_leaves = evaluate(*inputs[2])  # both returned: the reused blocks
        third.backward()
        lent = [v for v in current_workspace().values() if hasattr(v, "lent")]
        assert len(lent) == 1 and not lent[0].lent  # one view's blocks, returned by the last backward
    for (loss, leaves), ref in zip([(first, first_leaves), (second, second_leaves), (third, third_leaves)],
                                   reference):
        assert float(loss) == ref[0]
        for t, g in zip(leaves, ref[1:]):
            assert torch.equal(t.grad, g)


def test_an_evaluation_abandoned_before_its_backward_returns_the_blocks():
    from rehabgp.models.fused import current_workspace, workspace

    gen = torch.Generator().manual_seed(3)
    M, N, Q, D = 6, 40, 2, 3
    Zs, Xs = torch.randn(M, Q, generator=gen, dtype=torch.float64), torch.randn(N, Q, generator=gen, dtype=torch.float64)
    Y = torch.randn(N, D, generator=gen, dtype=torch.float64)
    L = torch.linalg.cholesky(torch.eye(M, dtype=torch.float64) * 2.0)
    with workspace():
        outputs = inducing_products(Zs.clone().requires_grad_(), Xs, torch.linalg.inv(L).requires_grad_(), L, Y)
        lent = [v for v in current_workspace().values() if hasattr(v, "lent")]
        assert len(lent) == 1 and lent[0].lent  # lent to the graph above
        first = lent[0].arrays[0]
        del outputs  # a failed objective drops its graph without a backward
        assert not lent[0].lent
        again = inducing_products(Zs.clone().requires_grad_(), Xs, torch.linalg.inv(L).requires_grad_(), L, Y)
        assert current_workspace()[next(iter(current_workspace()))].arrays[0] is first and lent[0].lent  # reused
        again[0].sum().backward()
        assert not lent[0].lent
