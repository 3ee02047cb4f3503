from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
LISTINGS = ROOT.parent / "shared" / "spec" / "thesis-listings"
if not LISTINGS.is_dir():  # CI lays shared/ beside the clone; a developer checkout has it one up
    LISTINGS = Path("/work/shared/spec/thesis-listings")


@pytest.fixture
def listings() -> Path:
    return LISTINGS
