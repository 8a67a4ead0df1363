"""A bounded load test of the rig server on loopback: N client threads submit, query and watch
for T seconds while a realtime campaign runs on the rig and a deliberately slow DDS subscriber
is attached. Reports p50/p99 latency per call and the errors; checks that every acknowledged
submission is stored exactly once and ran every run exactly once, and that the realtime servo
timing never slipped.

  python3 tests/load/load_test.py [--clients 8] [--seconds 20] [--json]

Environment as the integration tests (CONELAB_BIN, CONELAB_RIGD, CONELAB_PYTHONPATH,
CONELAB_DDS_DOMAIN); exit 1 when a check fails.
"""
import argparse
import json
import os
import random
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import uuid

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "integration"))
from harness import BIN, DOMAIN, SHORT_SPEC, Server  # noqa: E402
from conelab_client import RigClient, RigError  # noqa: E402

FAST_SPEC = dict(SHORT_SPEC, name="load", pacing="PACING_FAST")
REALTIME_SPEC = dict(SHORT_SPEC, name="realtime", pacing="PACING_REALTIME", priority=10,
                     points=[dict(SHORT_SPEC["points"][0], periods=4)] * 4)


# A slip: the rig's clock SLIP_MS (50 servo periods) behind the wall clock. Measured on the
# 2-core VM with 8 clients: the largest lag per run is mostly 0.7-4 ms, rarely up to 16 ms
# (see the README). Sanitizer builds run many times slower: deploy/sanitize.sh relaxes it there.
SLIP_MS = float(os.environ.get("CONELAB_LOAD_SLIP_MS", "50"))


def percentile(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


class SlowSubscriber:
    """`conelab stream --topic legs` read at 50 lines/s: far slower than the rig publishes."""

    def __init__(self):
        self.proc = subprocess.Popen([BIN, "stream", "--topic", "legs", "--json", "--dds-domain",
                                      DOMAIN], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     text=True)
        self.lines = 0
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for _ in self.proc.stdout:
            self.lines += 1
            time.sleep(0.02)

    def stop(self):
        self.proc.kill()
        self.proc.wait()


def client_loop(target, deadline, seed, stats, submitted, lock, max_submissions):
    rng = random.Random(seed)
    rig = RigClient(target, timeout_s=30, own_connection=True)  # a client is a connection
    known = []
    while time.time() < deadline:
        action = rng.choices(["submit", "get", "list", "results", "watch", "info"],
                             [1, 3, 2, 2, 1, 1])[0]
        start = time.perf_counter()
        try:
            if action == "submit":
                with lock:  # bounded in count: the rig must still run them all afterwards
                    if stats["slots"] >= max_submissions:
                        continue
                    stats["slots"] += 1
                request_id = uuid.uuid4().hex
                for attempt in range(3):  # a retry with the same request_id is idempotent
                    try:
                        cid = rig.submit(spec=FAST_SPEC, request_id=request_id)
                        break
                    except RigError as e:
                        if e.code != "DEADLINE_EXCEEDED" or attempt == 2:
                            raise
                known.append(cid)
                with lock:
                    submitted.append((request_id, cid))
            elif action == "get" and known:
                rig.get(rng.choice(known))
            elif action == "list":
                rig.list(page_size=20)
            elif action == "results" and known:
                rig.results(rng.choice(known))
            elif action == "watch" and known:
                stream = rig.watch(rng.choice(known))
                next(stream)
                stream.close()
            elif action == "info":
                rig.info()
            else:
                continue
            ok = True
        except RigError as e:
            ok = False
            with lock:
                stats["errors"].append(f"{action}: {e.code}: {e}")
        elapsed = time.perf_counter() - start
        if ok:
            with lock:
                stats["latency"].setdefault(action, []).append(elapsed)
    rig.close()


def run(clients, seconds, max_submissions):
    tmp = tempfile.TemporaryDirectory()
    db = os.path.join(tmp.name, "load.db")
    server = Server(db, pacing="fast")
    subscriber = SlowSubscriber()
    time.sleep(2.0)  # DDS discovery
    rig = server.client
    realtime = rig.submit(spec=REALTIME_SPEC)
    stats = {"latency": {}, "errors": [], "slots": 0}
    submitted = []
    lock = threading.Lock()
    deadline = time.time() + seconds
    threads = [threading.Thread(target=client_loop,
                                args=(server.target, deadline, i, stats, submitted, lock,
                                      max_submissions))
               for i in range(clients)]
    wall = time.time()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    load_s = time.time() - wall
    # Let every campaign finish, then check what was stored.
    final_realtime = rig.wait(realtime)
    for _, cid in submitted:
        rig.wait(cid)
    info = rig.info()
    counters = info.get("counters", {})
    subscriber.stop()
    server.stop()
    con = sqlite3.connect(db)
    stored = dict(con.execute("SELECT request_id, campaign_id FROM campaigns WHERE request_id "
                              "IS NOT NULL").fetchall())
    states = dict(con.execute("SELECT campaign_id, state FROM campaigns").fetchall())
    runs = dict(con.execute("SELECT campaign_id, count(*) FROM runs GROUP BY campaign_id").fetchall())
    duplicate_runs = con.execute("SELECT count(*) FROM (SELECT 1 FROM runs GROUP BY campaign_id, "
                                 "point_index, replicate HAVING count(*) > 1)").fetchone()[0]
    con.close()
    tmp.cleanup()

    acked = dict(submitted)
    lost = [r for r, c in acked.items() if stored.get(r) != c]
    unfinished = [c for c in acked.values() if states.get(c) != "CAMPAIGN_STATE_FINISHED"]
    wrong_runs = [c for c in acked.values() if runs.get(c) != 1]
    report = {
        "clients": clients, "seconds": round(load_s, 1),
        "calls": sum(len(v) for v in stats["latency"].values()),
        "latency_ms": {k: {"n": len(v), "p50": round(1e3 * percentile(v, 0.5), 2),
                           "p99": round(1e3 * percentile(v, 0.99), 2)}
                       for k, v in sorted(stats["latency"].items())},
        "errors": len(stats["errors"]), "error_samples": stats["errors"][:5],
        "submitted": len(acked), "lost_or_mismatched": len(lost),
        "unfinished": len(unfinished), "runs_not_exactly_once": len(wrong_runs),
        "duplicate_runs": duplicate_runs,
        "realtime_campaign": final_realtime["state"],
        "realtime_cycles": int(counters.get("realtime_cycles", 0)),
        "realtime_late_cycles": int(counters.get("realtime_late_cycles", 0)),
        "realtime_max_lag_ms": round(1e3 * counters.get("realtime_max_lag_s", 0.0), 3),
        "dds_published": int(counters.get("dds_published", 0)),
        "dds_dropped": int(counters.get("dds_dropped", 0)),
        "slow_subscriber_lines": subscriber.lines,
    }
    failures = []
    if report["errors"]:
        failures.append("calls failed")
    if lost or unfinished or wrong_runs or duplicate_runs:
        failures.append("a result was lost or duplicated")
    if final_realtime["state"] != "finished":
        failures.append("the realtime campaign did not finish")
    # Single cycles a period or two late happen on this VM even idle (its timer wake-up jitter
    # under SCHED_FIFO: p99 0.4 ms, max 4 ms); the loop catches up and its clock does not drift.
    if report["realtime_cycles"] == 0 or report["realtime_max_lag_ms"] > SLIP_MS:
        failures.append(f"the realtime servo timing slipped (lag over {SLIP_MS} ms)")
    if report["slow_subscriber_lines"] == 0:
        failures.append("the DDS subscriber received nothing")
    return report, failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--max-submissions", type=int, default=400,
                        help="campaigns submitted at most (each must then run)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if not (1 <= args.clients <= 256 and 1 <= args.seconds <= 3600):
        parser.error("--clients in [1, 256], --seconds in [1, 3600]")
    report, failures = run(args.clients, args.seconds, args.max_submissions)
    print(json.dumps(report, indent=None if args.json else 2))
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
