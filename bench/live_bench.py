#!/usr/bin/env python3
"""The live page's figures: update rate in the browser's stream and the rig server's CPU.

    /usr/bin/python3 bench/live_bench.py BUILD_DIR [--seconds 10]

Starts conelab-rigd in realtime pacing (loopback, DDS on the loopback configuration, its own
domain) running a 1 Hz cone, and measures its CPU (utime + stime from /proc) over a window in
four cases: without --http (no DDS reader in the server), with --http and no live client (the
server's DDS reader alone), one client at max_hz 10, and four clients at max_hz 20. Prints each
case's CPU as a percentage of one core and the events per second each client received.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def start(build, db, domain, http):
    args = [os.path.join(build, "server", "conelab-rigd"), "--listen", "127.0.0.1:0", "--db", db,
            "--dds-domain", str(domain), "--pacing", "realtime", "--plaintext", "--rig-id", "rig-bench"]
    if http:
        args += ["--http", "127.0.0.1:0"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    target = proc.stdout.readline().split()[-1]
    web = "http://" + proc.stdout.readline().split()[-1] if http else None
    return proc, target, web


def reader(url, seconds, counts, index):
    deadline = time.time() + seconds
    with urllib.request.urlopen(url, timeout=30) as r:
        while time.time() < deadline:
            if r.readline().startswith(b"data: "):
                counts[index] += 1


def case(build, tmp, name, http, clients, max_hz, seconds, domain):
    proc, target, web = start(build, os.path.join(tmp, name + ".db"), domain, http)
    try:
        spec = os.path.join(tmp, "spec.json")
        with open(spec, "w") as f:
            json.dump({"name": "bench", "points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1.0,
                                                    "cone_angle_deg": 3, "periods": 2,
                                                    "settle_s": seconds + 20}]}, f)
        subprocess.run([os.path.join(build, "clients", "cpp", "conelab"), "campaign", "submit", "--spec", spec,
                        "--pacing", "realtime", "--server", target], check=True, capture_output=True)
        time.sleep(3)  # past the ramp-in
        counts = [0] * clients
        threads = [threading.Thread(target=reader, args=(f"{web}/api/live?max_hz={max_hz}", seconds, counts, i))
                   for i in range(clients)]
        before, t0 = cpu_s(proc.pid), time.time()
        for t in threads:
            t.start()
        if not threads:
            time.sleep(seconds)
        for t in threads:
            t.join()
        used, wall = cpu_s(proc.pid) - before, time.time() - t0
        rates = ", ".join(f"{c / wall:.1f}" for c in counts) or "-"
        print(f"{name:34s} CPU {100 * used / wall:5.1f} % of a core   events/s per client: {rates}")
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("build")
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(ROOT, "deploy", "cyclonedds-loopback.xml"))
    with tempfile.TemporaryDirectory() as tmp:
        print(f"rigd in realtime pacing, a 1 Hz cone, {args.seconds:.0f} s per case")
        case(args.build, tmp, "no --http", False, 0, 10, args.seconds, 81)
        case(args.build, tmp, "--http, no live client", True, 0, 10, args.seconds, 82)
        case(args.build, tmp, "--http, 1 client at max_hz 10", True, 1, 10, args.seconds, 83)
        case(args.build, tmp, "--http, 4 clients at max_hz 20", True, 4, 20, args.seconds, 84)
    return 0


if __name__ == "__main__":
    sys.exit(main())
