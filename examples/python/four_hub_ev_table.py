#!/usr/bin/env python3
"""Four-hub EV: levels and order lines of a run's CSV output (numpy only).

Usage: four_hub_ev_table.py RUN.csv [--skip S] [--orders]

RUN.csv is written by `emvib run MODEL --csv RUN.csv` (the step-rate file);
the 1 kHz channels are read from RUN.1000hz.csv beside it. Prints, after
`--skip` seconds of settling (default 0.5 s):
- eccentricity e (ez_dyn, from the static equilibrium) per corner: mean
  (static part) and RMS about the mean (dynamic part), peak |e|;
- RMS of the stator, rotor and body vertical accelerations and of the
  suspension travel;
- with --orders: amplitudes (Hann window, one segment) of the lines h f_c and
  f_s + k f_c in the body and rear-left stator accelerations, f_c and f_s
  from the motor_rl channels (window means).
"""
import sys

import numpy as np


def read(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    names = lines[0].strip().split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def amp_spectrum(x, rate):
    x = x - x.mean()
    w = np.hanning(len(x))
    a = np.abs(np.fft.rfft(x * w)) * 2.0 / w.sum()
    return rate / len(x), a


def line(spec, f):
    df, a = spec
    k = int(round(f / df))
    lo, hi = max(k - 1, 0), min(k + 1, len(a) - 1)
    return a[lo : hi + 1].max() if lo <= hi else 0.0


def main():
    args = sys.argv[1:]
    skip = 0.5
    orders = "--orders" in args
    if "--skip" in args:
        skip = float(args[args.index("--skip") + 1])
    path = args[0]
    fast = read(path)
    slow = read(path.replace(".csv", ".1000hz.csv"))
    tf, ts = fast["time_s"], slow["time_s"]
    mf, ms = tf >= skip, ts >= skip
    both = {**{k: (v, mf) for k, v in fast.items()}, **{k: (v, ms) for k, v in slow.items()}}

    def get(name):
        v, m = both[name]
        return v[m]

    print(f"window {skip:.2f}-{tf[-1]:.2f} s")
    for c in ["fl", "fr", "rl", "rr"]:
        e = get(f"ecc_{c}.ez_dyn")
        print(
            f"  e_{c}: mean {e.mean()*1e3:+.4f} mm, rms dyn {e.std()*1e3:.4f} mm, peak {np.abs(e).max()*1e3:.4f} mm"
        )
    for c in ["fl", "fr", "rl", "rr"]:
        s = get(f"stator_acc_{c}.z")
        r = get(f"rotor_acc_{c}.z")
        q = get(f"susp_{c}.q") if f"susp_{c}.q" in both else get(f"susp_{c}")
        print(
            f"  {c}: stator acc rms {s.std():.4f}, rotor acc rms {r.std():.4f} m/s^2, susp travel rms {q.std()*1e3:.4f} mm"
        )
    b = get("body_acc.z")
    print(f"  body vertical acc rms {b.std():.5f} m/s^2")
    if orders:
        rate = 1.0 / (tf[1] - tf[0])
        rpm = get("motor_rl.speed_rpm").mean()
        f_c = 16.0 * rpm / 60.0
        f_s = get("motor_rl.f_s").mean()
        print(f"  n = {rpm:.1f} rpm, f_c = {f_c:.2f} Hz, f_s = {f_s:.0f} Hz")
        for ch in ["body_acc.z", "stator_acc_rl.z"]:
            spec = amp_spectrum(get(ch), rate)
            cells = []
            for h in [2, 4, 6, 8, 10, 12]:
                cells.append(f"{h}fc {line(spec, h*f_c):.2e}")
            for k in [-9, -3, -1, 1, 3, 9]:
                cells.append(f"fs{k:+d}fc {line(spec, f_s + k*f_c):.2e}")
            print(f"  {ch}: " + ", ".join(cells))


if __name__ == "__main__":
    main()
