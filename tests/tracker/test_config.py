"""TrackerConfig validates itself: every number finite and in range, one ConfigError naming
the field (the CLI names the option)."""

import math

import pytest

from snhc.content.errors import ConfigError
from snhc.tracker.pipeline import TrackerConfig


@pytest.mark.parametrize("field, value", [
    ("alpha", math.nan), ("alpha", math.inf), ("alpha", 0.0), ("alpha", -1.0),
    ("sigma_floor", math.nan), ("sigma_floor", -0.5), ("min_area", 0.0), ("min_area", 1.5),
    ("turn_full", math.inf), ("min_cutoff", 0.0), ("beta", math.nan), ("adapt", 1.0),
    ("adapt", -0.1), ("reference_frames", 0), ("reference_frames", 10**6),
    ("calibration_frames", 0), ("reference_frames", 1.5), ("size", (0, 0)),
    ("size", (4096, 4096)), ("size", (160.0, 120)),
])
def test_a_bad_setting_is_a_config_error_naming_its_field(field, value):
    with pytest.raises(ConfigError, match=f"^{field}: ") as caught:
        TrackerConfig(**{field: value})
    assert caught.value.field == field


def test_the_defaults_and_a_changed_field_validate():
    config = TrackerConfig()
    config.validate()
    config.alpha = math.nan
    with pytest.raises(ConfigError, match="alpha"):
        config.validate()
