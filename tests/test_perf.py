"""The speed measures that change behaviour: the collector run by hand, data let go early."""

from __future__ import annotations

import gc

import pytest

from springnet import perf, yamlio
from springnet.loader import document_systems


def test_cycles_are_swept_every_so_many_outcomes(monkeypatch: pytest.MonkeyPatch) -> None:
    sweeps: list[int] = []
    monkeypatch.setattr(perf, "COLLECT_EVERY", 3)
    monkeypatch.setattr(perf, "_since", 0)
    monkeypatch.setattr(gc, "collect", lambda *args: sweeps.append(1) or 0)
    for _ in range(7):
        perf.collected()
    assert len(sweeps) == 2
    perf.collected(5)  # a worker's chunk counts as its outcomes
    assert len(sweeps) == 3


def test_a_documents_parsed_data_is_let_go_once_its_systems_are_built() -> None:
    (document,) = yamlio.iter_documents("mass: 2\nsprings: [[mass, ground, 8]]\n", "f.yaml")
    assert document.data is not None
    (system,) = document_systems(document)
    assert document.data is None
    assert system.springs[0].k == 8.0
