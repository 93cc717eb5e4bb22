"""Six-by-six modal table beside the paper's Table 5, with a mode-shape plot.

    python examples/python/six_by_six_modal.py [OUT_DIR]      (default recordings/python)

Prints the six body modes (natural frequency, damping ratio, description,
largest kinetic-energy shares) beside Table 5 of Liu et al. 2024, the
bearing-unit (rotor radial) mode, and writes six_by_six_modes.png: the
energy shares of the first twelve modes per body and the car-body DOF
entries of the six body-mode shapes.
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
TABLE5 = [
    ("body yaw", 0.94),
    ("body roll", 1.14),
    ("body bounce", 1.47),
    ("whole-vehicle pitch", 2.26),
    ("whole-vehicle yaw", 2.58),
    ("whole-vehicle roll", 4.30),
]

m = emvib.load(REPO / "models" / "six_by_six.toml")
c = m.check()
print(f"{m.name}: {len(c['bodies']) - 1} bodies, {c['dof']} DOF, {len(c['elements'])} force elements")
modes = m.modal()
body = [k for k, d in enumerate(modes.descriptions) if d.startswith("body ")][:6]
print(f"{'paper (Table 5)':<22}{'Hz':>6}   {'emvib':<44}{'Hz':>7}{'zeta':>8}")
for (name, f_paper), k in zip(TABLE5, body):
    share = dict(modes.energy_by_body[k]).get("body", 0.0)
    desc = f"{modes.descriptions[k]} ({100 * share:.0f} % body)"
    print(f"{name:<22}{f_paper:>6.2f}   {desc:<44}{modes.frequencies_hz[k]:>7.3f}{modes.damping_ratios[k]:>8.3f}")
rotor = [k for k, d in enumerate(modes.descriptions) if "rotor" in d and "vertical" in d]
if rotor:
    k = rotor[0]
    print(f"rotor radial (vertical) on the bearing unit: {modes.frequencies_hz[k]:.1f} Hz "
          f"(paper: ~240 Hz ADAMS, 267 Hz 1/6 model): {modes.descriptions[k]}")

OUT.mkdir(parents=True, exist_ok=True)
fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
n = min(12, len(modes))
shares = modes.energy_shares[:n]
top = np.argsort(shares.sum(axis=0))[::-1][:8]
bottom = np.zeros(n)
for j in top:
    a1.bar(np.arange(1, n + 1), shares[:, j], bottom=bottom, label=modes.energy_bodies[j])
    bottom += shares[:, j]
a1.set_xlabel("mode")
a1.set_ylabel("kinetic-energy share")
a1.set_title(f"{m.name}: energy shares of the first {n} modes")
a1.legend(fontsize=7)
dofs = [i for i, d in enumerate(modes.dof_names) if d.startswith("body.")]
x = np.arange(len(dofs))
for k in body:
    a2.plot(x, np.real(modes.shapes[dofs, k]), marker="o",
            label=f"{modes.frequencies_hz[k]:.2f} Hz {modes.descriptions[k]}")
a2.set_xticks(x, [modes.dof_names[i] for i in dofs], rotation=45, ha="right", fontsize=7)
a2.set_ylabel("mode shape (real part, largest entry 1)")
a2.set_title("body DOF of the six body modes")
a2.legend(fontsize=7)
fig.tight_layout()
p = OUT / "six_by_six_modes.png"
fig.savefig(p, dpi=110)
print(f"wrote {p}")
