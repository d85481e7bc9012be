"""The references' places, moved into a temporary directory per label."""
from __future__ import annotations

import pytest

from cases.validation import reference_data, reference_replays


@pytest.fixture
def places(tmp_path, monkeypatch):
    """use(label): the references run in tmp/label/results, their committed
    data in tmp/label/data, their replays in tmp/label/replays."""
    def use(label):
        monkeypatch.setattr(reference_data, "ROOT", tmp_path / label / "results")
        monkeypatch.setattr(reference_replays, "ROOT", tmp_path / label / "replays")
        monkeypatch.setattr(reference_data, "DATA", tmp_path / label / "data")
        return tmp_path / label
    return use
