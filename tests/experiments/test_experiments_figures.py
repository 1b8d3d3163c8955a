"""The report's figure captions (symnav.experiments.figures)."""

import numpy as np

from symnav.experiments.figures import heatmap_caption


def test_a_near_constant_similarity_matrix_is_captioned_as_a_solid_colour_and_why():
    rng = np.random.default_rng(0)
    sans = 0.997 + 0.003 * rng.random((24, 24))  # S-ANS: 0.997-1.000 off the diagonal
    np.fill_diagonal(sans, 1.0)
    caption = heatmap_caption(sans)
    assert caption.startswith("A solid colour because the similarity is 0.997 or more") and "rotated" in caption
    ans = 0.75 + 0.25 * rng.random((24, 24))
    assert heatmap_caption(ans).startswith("The similarity ranges from 0.75 to 1.00")
