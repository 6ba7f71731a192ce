"""The contract every observation space honours, as a mixin of test methods.

Subclass it in a ``Test...`` class and give the two hooks::

    class TestMySpace(ObservationSpaceContract):
        def make_space(self): return MySpace()
        def make_recording(self): return a Recording the space encodes

The class itself is not collected (its name does not start with ``Test``).
"""
from __future__ import annotations

import numpy as np
import pytest

from rehabgp.data.recording import Recording
from rehabgp.errors import ConfigError, DataError
from rehabgp.spaces.base import ObservationSpace


class ObservationSpaceContract:
    """Tests shared by every :class:`~rehabgp.spaces.base.ObservationSpace`."""

    #: tolerance of ``encode(decode(features)) == features``
    roundtrip_atol: float = 1e-9

    def make_space(self) -> ObservationSpace:  # pragma: no cover - a hook
        raise NotImplementedError

    def make_recording(self) -> Recording:  # pragma: no cover - a hook
        raise NotImplementedError

    # ------------------------------------------------------------------ structure
    def test_is_an_observation_space(self):
        space = self.make_space()
        assert isinstance(space, ObservationSpace)
        assert isinstance(space.name, str) and space.name
        assert space.name in repr(space)

    def test_dim_is_the_number_of_feature_names(self):
        space = self.make_space()
        names = space.feature_names
        assert space.dim == len(names) > 0
        assert len(set(names)) == len(names)
        assert all(isinstance(n, str) and n for n in names)

    def test_items_columns_partition_the_features(self):
        space = self.make_space()
        items = space.items
        assert items and len(set(items)) == len(items)
        cols = [c for item in items for c in space.item_columns(item)]
        assert sorted(cols) == list(range(space.dim))
        assert space.columns(items) == cols

    def test_columns_keep_the_order_asked(self):
        space = self.make_space()
        items = space.items
        picked = [items[-1], items[0]]
        assert space.columns(picked) == space.item_columns(items[-1]) + space.item_columns(items[0])
        assert space.columns([]) == []

    def test_part_columns(self):
        space = self.make_space()
        items = space.items
        parts = {"first": items[:1], "rest": items[1:]}
        cols = space.part_columns(parts)
        assert cols == {"first": space.columns(items[:1]), "rest": space.columns(items[1:])}
        for part, members in getattr(space, "joint_parts", {}).items():
            assert space.part_columns({part: members})[part] == space.columns(members)

    def test_unknown_item_is_a_config_error(self):
        space = self.make_space()
        with pytest.raises(ConfigError, match="no_such_item"):
            space.columns([space.items[0], "no_such_item"])
        with pytest.raises(ConfigError):
            space.part_columns({"part": ["no_such_item"]})

    # ------------------------------------------------------------------ encoding
    def test_encode_shape(self):
        space = self.make_space()
        recording = self.make_recording()
        features = space.encode(recording)
        assert features.shape == (recording.n_frames, space.dim)
        assert features.dtype == np.float64
        assert np.all(np.isfinite(features))

    def test_encode_does_not_modify_the_recording(self):
        space = self.make_space()
        recording = self.make_recording()
        before = recording.frames.copy()
        space.encode(recording)
        np.testing.assert_array_equal(recording.frames, before)

    def test_encode_is_deterministic(self):
        space = self.make_space()
        recording = self.make_recording()
        np.testing.assert_array_equal(space.encode(recording), space.encode(recording))

    def test_decode_gives_a_recording_that_encodes_back(self):
        space = self.make_space()
        features = space.encode(self.make_recording())
        decoded = space.decode(features, fps=25.0, metadata={"role": "robot-coach"})
        assert isinstance(decoded, Recording)
        assert decoded.n_frames == features.shape[0]
        assert decoded.fps == 25.0 and decoded.metadata["role"] == "robot-coach"
        np.testing.assert_allclose(space.encode(decoded), features, rtol=0, atol=self.roundtrip_atol)

    def test_decode_rejects_the_wrong_width(self):
        space = self.make_space()
        with pytest.raises(DataError):
            space.decode(np.zeros((4, space.dim + 1)))
        with pytest.raises(DataError):
            space.decode(np.zeros(space.dim))
