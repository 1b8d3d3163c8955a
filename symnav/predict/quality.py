"""A gain predictor's held-out quality on a dataset of states (docs/training.md, "Gain predictor"):

- ``bce``: the mean binary cross-entropy of the prediction against its target, per coarse cell that has one;
- ``iou`` (label targets only): the intersection over union of the predicted label (probability above one half)
  and the true one (more than half the coarse cell), over the cells the agent has not explored;
- ``gain_error``: at the frontier cells (coarse cells holding a frontier cell of the agent's map) that have a true
  gain, the mean absolute error of the predicted gain over the mean true gain (0 is perfect; predicting no gain
  gives 1);
- ``gain_rank``: the Spearman rank correlation of predicted and true gains over each state's frontier cells,
  averaged over the states with at least three of them: what the explorer's choice among them depends on.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from scipy import stats

from symnav.mapping.frontier import frontier_mask
from symnav.policy.predictor import GainUNet, gain_field
from symnav.policy.unseen import GAIN_RADIUS_M, coarsen
from symnav.predict.config import CAST
from symnav.predict.dataset import GainDataset
from symnav.predict.train import masked_bce


def quality(model: GainUNet, data: GainDataset, index: np.ndarray | None = None, batch: int = 32) -> dict:
    """The four figures of the module docstring over the states ``index`` of ``data`` (default: all)."""
    index = np.arange(len(data.states)) if index is None else np.asarray(index)
    cfg = model.cfg
    res = float(data.header["agent"]["mapper"]["res"])
    bce, cells, inter, union, err, true_sum, ranks = 0.0, 0.0, 0, 0, 0.0, 0.0, []
    for start in range(0, len(index), batch):
        chunk = index[start : start + batch]
        planes = data.planes(chunk)
        x = torch.from_numpy(coarsen(planes[:, :2], cfg.factor))
        y = torch.from_numpy(data.targets(chunk, cfg.target, cfg.factor, planes))
        with torch.no_grad():
            logits = model(x)
            prob = torch.sigmoid(logits)
            gain, true = gain_field(cfg, prob, GAIN_RADIUS_M, res), gain_field(cfg, y, GAIN_RADIUS_M, res)
        loss, count = masked_bce(logits, y)
        bce, cells = bce + loss.item(), cells + count.item()
        if cfg.target != CAST:
            unknown = (x[:, 1:2] < 0.5).numpy()
            p, t = (prob.numpy() > 0.5) & unknown, (y.numpy() > 0.5) & unknown
            inter, union = inter + int((p & t).sum()), union + int((p | t).sum())
        for k in range(len(planes)):
            front = frontier_mask(planes[k, 0].astype(np.float32), planes[k, 1].astype(np.float32))
            at = (coarsen(front[None].astype(np.float32), cfg.factor)[0] > 0) & np.isfinite(true[k, 0].numpy())
            g, tg = gain[k, 0].numpy()[at], true[k, 0].numpy()[at]
            err, true_sum = err + float(np.abs(g - tg).sum()), true_sum + float(tg.sum())
            if len(g) >= 3 and np.ptp(tg) > 0 and np.ptp(g) > 0:
                ranks.append(stats.spearmanr(g, tg).statistic)
    return {"states": len(index), "bce": bce / max(cells, 1.0), "iou": inter / union if union else math.nan,
            "gain_error": err / true_sum if true_sum else math.nan,
            "gain_rank": float(np.mean(ranks)) if ranks else math.nan}
