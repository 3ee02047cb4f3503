from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
HANDS = EXAMPLES / "hands"
# The spray bottle workspace: its own folder plus the shared hands (SDH, parallel gripper).
SPRAY_WORKSPACE = [EXAMPLES / "spray_bottle", HANDS]
MUG_WORKSPACE = [EXAMPLES / "mug", HANDS]
HOT_PAN_WORKSPACE = [EXAMPLES / "hot_pan", HANDS]
LISTINGS = ROOT.parent / "shared" / "spec" / "thesis-listings"
if not LISTINGS.is_dir():  # CI lays shared/ beside the clone; a developer checkout has it one up
    LISTINGS = Path("/work/shared/spec/thesis-listings")


@pytest.fixture
def listings() -> Path:
    return LISTINGS
