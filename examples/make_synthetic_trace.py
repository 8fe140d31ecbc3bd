"""Write data/synthetic_trace.csv: the reduced model's pilot-end tension with noise.

paper-tapes6 (pilot-chute side mass 3.4 kg, pack friction 480 N), sampled at 1 kHz from 5 ms to
1.25 s as a sensor averaging over each 1 ms interval would, plus Gaussian noise of 30 N (seed 3).

    python examples/make_synthetic_trace.py
"""

from pathlib import Path

import numpy as np
import pandas as pd

from chuteline.calibration import model_trace
from chuteline.config import load_config

cfg = load_config("paper-tapes6", ["solver.t_end_s=1.4"])
t = np.round(np.arange(0.005, 1.25, 1e-3), 6)
tension = model_trace(cfg, t, 1e-3) + np.random.default_rng(3).normal(0.0, 30.0, t.size)
out = Path(__file__).resolve().parent / "data" / "synthetic_trace.csv"
pd.DataFrame({"t_s": t, "tension_N": np.round(tension, 2)}).to_csv(out, index=False)
print(f"wrote {out} ({t.size} samples)")
