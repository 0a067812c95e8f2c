import matplotlib.image

from hexagait.reward import DEFAULT_RULES, FuzzyReward
from hexagait.reward.surface import reward_surface
from hexagait.viz.reward_surface import plot_reward_surface


def test_reward_surface_figure_is_drawn(tmp_path):
    surface = reward_surface(FuzzyReward.from_toml(DEFAULT_RULES), points=15)
    png = plot_reward_surface(surface, tmp_path / "surface.png")
    pixels = matplotlib.image.imread(png)
    assert pixels.shape[0] > 300 and pixels.std() > 0.05  # not blank
    svg = plot_reward_surface(surface, tmp_path / "surface.svg").read_text()
    assert "forward (m)" in svg and "tilt (deg)" in svg
