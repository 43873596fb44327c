"""Shared fixtures: the public MF 6.1 sample tyre from ../shared (tests only)."""

from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
SAMPLE_TIR = SHARED / "data" / "tir" / "MagicFormula61_Parameters.tir"


@pytest.fixture(scope="session")
def sample_tir() -> Path:
    if not SAMPLE_TIR.is_file():
        pytest.skip(f"sample tyre not found at {SAMPLE_TIR}")
    return SAMPLE_TIR
