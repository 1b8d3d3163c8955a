"""A training run on the stand-ins, as its own process: ``python rl_train_script.py OUT STEPS [DELAY_S [ALGO]]``
with ALGO ``ppo`` (the default) or ``imitation``.

Also runs under ``torchrun``; every rank then writes its final weights to ``OUT/../rank-<r>.safetensors``.
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from rl_standins import make_standin_envs, standin_run  # noqa: E402
from safetensors.torch import save_file  # noqa: E402

from symnav.rl.loop import run_training  # noqa: E402

if __name__ == "__main__":
    out, steps = Path(sys.argv[1]), int(sys.argv[2])
    imitation = len(sys.argv) > 4 and sys.argv[4] == "imitation"
    run = standin_run(delay_s=float(sys.argv[3]) if len(sys.argv) > 3 else 0.0, imitation=imitation)
    result = run_training(out, run, steps, lambda n: make_standin_envs(run.env, n), progress=False)
    rank = int(os.environ.get("RANK", "0"))
    save_file(dict(result.model.state_dict()), out.parent / f"rank-{rank}.safetensors")
