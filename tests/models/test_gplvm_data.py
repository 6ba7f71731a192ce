"""The training views' checks and scales (``rehabgp.models.gplvm_data``)."""
import pytest
import torch

from rehabgp.errors import DataError
from rehabgp.models.gplvm_data import paired_views, view_scales


def test_view_scale_is_one_number_per_view_and_per_column_for_column():
    Y = torch.tensor([[0.0, 0.0], [2.0, 20.0], [4.0, 40.0]], dtype=torch.float64)
    view = view_scales(Y, "view")
    column = view_scales(Y, "column")
    assert torch.allclose(view, torch.full((2,), float(torch.sqrt((Y.std(0) ** 2).mean())), dtype=torch.float64))
    assert torch.allclose(column, Y.std(0))


def test_a_constant_column_keeps_scale_one():
    Y = torch.tensor([[5.0, 1.0], [5.0, 2.0], [5.0, 4.0]], dtype=torch.float64)
    assert float(view_scales(Y, "column")[0]) == 1.0


def test_views_are_float64_and_paired():
    out = paired_views({"a": [[1, 2], [3, 4], [5, 6]], "b": [[1], [2], [3]]}, 2, torch.device("cpu"))
    assert out["a"].dtype == torch.float64 and out["b"].shape == (3, 1)
    with pytest.raises(DataError, match="'b': 2 rows, other views have 3"):
        paired_views({"a": [[1], [2], [3]], "b": [[1], [2]]}, 2, torch.device("cpu"))
    with pytest.raises(DataError, match="at least 4 paired frames"):
        paired_views({"a": [[1], [2], [3]]}, 3, torch.device("cpu"))
