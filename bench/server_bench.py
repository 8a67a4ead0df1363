#!/usr/bin/python3
"""End-to-end figures of the rig server on this machine (loopback only, bounded in count/time):
submit latency (p50/p99), DDS samples/s received by a subscriber during a fast-paced campaign
and whether any were lost, and the campaign's wall time.

    /usr/bin/python3 bench/server_bench.py [BUILD_DIR]
"""
import json
import os
import subprocess
import sys
import tempfile
import time

build = sys.argv[1] if len(sys.argv) > 1 else "build"
sys.path.insert(0, os.path.join(build, "python"))
from conelab_client import RigClient  # noqa: E402

RIGD = os.path.join(build, "server", "conelab-rigd")
CLI = os.path.join(build, "clients", "cpp", "conelab")
DOMAIN = "83"
SPEC = {"name": "bench", "device": "ideal", "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 2.0, "cone_angle_deg": 3, "periods": 1,
     "settle_s": 0}]}


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(p / 100 * (len(values) - 1))))]


with tempfile.TemporaryDirectory() as tmp:
    server = subprocess.Popen([RIGD, "--plaintext", "--listen", "127.0.0.1:0", "--db", os.path.join(tmp, "b.db"),
                               "--dds-domain", DOMAIN, "--pacing", "fast"],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    target = server.stdout.readline().split()[-1]
    rig = RigClient(target)
    rig.info()
    # Submit latency: 300 submissions (validation, envelope check, one durable insert each).
    latencies = []
    ids = []
    for _ in range(300):
        t0 = time.perf_counter()
        ids.append(rig.submit(spec=SPEC))
        latencies.append((time.perf_counter() - t0) * 1e3)
    print(f"submit latency: p50 {percentile(latencies, 50):.2f} ms, "
          f"p99 {percentile(latencies, 99):.2f} ms (300 calls, Python client)")
    for cid in ids:
        try:
            rig.cancel(cid)
        except Exception:  # already finished
            pass
    # DDS: a subscriber counts legs samples during one fast campaign (every 10th servo cycle).
    sink = open(os.path.join(tmp, "legs.jsonl"), "w+")  # a file: a pipe would fill and block
    sub = subprocess.Popen([CLI, "stream", "--topic", "legs", "--json", "--dds-domain", DOMAIN,
                            "--timeout", "120"], stdout=sink, text=True)
    time.sleep(3.0)  # discovery
    t0 = time.perf_counter()
    cid = rig.submit(preset="paper-classical", replicates=5)
    rig.wait(cid)
    wall = time.perf_counter() - t0
    time.sleep(1.0)
    status = subprocess.run([CLI, "stream", "--topic", "status", "--count", "1", "--json",
                             "--dds-domain", DOMAIN, "--timeout", "10"], capture_output=True,
                            text=True).stdout
    sub.terminate()
    sub.wait()
    sink.seek(0)
    samples = []
    for line in sink.read().splitlines():
        try:
            samples.append(json.loads(line))
        except ValueError:  # the line cut by the subscriber's termination
            pass
    mine = [s for s in samples if s["campaign_id"] == cid]
    t_first = min(s["stamp_ns"] for s in mine) if mine else 0
    t_last = max(s["stamp_ns"] for s in mine) if mine else 0
    rate = len(mine) / max(1e-9, (t_last - t_first) * 1e-9)
    per_point = {}
    for s in mine:
        per_point.setdefault(s["point_index"], []).append(s["t_s"])
    gaps = sum(1 for ts in per_point.values() for a, b in zip(sorted(ts), sorted(ts)[1:])
               if b - a > 0.0105)
    dropped = json.loads(status)["samples_dropped"] if status else "?"
    print(f"paper-classical x5 in fast pacing: {wall:.1f} s wall; DDS legs samples received "
          f"{len(mine)} at {rate:,.0f} samples/s (pose at the same rate); gaps in the 100 Hz "
          f"sequences: {gaps}; samples the server dropped: {dropped}")
    server.terminate()
    server.wait()
