"""The EV paper's Figs. 4(b), 4(c) and 16 line by line, read from the maps
that `emvib run --plots DIR --csv DIR/ev.csv` writes (DIR/stft_<name>.csv)
and the rear-left motor's speed and switching frequency in DIR/ev.csv.

For each listed line m f_s + k f_c (f_c = p n/60, p = 16) at the map column
nearest each time: the amplitude (largest cell within +-1 bin) and its
prominence in dB over the median of the column within +-300 Hz of the line,
without +-2.5 bins.

    cargo run --release -- run models/four_hub_ev_stiff_bearing.toml --plots out/maps --csv out/maps/ev.csv
    python3 examples/python/four_hub_ev_map_lines.py out/maps 3,7,11.5
"""
import sys, numpy as np
d = sys.argv[1]
head = open(f"{d}/ev.csv").readline().strip().split(",")
ir = [i for i, c in enumerate(head) if c.startswith("motor_rl.speed_rpm")][0]
isw = [i for i, c in enumerate(head) if c.startswith("motor_rl.f_s ")][0]
ev = np.loadtxt(f"{d}/ev.csv", delimiter=",", skiprows=1, usecols=(0, ir, isw))[::40]
t, rpm, fsw = ev[:, 0], ev[:, 1], ev[:, 2]
def fc_at(x): return 16 * np.interp(x, t, rpm) / 60
def fs_at(x): return np.interp(x, t, fsw)
maps = {
  "motor_rl_umf_stator_z": ("Fig. 4(b) stator UMF", [(0,k) for k in (2,4,6,8,10,12)] + [(1,k) for k in (-1,1,-3,3,-9,9)]),
  "motor_rl_umf_rotor_z": ("Fig. 4(c) rotor UMF", [(0,k) for k in (2.25,4.5,6.75)] + [(1,k) for k in (-0.5625,0.5625,-3,3,-9,9)]),
  "motor_rl_torque": ("Fig. 16 torque", [(0,6),(0,12)] + [(1,k) for k in (-3,3,-9,9)] + [(2,0)]),
}
def lab(m,k):
    s = "" if m == 0 else ("fs" if m == 1 else f"{m}fs")
    if k != 0:
        kk = f"{abs(k):g}"
        s += ("-" if k < 0 else ("+" if s else "")) + ("" if abs(k)==1 else kk) + "fc"
    return s
times = [float(x) for x in (sys.argv[2].split(",") if len(sys.argv) > 2 else ["3", "7", "11.5"])]
for stem, (title, lines) in maps.items():
    unit = open(f"{d}/stft_{stem}.csv").readline().strip().split(",")[2]
    m = np.loadtxt(f"{d}/stft_{stem}.csv", delimiter=",", skiprows=1)
    ts = np.unique(m[:, 0])
    print(f"\n{title} ({stem}, {unit}); per time: f_c, f_s; per line: amplitude (prominence dB over the median within ±300 Hz without ±2 bins)")
    hdr = "| line |"
    rows = {lab(a,b): f"| {lab(a,b)} |" for a,b in lines}
    for x in times:
        tc = ts[np.argmin(abs(ts - x))]
        col = m[m[:, 0] == tc]
        f = col[:, 1]; a = col[:, 2]
        df = f[1] - f[0]
        fc, fs = fc_at(tc), fs_at(tc)
        hdr += f" t = {tc:.2f} s (f_c {fc:.0f} Hz, f_s {fs:.0f} Hz) |"
        for mm, k in lines:
            fl = mm * fs + k * fc
            if fl <= 0 or fl >= f[-1]:
                rows[lab(mm,k)] += " – |"; continue
            i = int(round(fl / df)); pk = a[max(i-1,0):i+2].max()
            sel = (abs(f - fl) <= 300) & (abs(f - fl) > 2.5 * df)
            bg = np.median(a[sel])
            rows[lab(mm,k)] += f" {pk:.3g} ({20*np.log10(pk/bg):+.0f} dB) |"
    print(hdr); print("|---|" + "---|" * len(times))
    for r in rows.values(): print(r)
