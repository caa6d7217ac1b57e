#!/usr/bin/env python3
"""Writes fixtures/tank-pmm/: the bare-hull campaign of fixtures/formats/tank-totals
(the OSV at model scale 1:15, dynamometer totals in a z-up frame with y to port) as a
towing tank's carriage would deliver it. Independent of pmm's readers: npTDMS and
scipy write the files, numpy does the arithmetic.

- Forces are raw channels: ch1 the surge balance (gain 1.0005), ch2 and ch3 the two
  sway struts through a calibration matrix, the fore strut 1.2 m ahead of the origin
  and the aft strut 1.2 m behind it, so that
      Fy_fwd = 0.9981*ch2 + 0.0042*ch3,  Fy_aft = 1.0012*ch3 - 0.0031*ch2,
      Y = Fy_fwd + Fy_aft,  N = 1.2*Fy_fwd - 1.2*Fy_aft  (record axes).
- Every raw channel carries a zero offset that drifts linearly in time. A zero
  reading before and one after each run (the model at rest, 10 s each) hold the
  offsets at their midpoints, with a small noise of exactly zero mean.
- The motion is logged, not given: sway position [mm, to port], yaw angle [deg, bow
  to port], carriage speed [m/s]. The record's clock starts at an offset, so phase
  zero is not at t = 0, and the manifest has no phase_time.
- Surge, sway and yaw are TDMS files with waveform timing (no time channel). The two
  combined runs are MATLAB files: a compressed v7 file with a struct `data`, and an
  uncompressed v6 file with one matrix `raw` whose columns the manifest names.
- bad/: a TDMS file whose channels do not share one waveform timing.

Usage: python3 scripts/make-tank-pmm.py   (from the crate root; pip install npTDMS scipy)
"""
import csv
import json
import math
import os
import shutil

import numpy as np
import scipy.io
from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

ROOT = os.path.join(os.path.dirname(__file__), "..")
SRC = os.path.join(ROOT, "fixtures", "formats", "tank-totals")
OUT = os.path.join(ROOT, "fixtures", "tank-pmm")

CAL = np.array([[0.9981, 0.0042], [-0.0031, 1.0012]])
X_FWD, X_AFT = 1.2, -1.2
GAIN_X = 1.0005
OFFSETS = {"ch1": (0.35, 0.41), "ch2": (-1.20, -1.13), "ch3": (0.80, 0.86)}
NOISE = 0.002


def lateral_path(kind, speed, omega, v_amp, r_amp, t):
    """y_s of Tab. 5.3 (ship axes, starboard): v/omega sin(theta) in sway; the
    zero-mean integral of (v cos(theta) + U sin(psi)) / cos(psi) in yaw and sway-yaw,
    evaluated spectrally (4096 points a period, 64 harmonics)."""
    theta = omega * t
    if kind == "sway":
        return v_amp / omega * np.sin(theta)
    if kind == "surge":
        return np.zeros_like(t)
    m = 4096
    th = 2 * math.pi * np.arange(m) / m
    psi = r_amp / omega * np.sin(th)
    ydot = (v_amp * np.cos(th) + speed * np.sin(psi)) / np.cos(psi)
    spec = np.fft.rfft(ydot) / m
    y = np.zeros_like(t)
    for k in range(1, 65):
        a = 2 * spec[k].real
        b = -2 * spec[k].imag
        # a cos k th + b sin k th, integrated in time: (a sin - b cos) / (k omega)
        y += (a * np.sin(k * theta) - b * np.cos(k * theta)) / (k * omega)
    return y


def raw_channels(rows):
    """ch1..ch3 from the dynamometer's Fx, Fy, Mz (record axes)."""
    fx = np.array([r[1] for r in rows])
    fy = np.array([r[2] for r in rows])
    mz = np.array([r[3] for r in rows])
    f_fwd = (fy * (-X_AFT) + mz) / (X_FWD - X_AFT)
    f_aft = fy - f_fwd
    raw = np.linalg.solve(CAL, np.vstack([f_fwd, f_aft]))
    return {"ch1": fx / GAIN_X, "ch2": raw[0], "ch3": raw[1]}


def zero_samples(n, level):
    noise = NOISE * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    if n % 2:
        noise[-1] = 0.0
    return level + noise


def main():
    with open(os.path.join(SRC, "campaign.json")) as f:
        twin = json.load(f)
    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    os.makedirs(os.path.join(OUT, "bad"))
    runs = []
    for k, run in enumerate(twin["runs"]):
        with open(os.path.join(SRC, run["file"])) as f:
            rows = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
        t = np.array([r[0] for r in rows])
        dt = t[1] - t[0]
        offset = 13.7 + 2.9 * k
        clock = offset + t
        omega, speed = run["omega"], run["speed"]
        amp = run["amplitude"]
        v_amp, r_amp, u_amp = amp.get("v", 0.0), amp.get("r", 0.0), amp.get("u", 0.0)
        theta = omega * t
        y_ship = lateral_path(run["test"], speed, omega, v_amp, r_amp, t)
        psi_ship = r_amp / omega * np.sin(theta)
        carriage = speed + u_amp * np.cos(theta)
        channels = raw_channels(rows)
        zn = int(round(10.0 / dt))
        before_t = clock[0] - 15.0 + dt * np.arange(zn)
        after_t = clock[-1] + 5.0 + dt * np.arange(zn)
        m0, m1 = 0.5 * (before_t[0] + before_t[-1]), 0.5 * (after_t[0] + after_t[-1])
        zero_before, zero_after = {}, {}
        for name, (o0, o1) in OFFSETS.items():
            channels[name] = channels[name] + o0 + (o1 - o0) * (clock - m0) / (m1 - m0)
            zero_before[name] = zero_samples(zn, o0)
            zero_after[name] = zero_samples(zn, o1)
        motion = {
            "sway_mm": -1000.0 * y_ship,
            "yaw_deg": -np.degrees(psi_ship),
            "carriage_mps": carriage,
        }
        entry = {
            "id": run["id"],
            "config": run["config"],
            "test": run["test"],
            "speed": speed,
            "omega": omega,
            "amplitude": amp,
            "periods": run["periods"],
            "axes": run["axes"],
            "forces": "total",
            "motion": {"u": "carriage_mps"},
            "units": {"y": "mm", "psi": "deg"},
        }
        if run["test"] in ("sway", "sway-yaw"):
            entry["motion"]["y"] = "-sway_mm"
        if run["test"] in ("yaw", "sway-yaw"):
            entry["motion"]["psi"] = "-yaw_deg"
        stem = run["id"]
        if run["test"] in ("surge", "sway", "yaw"):
            write_tdms(os.path.join(OUT, stem + ".tdms"), channels, motion, clock[0], dt)
            write_tdms(os.path.join(OUT, stem + "-zero-before.tdms"), zero_before, {}, before_t[0], dt)
            write_tdms(os.path.join(OUT, stem + "-zero-after.tdms"), zero_after, {}, after_t[0], dt)
            entry["file"] = stem + ".tdms"
            entry["tare"] = {"file": stem + "-zero-before.tdms", "after": stem + "-zero-after.tdms"}
            entry["motion"] = {key: prefix(val, "pmm/") for key, val in entry["motion"].items()}
            entry["columns"] = {
                "X": "-pmm/Fx",
                "Y": "pmm/Fy_fwd + pmm/Fy_aft",
                "N": "1.2*pmm/Fy_fwd - 1.2*pmm/Fy_aft",
            }
            entry["channels"] = {
                "pmm/Fx": "1.0005*pmm/ch1",
                "pmm/Fy_fwd": "0.9981*pmm/ch2 + 0.0042*pmm/ch3",
                "pmm/Fy_aft": "1.0012*pmm/ch3 - 0.0031*pmm/ch2",
            }
        else:
            compressed = run["id"].endswith("-1-U2")
            entry["file"] = stem + ".mat"
            entry["tare"] = {"file": stem + "-zero-before.mat", "after": stem + "-zero-after.mat"}
            names = ["t", "ch1", "ch2", "ch3", "sway_mm", "yaw_deg", "carriage_mps"]
            cols = {"t": clock, **channels, **motion}
            if compressed:
                data = {"data": {n: cols[n] for n in names}}
                scipy.io.savemat(os.path.join(OUT, entry["file"]), data, do_compression=True)
                entry["motion"] = {key: prefix(val, "data.") for key, val in entry["motion"].items()}
                base = "data."
            else:
                scipy.io.savemat(os.path.join(OUT, entry["file"]),
                                 {"raw": np.column_stack([cols[n] for n in names])},
                                 do_compression=False, format="5")
                entry["mat_columns"] = {"raw": names}
                base = ""
            for which, zt, zv in (("before", before_t, zero_before), ("after", after_t, zero_after)):
                zcols = {"t": zt, **zv}
                path = os.path.join(OUT, f"{stem}-zero-{which}.mat")
                if compressed:
                    scipy.io.savemat(path, {"data": zcols}, do_compression=True)
                else:
                    # The same columns as the run: the motion channels read zero at rest.
                    rest = {n: np.zeros(zn) for n in ("sway_mm", "yaw_deg", "carriage_mps")}
                    zall = {**zcols, **rest}
                    scipy.io.savemat(path, {"raw": np.column_stack([zall[n] for n in names])},
                                     do_compression=False)
            if not compressed:
                entry["mat_columns"] = {"raw": names}
            entry["columns"] = {
                "time": base + "t",
                "X": "-Fx",
                "Y": "Fy_fwd + Fy_aft",
                "N": "1.2*Fy_fwd - 1.2*Fy_aft",
            }
            entry["channels"] = {
                "Fx": f"1.0005*{base}ch1",
                "Fy_fwd": f"0.9981*{base}ch2 + 0.0042*{base}ch3",
                "Fy_aft": f"1.0012*{base}ch3 - 0.0031*{base}ch2",
            }
        runs.append(entry)
    manifest = {
        "name": "OSV bare hull, model 1:15, as the carriage writes it (TDMS and MAT, struts, zeros, measured motion)",
        "ship": twin["ship"],
        "model": twin["model"],
        "reference_speed": twin["reference_speed"],
        "runs": runs,
    }
    with open(os.path.join(OUT, "campaign.json"), "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    # Two channels with different waveform timings.
    with TdmsWriter(os.path.join(OUT, "bad", "mismatched-waveform.tdms")) as w:
        w.write_segment([
            RootObject(),
            GroupObject("pmm"),
            ChannelObject("pmm", "ch1", np.arange(10.0), properties={"wf_start_offset": 0.0, "wf_increment": 0.1}),
            ChannelObject("pmm", "ch2", np.arange(10.0), properties={"wf_start_offset": 0.0, "wf_increment": 0.2}),
        ])


def prefix(value, p):
    sign = "-" if value.startswith("-") else ""
    return sign + p + value.lstrip("-")


def write_tdms(path, channels, motion, start, dt):
    props = {"wf_start_offset": float(start), "wf_increment": float(dt)}
    objs = [RootObject(properties={"title": "PMM run"}), GroupObject("pmm")]
    for name, values in {**channels, **motion}.items():
        unit = {"sway_mm": "mm", "yaw_deg": "deg", "carriage_mps": "m/s"}.get(name, "V")
        objs.append(ChannelObject("pmm", name, np.asarray(values, dtype=np.float64),
                                  properties={**props, "unit_string": unit}))
    with TdmsWriter(path) as w:
        w.write_segment(objs)


if __name__ == "__main__":
    main()
