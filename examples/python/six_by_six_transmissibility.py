"""Six-by-six transmissibility family of Figs. 16–22 (magnitude and phase).

    python examples/python/six_by_six_transmissibility.py [OUT_DIR]   (default recordings/python)

Input: prescribed vertical acceleration of one rotor centre (other five DOF
held); outputs: vertical acceleration at the five body points of Table 8.
Transmissibility 20 lg |a_out / a_in| (eq. 16) and its phase, 0.1–100 Hz.
Figs. 16–18: right-rear, right-middle, right-front input at 85 N/mm;
19: right-front input → centroid for 55, 70, 85, 100 N/mm; 20: the same at
55 N/mm to all points; 21: with and without the suspension dampers;
22: the 4–8 Hz band at the centroid.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emvib

REPO = Path(__file__).resolve().parents[2]
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "recordings" / "python"
MODEL = REPO / "models" / "six_by_six.toml"
POINTS = ["acc_rr.z", "acc_rf.z", "acc_lr.z", "acc_lf.z", "acc_centroid.z"]
CORNERS = ["fl", "fr", "ml", "mr", "rl", "rr"]
F = np.logspace(-1, 2, 400)


def springs(k_n_per_mm):
    return {f"elements.{c}_spring.stiffness": k_n_per_mm * 1e3 for c in CORNERS}


def frf(overrides, inp, outputs, f=F):
    return emvib.load(MODEL, overrides).frf(inp, outputs, f)


def bode(path, title, curves):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for label, r, o in curves:
        a1.semilogx(r.freqs_hz, r.db[o], label=label)
        a2.semilogx(r.freqs_hz, r.phase_deg[o], label=label)
    a1.set_ylabel("transmissibility [dB]")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    a1.set_title(title)
    a1.grid(True, which="both", alpha=0.3)
    a2.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")


OUT.mkdir(parents=True, exist_ok=True)
for fig_no, inp in [(16, "rr_rotor_z"), (17, "mr_rotor_z"), (18, "fr_rotor_z")]:
    r = frf({}, inp, POINTS)
    bode(OUT / f"fig{fig_no}_{inp}.png", f"Fig. {fig_no}: {inp} → body points (85 N/mm)",
         [(o, r, o) for o in POINTS])
    for o in POINTS:
        k = int(np.argmax(r.db[o]))
        print(f"fig {fig_no} {inp} → {o:<15} peak {r.db[o][k]:7.2f} dB at {r.freqs_hz[k]:6.2f} Hz")
curves = [(f"{k} N/mm", frf(springs(k), "fr_rotor_z", ["acc_centroid.z"]), "acc_centroid.z")
          for k in (55, 70, 85, 100)]
bode(OUT / "fig19_stiffness.png", "Fig. 19: fr rotor → centroid, spring stiffness", curves)
r55 = frf(springs(55), "fr_rotor_z", POINTS)
bode(OUT / "fig20_k55.png", "Fig. 20: fr rotor → body points at 55 N/mm", [(o, r55, o) for o in POINTS])
undamped = {f"elements.{c}_damper.damping": 0.0 for c in CORNERS}
bode(OUT / "fig21_dampers.png", "Fig. 21: fr rotor → centroid with and without dampers",
     [("damped", frf({}, "fr_rotor_z", ["acc_centroid.z"]), "acc_centroid.z"),
      ("no dampers", frf(undamped, "fr_rotor_z", ["acc_centroid.z"]), "acc_centroid.z")])
band = frf({}, "fr_rotor_z", ["acc_centroid.z"], np.linspace(4.0, 8.0, 81))
bode(OUT / "fig22_band.png", "Fig. 22: fr rotor → centroid, 4–8 Hz",
     [("85 N/mm, damped", band, "acc_centroid.z")])
print(f"4–8 Hz at the centroid: {band.db['acc_centroid.z'].min():.2f} … {band.db['acc_centroid.z'].max():.2f} dB")
