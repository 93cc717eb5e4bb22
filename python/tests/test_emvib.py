"""Python and the CLI give the same numbers on the same model (bit for bit
where the code path is the same); errors carry the CLI's messages and
exit-code classes; a long run stops on Ctrl-C."""

import json
import os
import signal
import subprocess
import threading
import time
import _thread
from pathlib import Path

import numpy as np
import pytest

import emvib

REPO = Path(__file__).resolve().parents[2]
QC = REPO / "models" / "quarter_car.toml"


def cli(*args, ok=True):
    exe = os.environ.get("EMVIB_BIN", str(REPO / "target" / "debug" / "emvib"))
    r = subprocess.run([exe, *map(str, args)], cwd=REPO, capture_output=True, text=True)
    if ok:
        assert r.returncode == 0, r.stderr
    return r


def test_check_reports_structure_with_units():
    c = emvib.load(QC).check()
    assert c["dof"] == 2
    assert [b["name"] for b in c["bodies"]][0] == "world"
    units = {ch["name"]: ch["unit"] for ch in c["channels"]}
    assert units["body_acc.z"] == "m/s²"
    assert {e["name"] for e in c["elements"]} >= {"suspension", "tyre"}
    assert "road" in [name for name, _kind in c["inputs"]]


def test_modal_equals_cli():
    j = json.loads(cli("modal", QC, "--set", "elements.suspension.stiffness=25000", "--json").stdout)
    m = emvib.load(QC, {"elements.suspension.stiffness": 25000}).modal()
    f_cli = [x["frequency_hz"] for x in j["modes"]]
    z_cli = [x["damping_ratio"] for x in j["modes"]]
    assert m.frequencies_hz.tolist() == f_cli  # bit for bit
    assert m.damping_ratios.tolist() == z_cli
    assert m.descriptions == [x["description"] for x in j["modes"]]
    assert m.shapes.shape == (len(m.dof_names), len(m))
    assert np.allclose(m.energy_shares.sum(axis=1), 1.0, atol=1e-2)


def test_frf_equals_cli():
    j = json.loads(
        cli("frf", QC, "--input", "road", "--output", "body_acc.z,wheel_acc.z",
            "--fmin", "0.5", "--fmax", "30", "--points", "60", "--json").stdout
    )
    f = np.array(j["frequencies_hz"])
    r = emvib.load(QC).frf("road", ["body_acc.z", "wheel_acc.z"], f)
    for o in j["outputs"]:
        assert r.db[o["name"]].tolist() == o["magnitude_db"]
        assert r.phase_deg[o["name"]].tolist() == o["phase_deg"]
        h = r.h[o["name"]]
        assert h.dtype == np.complex128
        assert np.allclose(20 * np.log10(np.abs(h)), o["magnitude_db"], rtol=0, atol=1e-9)


def test_run_channels_equal_cli_recording(tmp_path):
    rrd = tmp_path / "qc.rrd"
    cli("run", QC, "--duration", "0.2", "--out", rrd, "--quiet")
    rec = emvib.load(QC).run(duration=0.2)
    back = emvib.read_recording(rrd)
    assert rec.names() == back.names()
    for n in rec.names():
        a, b = rec[n], back[n]
        assert np.array_equal(a.v, b.v), n  # same f64 bits
        assert np.allclose(a.t, b.t, rtol=0, atol=1e-9)  # rerun stores integer ns
        assert a.rate_hz == b.rate_hz
    assert rec["body_acc.z"].unit == "m/s²"
    assert any("sha256" in l for l in rec.provenance)
    assert back.provenance == rec.provenance
    assert len(rec["body_acc.z"]) == 201  # t = 0, 1 ms, …, 200 ms (both ends)


def test_csv_reader_matches_the_run(tmp_path):
    csv = tmp_path / "qc.csv"
    m = emvib.load(QC, {"elements.suspension.damping": 1500.0})
    rec = m.run(duration=0.1, csv=csv, outputs=["body_acc", "travel"])
    back = emvib.read_recording(csv)
    assert set(rec.names()) <= set(back.names())
    for n in rec.names():
        assert np.allclose(rec[n].v, back[n].v, rtol=1e-9, atol=1e-14), n


def test_bad_override_raises_with_the_cli_message():
    with pytest.raises(emvib.InputError) as e:
        emvib.load(QC, {"elements.suspenson.stiffness": 1.0})
    assert e.value.exit_code == 2
    assert isinstance(e.value, emvib.EmvibError)
    assert "elements.suspension" in str(e.value)  # nearest valid key
    r = cli("check", QC, "--set", "elements.suspenson.stiffness=1.0", ok=False)
    assert r.returncode == 2
    assert r.stderr.strip() == f"error: {e.value}"
    with pytest.raises(emvib.InputError, match="outputs: 'body_ac.z'"):
        emvib.load(QC).run(duration=0.01, outputs=["body_ac.z"])
    assert emvib.SimulationError.exit_code == 1


def test_urdf_variant_through_extends_and_override():
    tree = emvib.load(REPO / "models" / "six_by_six_tree.toml")
    base = emvib.load(REPO / "models" / "six_by_six.toml")
    assert tree.urdf.name == "six_by_six_tree.urdf" and base.urdf.name == "six_by_six.urdf"
    assert len(tree.check()["joints"]) != len(base.check()["joints"])
    with pytest.raises(emvib.InputError, match="nowhere.urdf"):
        emvib.load(QC, {"model.urdf": "../urdf/nowhere.urdf"})


def test_linearize_equals_cli(tmp_path):
    out = tmp_path / "abcd.json"
    cli("linearize", QC, "--input", "road", "--output", "body_acc.z", "--out", out)
    j = json.loads(out.read_text())
    s = emvib.load(QC).linearize(["road"], ["body_acc.z"])
    for k in "abcd":
        assert getattr(s, k.upper()).tolist() == j[k]
    assert s.state_names == j["states"] and s.output_names == j["outputs"]


def test_ctrl_c_stops_a_long_run():
    # A process started with SIGINT ignored (a background job of a
    # non-interactive shell) has no KeyboardInterrupt handler, and
    # interrupt_main() then does nothing: install Python's own for the test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        m = emvib.load(QC)
        timer = threading.Timer(0.5, _thread.interrupt_main)
        t0 = time.monotonic()
        timer.start()
        # 300 s of the quarter car take about 20 s uninterrupted in the dev
        # profile: long enough to be stopped part-way, bounded so that a lost
        # interrupt fails here ("DID NOT RAISE") instead of running on.
        with pytest.raises(KeyboardInterrupt):
            m.run(duration=300.0)
        assert time.monotonic() - t0 < 15.0
    finally:
        signal.signal(signal.SIGINT, previous)


def test_simulation_failure_raises_like_the_cli(tmp_path):
    # Table 1's hub bearing cannot carry the 450 N m machine: the launch stops
    # with rotor-stator contact after about 0.1 s (models/four_hub_ev.md).
    ev = REPO / "models" / "four_hub_ev_450nm_table1.toml"
    with pytest.raises(emvib.SimulationError) as e:
        emvib.load(ev).run(duration=0.12, outputs=["ecc_rl"])
    assert e.value.exit_code == 1
    assert "rotor about to touch the stator" in str(e.value)
    part = e.value.recording["ecc_rl.ez_dyn"]
    assert 50 < len(part) < 120  # 1 kHz channel up to the failure
    r = cli("run", ev, "--duration", "0.12", "--out", tmp_path / "ev.rrd", "--quiet", ok=False)
    assert r.returncode == 1
    assert f"error: {e.value}" in r.stderr
    back = emvib.read_recording(tmp_path / "ev.rrd")
    n = len(back["ecc_rl.ez_dyn"])
    assert np.array_equal(back["ecc_rl.ez_dyn"].v, part.v[:n])
