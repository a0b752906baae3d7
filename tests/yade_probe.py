"""YADE-side checks for the test suite, run as the pipeline runs YADE (conftest.run_yade):
tests/yade_probe.py CHECK CONFIG BED STL V OUT [opts].

Prints one line 'PROBE <json>' with what the check measured; the pytest side asserts.
"""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path.insert(0, os.path.dirname(HERE))   # YADE execs the script: the root, as the scenes do
import numpy as np

from yade_scripts import drag
from yade_scripts.common import O, load_config

check = sys.argv[1]
args = drag.parse(sys.argv[2:])
cfg = load_config(args.config)
run = drag.DragRun(cfg, args).build()
out = {}
if check == "rebound":
    # one free sphere on the intruder's axis, no gravity: after the hit it leaves at (1 + e) v
    run.start_drive()
    sid = run.free_ids[0]
    for _ in range(200000):
        O.step()
        vx = O.bodies[sid].state.vel[0]
        # separated and moving away faster than the intruder: the collision is over
        touching = (run.surface.contacts_last > 0) if run.surface is not None else \
            any(i.isReal and i.phys.normalForce.norm() > 0 for i in O.bodies[sid].intrs())
        if vx > args.velocity and not touching:
            break
    v_after = np.array(O.bodies[sid].state.vel)
    out = {"v_after": v_after.tolist(), "e": (v_after[0] - args.velocity) / args.velocity,
           "w_after": list(O.bodies[sid].state.angVel)}
elif check == "convoy":
    # free sphere A beside the intruder moving with it (listed, never moving relative to it),
    # free sphere B at rest on the axis ahead, outside the proxy at the start: B must be hit
    run.start_drive()
    a_id, b_id = run.free_ids[0], run.free_ids[1]
    O.bodies[a_id].state.vel = (args.velocity, 0, 0)
    vmax = 0.0
    for _ in range(int(run.travel / (args.velocity * O.dt))):
        O.step()
        vmax = max(vmax, O.bodies[b_id].state.vel[0])
    out = {"b_vx_max": vmax, "missed": run.surface.missed, "rebuilds": run.surface.rebuilds}
elif check == "balance":
    # spheres touching only the intruder: the force on them sums to minus the force on the intruder
    run.start_drive()
    worst, n = 0.0, 0
    for _ in range(int(run.travel / (args.velocity * O.dt))):
        O.step()
        if run.contact != "single":
            continue
        Fs = sum((np.array(O.forces.f(i)) for i in run.free_ids), np.zeros(3))
        Fi = run._last_F
        if np.linalg.norm(Fi) > 0:
            worst = max(worst, float(np.linalg.norm(Fs + Fi) / np.linalg.norm(Fi)))
            n += 1
    out = {"worst_relative_imbalance": worst, "steps_with_contact": n}
elif check == "run":
    run.run()
    out = json.load(open(os.path.join(args.out, "meta.json")))
    out = {k: out[k] for k in ("F_d_mean", "F_d_stderr", "removed", "particles", "intruder_contact", "steps_driven")}
print("PROBE " + json.dumps(out), flush=True)
