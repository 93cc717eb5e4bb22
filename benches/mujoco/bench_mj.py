"""Times MuJoCo's mj_step on one of the mirror models (the output names the
mujoco.__version__ it ran). Print-free unless
--print or --json FILE is given (both report in-process timings).
  bench_mj.py MODEL.xml NSTEPS [--mode loop|nstep] [--repeat R] [--print] [--json FILE]
loop:  a Python for-loop calling mujoco.mj_step(m, d) NSTEPS times (timed with
       time.perf_counter around the loop only);
nstep: one call mujoco.mj_step(m, d, nstep=NSTEPS) (the loop runs in C).
--serve: print {"version": ...} once the model is loaded, then time one run per
       line read from standard input and print {"us_per_step": ...} for it, until
       end of input (benches/speed.rs alternates these runs with emvib's, without
       a Python start between them).
The state starts at the model's equilibrium keyframe "eq" with a small
deterministic velocity kick (body heave 0.1 m/s, 0.01 on every dof) so the
dynamics are not at rest; 500 untimed warm-up steps come first."""
import sys, time, json, argparse
import numpy as np, mujoco
ap = argparse.ArgumentParser()
ap.add_argument('xml'); ap.add_argument('nsteps', type=int)
ap.add_argument('--mode', default='nstep', choices=['loop', 'nstep'])
ap.add_argument('--repeat', type=int, default=1)
ap.add_argument('--print', action='store_true'); ap.add_argument('--json')
ap.add_argument('--serve', action='store_true')
a = ap.parse_args()
m = mujoco.MjModel.from_xml_path(a.xml); d = mujoco.MjData(m)


def timed_run():
    """One timing (--mode) from the kicked equilibrium: µs per step."""
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qvel[:] = 0.01
    d.qvel[2 if m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE else 1] = 0.1
    mujoco.mj_step(m, d, nstep=500)
    n = a.nsteps
    if a.mode == 'loop':
        step = mujoco.mj_step
        t0 = time.perf_counter()
        for _ in range(n):
            step(m, d)
        t1 = time.perf_counter()
    else:
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        t1 = time.perf_counter()
    return (t1 - t0) / n * 1e6


if a.serve:
    print(json.dumps(dict(version=mujoco.__version__)), flush=True)
    for _ in sys.stdin:
        print(json.dumps(dict(us_per_step=timed_run())), flush=True)
    sys.exit(0)
res = [timed_run() for _ in range(a.repeat)]
if a.print or a.json:
    # solver work, measured after the timing (untimed): mean iterations per step
    it = []
    for _ in range(200):
        mujoco.mj_step(m, d); it.append(d.solver_niter[0])
    out = dict(version=mujoco.__version__, model=a.xml, mode=a.mode, nsteps=a.nsteps, us_per_step=res,
               median_us=float(np.median(res)), nv=m.nv, nefc=int(d.nefc),
               mean_solver_iter=float(np.mean(it)), finite=bool(np.isfinite(d.qpos).all()))
    if a.print:
        print(json.dumps(out))
    if a.json:
        open(a.json, 'a').write(json.dumps(out) + '\n')
