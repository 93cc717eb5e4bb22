"""EV launch with the air-gap UMF on and off, compared (four-hub-motor EV).

    python examples/python/four_hub_ev_umf.py [DURATION_S] [OUT_DIR]   (default 1.0 s, recordings/python)

The coupled launch of models/four_hub_ev_stiff_bearing.toml (PMSM drives
with FOC, SVPWM and dead time; class B road), run twice: as described and
with `drive.umf = false`. Plots the front-left rotor eccentricity, stator
and body vertical acceleration of both runs, and prints peak and RMS of
each. The full launch is 12 s (slow: the EV steps at 25 us); the default
window is the first second.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emvib

REPO = Path(__file__).resolve().parents[2]
DURATION = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
OUT = Path(sys.argv[2]) if len(sys.argv) > 2 else REPO / "recordings" / "python"
MODEL = REPO / "models" / "four_hub_ev_stiff_bearing.toml"
CHANNELS = ["ecc_fl.ez_dyn", "stator_acc_fl.z", "body_acc.z"]

runs = {}
for label, sets in [("UMF on", {}), ("UMF off", {"drive.umf": False})]:
    m = emvib.load(MODEL, sets)
    rec = m.run(duration=DURATION, outputs=CHANNELS)
    runs[label] = rec
    print(f"{label}: {rec.steps} steps, {rec.sim_time:.3f} s simulated in {rec.wall_s:.1f} s wall")

print(f"{'channel':<18}{'unit':>7}" + "".join(f"{l + ' peak':>14}{l + ' RMS':>14}" for l in runs))
for c in CHANNELS:
    row = f"{c:<18}{runs['UMF on'][c].unit:>7}"
    for rec in runs.values():
        v = rec[c].v
        row += f"{np.max(np.abs(v)):>14.4e}{np.sqrt(np.mean(v * v)):>14.4e}"
    print(row)

OUT.mkdir(parents=True, exist_ok=True)
fig, axes = plt.subplots(len(CHANNELS), 1, figsize=(9, 8), sharex=True)
for ax, c in zip(axes, CHANNELS):
    for label, rec in runs.items():
        ax.plot(rec[c].t, rec[c].v, label=label, lw=0.8)
    ax.set_ylabel(f"{c} [{runs['UMF on'][c].unit}]")
    ax.grid(alpha=0.3)
axes[0].legend()
axes[0].set_title(f"{MODEL.stem}: launch with and without UMF")
axes[-1].set_xlabel("time [s]")
fig.tight_layout()
p = OUT / "four_hub_ev_umf.png"
fig.savefig(p, dpi=110)
print(f"wrote {p}")
