import numpy as np
import pytest

from hexagait.reward import DEFAULT_RULES, FuzzyReward
from hexagait.reward.surface import reward_surface


def test_surface_grid_holds_the_other_inputs():
    rules = FuzzyReward.from_toml(DEFAULT_RULES)
    surface = reward_surface(rules, fixed={"lateral": 0.0}, points=11)
    assert surface.values.shape == (11, 11)
    assert surface.fixed == {"lateral": 0.0, "turn": 0.0}
    assert surface.values[0, -1] > surface.values[0, 0]  # forward pays, at zero tilt
    assert surface.values[-1, -1] < surface.values[0, -1]  # tilt costs
    with pytest.raises(ValueError, match="'speed' is not an input"):
        reward_surface(rules, x_name="speed")
    assert np.isfinite(surface.values).all()
