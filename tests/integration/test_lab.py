"""The lab server for real: conelab-labd over two conelab-rigd twins on loopback, each with its own
SQLite file, driven by the `conelab lab` CLI. Admission by the rigs' physics, one queue, dispatch,
results pulled with the rig that ran each point, failover when a rig dies, and labd's own kill -9.

Run by CTest with CONELAB_BIN, CONELAB_RIGD, CONELAB_LABD, CONELAB_PYTHONPATH and
CONELAB_DDS_DOMAIN set.
"""
import json
import os
import random
import signal
import socket
import sqlite3
import subprocess
import tempfile
import threading
import time
import unittest

from harness import BIN, DOMAIN, SHORT_SPEC, Server, new_token, wait_for  # noqa: E402
from conelab_client import LabClient, RigError  # noqa: E402

LABD = os.environ["CONELAB_LABD"]

# Three points of a few seconds each in realtime pacing (settle 0, two 1 Hz periods): long
# enough to kill a rig in the middle.
REALTIME_SPEC = {"name": "realtime-three", "device": "bw-vg500", "replicates": 1, "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 3, "periods": 2,
     "settle_s": 0, "seed": 11},
    {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 4, "periods": 2,
     "settle_s": 0, "seed": 12},
    {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 5, "periods": 2,
     "settle_s": 0, "seed": 13}]}


class LabServer:
    """conelab-labd on an ephemeral loopback port over `rigs` ({id: target})."""

    def __init__(self, db, rigs, args=(), token_file=None):
        self.db = db
        self.token_file = token_file
        self.log = tempfile.TemporaryFile("w+")
        command = [LABD, "--listen", "127.0.0.1:0", "--db", db, "--plaintext",
                   "--poll-interval", "0.1", "--dds-domain", DOMAIN, *args]
        for rig_id, target in rigs.items():
            command += ["--rig", f"{rig_id}={target}"]
        self.proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on 127.0.0.1:"):
            raise AssertionError(line + self.stderr())
        self.target = line.split()[-1]

    def stderr(self):
        self.log.seek(0)
        return self.log.read()

    def cli(self, *args, check=True):
        auth = ["--token-file", self.token_file] if self.token_file else []
        proc = subprocess.run([BIN, "lab", *args, "--server", self.target, *auth],
                              capture_output=True, text=True, timeout=300)
        if check:
            assert proc.returncode == 0, f"{args}: {proc.returncode}: {proc.stderr}"
        return proc

    def cli_json(self, *args):
        return json.loads(self.cli(*args, "--json").stdout)

    def wait_rigs_good(self, count):
        return wait_for(lambda: [r for r in self.cli_json("rigs")["rigs"] if r["health"] == "good"]
                        if len([r for r in self.cli_json("rigs")["rigs"]
                                if r["health"] == "good"]) == count else None,
                        timeout_s=60, what=f"{count} good rigs")

    def kill(self):
        self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.log.close()

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=30)
        self.proc.stdout.close()
        self.log.close()
        return self.proc.returncode


class TcpProxy:
    """A loopback TCP forwarder to `target` that can cut its link (close every connection and
    refuse new ones) and restore it: a network partition of one gRPC link."""

    def __init__(self, target):
        host, port = target.rsplit(":", 1)
        self.upstream = (host, int(port))
        self.listener = socket.socket()
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(16)
        self.target = "127.0.0.1:%d" % self.listener.getsockname()[1]
        self.open = True
        self.closed = False
        self.sockets = []
        self.lock = threading.Lock()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while not self.closed:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            if not self.open:
                client.close()
                continue
            try:
                server = socket.create_connection(self.upstream)
            except OSError:
                client.close()
                continue
            with self.lock:
                self.sockets += [client, server]
            for a, b in ((client, server), (server, client)):
                threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    @staticmethod
    def _pump(source, sink):
        try:
            while True:
                data = source.recv(65536)
                if not data:
                    break
                sink.sendall(data)
        except OSError:
            pass
        for s in (source, sink):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def cut(self):
        self.open = False
        with self.lock:
            for s in self.sockets:
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
                s.close()
            self.sockets = []

    def restore(self):
        self.open = True

    def close(self):
        self.closed = True
        self.cut()
        self.listener.close()


class LabTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.rigs = {}
        for rig_id in ("rig-a", "rig-b"):
            self.rigs[rig_id] = Server(os.path.join(self.dir.name, rig_id + ".db"),
                                       args=("--rig-id", rig_id))
        self.lab_db = os.path.join(self.dir.name, "lab.db")
        self.lab = None

    def tearDown(self):
        if self.lab is not None and self.lab.proc.poll() is None:
            self.lab.stop()
        for rig in self.rigs.values():
            if rig.proc.poll() is None:
                rig.stop()
        self.dir.cleanup()

    def start_lab(self, args=(), token_file=None):
        self.lab = LabServer(self.lab_db, {k: v.target for k, v in self.rigs.items()}, args,
                             token_file)
        self.lab.wait_rigs_good(len(self.rigs))
        return self.lab

    def assert_numbers_of_a_local_sweep(self, points, *sweep_args):
        """`points` of the lab's results, less their rig and provenance, equal `conelab sweep
        SWEEP_ARGS --json`'s bit for bit: the numbers of one rig running it all."""
        local = subprocess.run([BIN, "sweep", *sweep_args, "--json"], capture_output=True,
                               text=True, check=True)
        stripped = [{k: v for k, v in p.items() if k not in ("rig_id", "provenance")} for p in points]
        self.assertEqual(stripped, json.loads(local.stdout)["points"])

    def write_spec(self, spec):
        path = os.path.join(self.dir.name, "spec.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        return path

    def test_admission_dispatch_and_results_equal_a_local_sweep(self):
        lab = self.start_lab()
        # Good once its health check passed; idle once the rig's next poll no longer shows the
        # check running (a tenth of a second later)
        rigs = wait_for(lambda: (lambda rs: rs if all(r["state"] == "idle" for r in rs) else None)(
            lab.cli_json("rigs")["rigs"]), timeout_s=30, what="both rigs idle")
        self.assertEqual([r["rig_id"] for r in rigs], ["rig-a", "rig-b"])
        for r in rigs:
            self.assertEqual((r["kind"], r["health"], r["state"]), ("twin", "good", "idle"))
            self.assertIn("bw-vg500", r["device"])
        args = ["--preset", "paper-classical", "--freqs", "0.5,4", "--replicates", "2"]
        submitted = lab.cli_json("submit", *args, "--pacing", "fast")
        self.assertEqual(submitted["rigs"], ["rig-a", "rig-b"])
        cid = submitted["campaign_id"]
        self.assertTrue(cid.startswith("lab-"))
        ended = lab.cli_json("wait", cid)
        self.assertEqual(ended["state"], "finished")
        self.assertIn(ended["rig_id"], self.rigs)
        results = lab.cli_json("results", cid)
        self.assertEqual(results["state"], "finished")
        # Each point once, with the rig that ran it; the numbers are a local sweep's, bit for bit.
        self.assertEqual([p["rig_id"] for p in results["points"]], [ended["rig_id"]] * 2)
        # Provenance: the rig as it reported itself, the device and its serial, each point's seed.
        rig = ended["rig_id"]
        for p in results["points"]:
            self.assertEqual(len(p["provenance"]), 1)
            source = p["provenance"][0]
            self.assertEqual((source["rig_id"], source["backend"], source["device"],
                              source["device_serial"], source["servo_rate_hz"]),
                             (rig, "twin", "bw-vg500", "twin-" + rig, 1000.0))
            self.assertRegex(source["geometry_digest"], "^[0-9a-f]{16}$")
        seeds = [p["provenance"][0]["seed"] for p in results["points"]]
        self.assertEqual(len(set(seeds)), 2)
        self.assert_numbers_of_a_local_sweep(results["points"], *args)
        with sqlite3.connect(self.lab_db) as db:
            sources = db.execute("SELECT DISTINCT point_index, device_serial, seed, geometry_digest "
                                 "FROM point_results WHERE campaign_id = ? ORDER BY point_index",
                                 (cid,)).fetchall()
        self.assertEqual([(i, "twin-" + rig, seeds[i]) for i in range(2)], [r[:3] for r in sources])
        # Both twins have the default platform: one geometry digest.
        digests = {r["rig_id"]: r for r in lab.cli_json("rigs")["rigs"]}
        self.assertEqual(digests["rig-b"]["device_serial"], "twin-rig-b")
        # A campaign may require the inclinometer by serial.
        self.assertEqual(lab.cli_json("submit", *args, "--device-serial", "twin-rig-b")["rigs"],
                         ["rig-b"])
        missing = lab.cli("submit", *args, "--device-serial", "SN-404", check=False)
        self.assertEqual(missing.returncode, 2, missing.stderr)
        self.assertIn("no rig has the inclinometer 'SN-404' mounted (rig-a: twin-rig-a, "
                      "rig-b: twin-rig-b)", missing.stderr)
        # The lab's public view: every (point, replicate, axis) once, with its rig.
        with sqlite3.connect(self.lab_db) as db:
            rows = db.execute("SELECT rig_id, point_index, axis, replicate, campaign_state "
                              "FROM point_results WHERE campaign_id = ?", (cid,)).fetchall()
        self.assertEqual(len(rows), 2 * 2 * 2)
        self.assertEqual(len(set(rows)), len(rows))
        self.assertEqual({r[0] for r in rows}, {ended["rig_id"]})
        self.assertEqual({r[4] for r in rows}, {"finished"})
        # The same request id gives the same campaign.
        first = lab.cli_json("submit", *args, "--request-id", "r1")
        again = lab.cli_json("submit", *args, "--request-id", "r1")
        self.assertEqual(first["campaign_id"], again["campaign_id"])
        self.assertFalse(again["created"])
        other = lab.cli("submit", "--preset", "paper-classical", "--freqs", "1", "--request-id", "r1",
                        check=False)
        self.assertEqual(other.returncode, 2, other.stderr)
        self.assertIn("was used for another campaign", other.stderr)

    def run_sharded(self, args, points):
        """Submits `args` with --shard on a fresh lab of rig-a and rig-b and waits: the campaign
        finished as two shards, all `points` done; (its id, its results)."""
        lab = self.start_lab()
        cid = lab.cli_json("submit", *args, "--pacing", "fast", "--shard")["campaign_id"]
        ended = lab.cli_json("wait", cid)
        self.assertEqual(ended["state"], "finished", ended)
        self.assertEqual(len(ended["shards"]), 2)
        self.assertEqual((ended["points"], ended["points_done"]), (points, points))
        results = lab.cli_json("results", cid)
        self.assertEqual([p["point_index"] for p in results["points"]], list(range(points)))
        return cid, results

    def test_a_sharded_campaign_gives_the_numbers_of_one_rig(self):
        args = ["--preset", "paper-classical", "--freqs", "0.5,1,2,4", "--replicates", "2"]
        # Each point once, at its index in the whole campaign; both rigs took part; the numbers
        # are one rig's (the local sweep's) bit for bit.
        cid, results = self.run_sharded(args, 4)
        self.assertEqual({p["rig_id"] for p in results["points"]}, {"rig-a", "rig-b"})
        self.assert_numbers_of_a_local_sweep(results["points"], *args)
        # The shards are not listed on their own.
        self.assertEqual([c["campaign_id"] for c in self.lab.cli_json("list")["campaigns"]], [cid])

    def use_one_device_on_both_rigs(self):
        """rig-a and rig-b restarted with the same inclinometer's serial (a point's replicates are
        split only over rigs with one item mounted)."""
        for rig_id in ("rig-a", "rig-b"):
            self.rigs[rig_id].stop()
            self.rigs[rig_id] = Server(os.path.join(self.dir.name, rig_id + ".db"),
                                       args=("--rig-id", rig_id, "--device-serial", "SN-SHARED"))

    def test_replicates_are_not_pooled_over_two_inclinometers(self):
        # GIVEN two rigs with different inclinometers (twin-rig-a, twin-rig-b) and one point of
        # four replicates, sharded
        lab = self.start_lab()
        cid = lab.cli_json("submit", "--preset", "paper-classical", "--freqs", "2", "--replicates", "4",
                           "--pacing", "fast", "--shard")["campaign_id"]
        ended = lab.cli_json("wait", cid)
        # THEN it runs whole on one rig: one item's replicates in its mean
        self.assertEqual(ended["state"], "finished", ended)
        self.assertEqual(ended["shards"], [])
        point = lab.cli_json("results", cid)["points"][0]
        self.assertEqual(len({s["device_serial"] for s in point["provenance"]}), 1, point["provenance"])
        self.assertEqual(point["axes"]["roll"]["replicates"], 4)

    def test_a_point_sharded_by_replicates_gives_the_numbers_of_one_rig(self):
        # GIVEN one point of six replicates (a Monte Carlo study) and two rigs with one device
        self.use_one_device_on_both_rigs()
        args = ["--preset", "paper-classical", "--freqs", "2", "--replicates", "6"]
        # THEN its replicates run as two shards of three, one per rig, and merge into one point
        # whose statistics are one rig's (the local sweep's) bit for bit
        cid, results = self.run_sharded(args, 1)
        self.assertEqual(set(results["points"][0]["rig_id"].split(",")), {"rig-a", "rig-b"})
        sources = results["points"][0]["provenance"]
        self.assertEqual({s["rig_id"] for s in sources}, {"rig-a", "rig-b"})
        self.assertEqual(len({s["seed"] for s in sources}), 1)  # one point, one seed
        self.assert_numbers_of_a_local_sweep(results["points"], *args)
        self.assertEqual(results["points"][0]["axes"]["roll"]["replicates"], 6)
        # and each (replicate, axis) is once in the public view, with the rig that ran it
        with sqlite3.connect(self.lab_db) as db:
            rows = db.execute("SELECT replicate, axis, rig_id FROM point_results "
                              "WHERE campaign_id = ? ORDER BY replicate, axis", (cid,)).fetchall()
        self.assertEqual([r[:2] for r in rows], [(r, a) for r in range(6) for a in ("pitch", "roll")])
        by_replicate = {r[0]: r[2] for r in rows}
        self.assertEqual(len({by_replicate[r] for r in range(3)}), 1)
        self.assertEqual(len({by_replicate[r] for r in range(3, 6)}), 1)
        self.assertNotEqual(by_replicate[0], by_replicate[3])

    def test_a_comparison_campaign_runs_its_cones_and_swings_on_two_rigs_and_says_so(self):
        # GIVEN a Stewart platform without a turntable and a turntable rig without a hexapod
        for rig_id, stages in (("rig-a", "hexapod"), ("rig-b", "turntable")):
            self.rigs[rig_id].stop()
            self.rigs[rig_id] = Server(os.path.join(self.dir.name, rig_id + "-2.db"),
                                       args=("--rig-id", rig_id, "--stages", stages))
        lab = self.start_lab()  # the turntable rig passes its check as a swing
        rigs = {r["rig_id"]: r for r in lab.cli_json("rigs")["rigs"]}
        self.assertEqual((rigs["rig-a"]["has_hexapod"], rigs["rig-a"]["has_turntable"]), (True, False))
        self.assertEqual((rigs["rig-b"]["has_hexapod"], rigs["rig-b"]["has_turntable"]), (False, True))
        cone = {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 3, "periods": 3,
                "settle_s": 0}
        swing = dict(cone, motion="MOTION_TURNTABLE", axis="SWING_AXIS_ROLL")
        comparison = {"name": "comparison", "device": "bw-vg500", "replicates": 2, "seed": 5,
                      "points": [cone, dict(cone, freq_hz=2.0), swing, dict(swing, freq_hz=2.0)]}
        spec = self.write_spec(comparison)
        # WHEN the comparison is submitted
        submitted = lab.cli_json("submit", "--spec", spec, "--pacing", "fast")
        # THEN no single rig can run it: the cones go to the hexapod, the swings to the turntable
        self.assertEqual(submitted["rigs"], ["rig-a", "rig-b"])
        self.assertEqual(submitted["parts"], [{"rigs": ["rig-a"], "points": [0, 1]},
                                              {"rigs": ["rig-b"], "points": [2, 3]}])
        cid = submitted["campaign_id"]
        self.assertEqual(lab.cli_json("wait", cid)["state"], "finished")
        results = lab.cli_json("results", cid)
        self.assertEqual([(p["point_index"], p["rig_id"]) for p in results["points"]],
                         [(0, "rig-a"), (1, "rig-a"), (2, "rig-b"), (3, "rig-b")])
        # with one rig's numbers (the local twin has both stages)
        self.assert_numbers_of_a_local_sweep(results["points"], "--spec", spec)
        # A campaign of cones only is the hexapod's; the turntable rig refuses a cone itself
        only = lab.cli_json("submit", "--spec", self.write_spec(dict(comparison, points=[cone])))
        self.assertEqual((only["rigs"], only["parts"]), (["rig-a"], []))
        refused = self.rigs["rig-b"].cli("campaign", "submit", "--spec",
                                         self.write_spec(dict(comparison, points=[cone])), check=False)
        self.assertEqual(refused.returncode, 2, refused.stderr)
        self.assertIn("has no hexapod", refused.stderr)
        # A retired rig is no candidate: without the turntable rig the swings cannot run
        lab.cli("health", "rig-b", "--set", "retired")
        without = lab.cli("submit", "--spec", self.write_spec(comparison), check=False)
        self.assertEqual(without.returncode, 2, without.stderr)
        self.assertIn("has no turntable", without.stderr)
        # and cancelling a campaign that has ended is refused, as on a rig
        ended = lab.cli("cancel", cid, check=False)
        self.assertEqual(ended.returncode, 2, ended.stderr)
        self.assertIn("has already ended", ended.stderr)

    def test_a_rig_failing_its_health_check_is_taken_out_of_dispatch(self):
        # GIVEN rig-b whose platform develops a leg offset 0.5 s into every run
        self.rigs["rig-b"].stop()
        self.rigs["rig-b"] = Server(os.path.join(self.dir.name, "rig-b2.db"),
                                    args=("--rig-id", "rig-b", "--inject-platform-fault",
                                          "leg-offset@0.5"))
        self.lab = LabServer(self.lab_db, {k: v.target for k, v in self.rigs.items()})
        lab = self.lab
        # WHEN both are checked on appearance (the check standard: the ideal device on a 1 Hz cone)
        rigs = wait_for(lambda: (lambda r: r if r["rig-a"]["last_check_unix_s"] and
                                 r["rig-b"]["last_check_unix_s"] else None)(
            {x["rig_id"]: x for x in lab.cli_json("rigs")["rigs"]}), timeout_s=60, what="checks")
        # THEN rig-a is good; rig-b is bad and says why
        self.assertEqual((rigs["rig-a"]["health"], rigs["rig-a"]["last_check_passed"]), ("good", True))
        self.assertEqual((rigs["rig-b"]["health"], rigs["rig-b"]["last_check_passed"]), ("bad", False))
        self.assertIn("the check", rigs["rig-b"]["last_check"])
        # and the queue sends campaigns to rig-a only
        spec = self.write_spec(SHORT_SPEC)
        for _ in range(2):
            cid = lab.cli_json("submit", "--spec", spec, "--pacing", "fast")["campaign_id"]
            self.assertEqual(lab.cli_json("wait", cid)["rig_id"], "rig-a")
        with sqlite3.connect(self.lab_db) as db:
            checks = dict(db.execute("SELECT rig_id, passed FROM lab_health_checks").fetchall())
        self.assertEqual(checks, {"rig-a": 1, "rig-b": 0})
        # An operator cannot check rig-b again while its watchdog fault is latched (the check
        # could not run); rig-a is checked again at once when asked, and its chart holds both
        # passed checks, without control limits yet (fewer than control_min_checks)
        refused = lab.cli("check", "rig-b", check=False)
        self.assertEqual(refused.returncode, 2, refused.stderr)
        self.assertIn("rig rig-b has a latched fault", refused.stderr)
        self.assertEqual([c["passed"] for c in lab.cli_json("checks", "rig-b")["checks"]], [False])
        lab.cli("check", "rig-a")
        chart = wait_for(lambda: (lambda c: c if len(c["checks"]) == 2 else None)(
            lab.cli_json("checks", "rig-a")), timeout_s=60, what="the second check")
        self.assertEqual([c["passed"] for c in chart["checks"]], [True, True])
        limits = {l["quantity"]: l for l in chart["limits"]}
        self.assertEqual((limits["S roll"]["spec_limit"], limits["phase pitch"]["spec_limit"]), (0.01, 0.1))
        self.assertEqual((limits["S roll"]["passed_checks"], limits["S roll"]["half_width"]), (2, 0.0))
        self.assertIn("control chart", lab.cli("checks", "rig-a").stdout)
        self.assertEqual(lab.cli("checks", "rig-z", check=False).returncode, 2)

    def test_a_rig_carrying_a_tag_with_its_own_check_runs_that_check(self):
        # GIVEN a lab whose turntable rigs are checked with a turntable swing
        turntable_check = {"name": "turntable check", "device": "ideal", "replicates": 1, "seed": 1,
                           "points": [{"motion": "MOTION_TURNTABLE", "freq_hz": 1.0,
                                       "cone_angle_deg": 3, "axis": "SWING_AXIS_ROLL",
                                       "periods": 3, "settle_s": 0}]}
        config = os.path.join(self.dir.name, "labd.json")
        with open(config, "w") as f:
            json.dump({"plaintext": True, "health_check": {"spec_by_tag": {"turntable": turntable_check}},
                       "rigs": [{"id": "rig-b", "endpoint": self.rigs["rig-b"].target,
                                 "tags": ["turntable"]}]}, f)
        self.rigs["rig-a"].stop()
        del self.rigs["rig-a"]
        self.lab = LabServer(self.lab_db, {}, ("--config", config))
        self.lab.wait_rigs_good(1)
        # THEN its check ran the swing, and passed
        checks = [c for c in self.rigs["rig-b"].cli_json("campaign", "list")["campaigns"]
                  if c["request_id"].startswith("chk-")]
        self.assertEqual(len(checks), 1)
        points = self.rigs["rig-b"].cli_json("campaign", "results", checks[0]["campaign_id"])["points"]
        self.assertEqual([p["motion"] for p in points], ["turntable"])
        chart = self.lab.cli_json("checks", "rig-b")
        self.assertTrue(chart["checks"][0]["passed"])
        # A roll swing measures no pitch: null, not a passing 0, and off the chart
        self.assertIsNone(chart["checks"][0]["sensitivity_pitch_db"])
        self.assertAlmostEqual(chart["checks"][0]["sensitivity_roll_db"], 0.0, delta=1e-4)
        limits = {l["quantity"]: l["passed_checks"] for l in chart["limits"]}
        self.assertEqual((limits["S roll"], limits["S pitch"]), (1, 0))

    def test_reserved_and_drained_rigs_are_skipped_and_a_lapsed_lease_frees_its_rig(self):
        lab = self.start_lab()
        # GIVEN rig-a reserved with an 8 s lease (longer than the two campaigns below take on a
        # loaded machine)
        reservation = lab.cli_json("reserve", "--rig", "rig-a", "--lease", "8")
        self.assertTrue(reservation["active"])
        self.assertEqual(reservation["rig_id"], "rig-a")
        rigs = {r["rig_id"]: r for r in lab.cli_json("rigs")["rigs"]}
        self.assertEqual(rigs["rig-a"]["reserved_by"], "anonymous")
        # a second reservation of it waits, then gives up
        busy = lab.cli("reserve", "--rig", "rig-a", "--timeout", "0.3", check=False)
        self.assertEqual(busy.returncode, 1, busy.stderr)
        self.assertIn("no free rig within 0.3 s", busy.stderr)
        # WHEN campaigns are queued, THEN they run on rig-b only
        spec = self.write_spec(SHORT_SPEC)
        ids = [lab.cli_json("submit", "--spec", spec, "--pacing", "fast")["campaign_id"]
               for _ in range(2)]
        for cid in ids:
            self.assertEqual(lab.cli_json("wait", cid)["rig_id"], "rig-b")
        # WHEN rig-b is drained as well, a campaign waits; once rig-a's lease lapses it runs there
        drained = lab.cli_json("drain", "rig-b", "--reason", "new encoder")
        self.assertEqual((drained["admin_state"], drained["admin_reason"]), ("drain", "new encoder"))
        waiting = lab.cli_json("submit", "--spec", spec, "--pacing", "fast")["campaign_id"]
        time.sleep(1.0)
        shown = lab.cli_json("show", waiting)
        self.assertEqual(shown["state"], "queued")
        self.assertIn("rig-a: reserved by anonymous", shown["waiting"])
        self.assertIn("rig-b: drain", shown["waiting"])
        self.assertEqual(lab.cli_json("wait", waiting)["rig_id"], "rig-a")
        self.assertEqual({r["rig_id"]: r["reserved_by"] for r in lab.cli_json("rigs")["rigs"]},
                         {"rig-a": "", "rig-b": ""})
        # Renew and release; maintenance is the rig's health; active ends it
        r = lab.cli_json("reserve", "--rig", "rig-a", "--lease", "60")
        self.assertGreater(lab.cli_json("renew", r["reservation_id"])["expires_in_s"], 59)
        self.assertFalse(lab.cli_json("release", r["reservation_id"])["active"])
        gone = lab.cli("renew", r["reservation_id"], check=False)
        self.assertEqual(gone.returncode, 2, gone.stderr)
        self.assertEqual(lab.cli_json("health", "rig-a", "--set", "maintenance")["health"],
                         "maintenance")
        self.assertEqual(lab.cli_json("health", "rig-a", "--set", "active")["health"], "good")
        self.assertEqual(lab.cli_json("health", "rig-b", "--set", "active")["admin_state"], "active")
        unknown = lab.cli("reserve", "--rig", "rig-z", check=False)
        self.assertEqual(unknown.returncode, 2)
        self.assertIn("no rig 'rig-z'", unknown.stderr)

    def test_admission_refuses_what_no_rig_can_run_and_names_the_limit(self):
        lab = self.start_lab()
        spec = self.write_spec({"points": [
            {"motion": "MOTION_CLASSICAL", "freq_hz": 1, "cone_angle_deg": 3},
            {"motion": "MOTION_CLASSICAL", "freq_hz": 4, "cone_angle_deg": 20}]})
        refused = lab.cli("submit", "--spec", spec, check=False)
        self.assertEqual(refused.returncode, 2, refused.stderr)
        self.assertIn("no rig of the lab can run it", refused.stderr)
        self.assertIn("points[1].cone_angle_deg 20", refused.stderr)
        self.assertIn("leg_speed", refused.stderr)
        tags = lab.cli("submit", "--preset", "paper-classical", "--tags", "room-z", check=False)
        self.assertEqual(tags.returncode, 2)
        self.assertIn("no rig carries every tag", tags.stderr)
        self.assertEqual(lab.cli_json("list")["campaigns"], [])
        # The Python client: the same refusal, and a campaign it can run.
        with LabClient(lab.target) as client:
            with self.assertRaises(RigError) as e:
                client.submit(spec={"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 4,
                                                "cone_angle_deg": 20}]})
            self.assertEqual(e.exception.code, "INVALID_ARGUMENT")
            self.assertIn("points[0].cone_angle_deg", str(e.exception))
            self.assertEqual([r["rig_id"] for r in client.rigs()], ["rig-a", "rig-b"])
            submitted = client.submit(preset="paper-classical", freqs=[2], replicates=1,
                                      pacing="fast", priority=70)
            self.assertEqual(submitted["rigs"], ["rig-a", "rig-b"])
            ended = client.wait(submitted["campaign_id"])
            self.assertEqual((ended["state"], ended["priority"]), ("finished", 70))
            # A field out of its range is the spec's fault, the same on every rig: said once,
            # with the spec file's line; a campaign file's priority is used, and checked
            bad = dict(SHORT_SPEC, points=[dict(SHORT_SPEC["points"][0], freq_hz=-1)])
            refused = self.lab.cli("submit", "--spec", self.write_spec(bad), check=False)
            self.assertEqual(refused.returncode, 2, refused.stderr)
            self.assertIn("line", refused.stderr)
            self.assertNotIn("no rig of the lab", refused.stderr)
            self.assertEqual(self.lab.cli("submit", "--spec", self.write_spec(dict(SHORT_SPEC, priority=-5)),
                                          check=False).returncode, 2)
            own = self.lab.cli_json("submit", "--spec", self.write_spec(dict(SHORT_SPEC, priority=90)))
            self.assertEqual(client.get(own["campaign_id"])["priority"], 90)
            points = client.results(submitted["campaign_id"])
            self.assertEqual([p["rig_id"] for p in points], [ended["rig_id"]])

    def assert_each_point_once_with_the_numbers_of_one_rig(self, cid, spec_path):
        """The lab's results of `cid`: points 0-2 once each, every (point, axis, replicate) once
        in point_results, the numbers a local run of the whole spec's, bit for bit."""
        results = self.lab.cli_json("results", cid)
        self.assertEqual([p["point_index"] for p in results["points"]], [0, 1, 2])
        with sqlite3.connect(self.lab_db) as db:
            rows = db.execute("SELECT point_index, axis, replicate, rig_id FROM point_results "
                              "WHERE campaign_id = ?", (cid,)).fetchall()
        keys = [r[:3] for r in rows]
        self.assertEqual(len(keys), 3 * 2)
        self.assertEqual(len(set(keys)), len(keys))
        by_point = {p["point_index"]: p["rig_id"] for p in results["points"]}
        self.assertEqual({(r[0], r[3]) for r in rows}, set(by_point.items()))
        self.assert_numbers_of_a_local_sweep(results["points"], "--spec", spec_path)
        return by_point

    def test_a_rig_killed_mid_campaign_hands_its_unfinished_points_to_another(self):
        lab = self.start_lab(args=("--rig-timeout", "2"))
        spec = self.write_spec(REALTIME_SPEC)
        cid = lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
        first = wait_for(lambda: lab.cli_json("show", cid)["rig_id"] or None, what="dispatch")
        # WHEN its rig dies once it has finished the first point
        wait_for(lambda: lab.cli_json("show", cid)["points_done"] >= 1 or None, timeout_s=60,
                 what="the first point")
        self.rigs[first].kill()
        killed_at = time.monotonic()
        other = ({"rig-a", "rig-b"} - {first}).pop()
        wait_for(lambda: lab.cli_json("show", cid)["rig_campaign_id"] and
                 lab.cli_json("show", cid)["rig_id"] == other, timeout_s=30, what="the failover")
        failover_s = time.monotonic() - killed_at
        ended = lab.cli_json("wait", cid)
        # THEN the other rig runs only the points the dead one had not finished, and the lab's
        # results hold each point once, from the rig that ran it, with one rig's numbers
        self.assertEqual(ended["state"], "finished")
        self.assertEqual(ended["rig_id"], other)
        history = " | ".join(ended["history"])
        self.assertIn(f"dispatched to {first}", history)
        self.assertIn(f"rig {first} stopped answering", history)
        self.assertIn(f"dispatched to {other}", history)
        self.assertTrue(history.endswith(f"FINISHED on {other}"), history)
        done_first = ended["attempts"][0]["points"]
        self.assertEqual(done_first, [0, 1, 2])
        rerun = ended["attempts"][1]["points"]
        self.assertEqual(ended["attempts"][1]["rig_id"], other)
        self.assertTrue(rerun and rerun[-1] == 2 and 0 not in rerun, ended["attempts"])
        self.assertIn(f"{len(rerun)} of 3 points requeued", history)
        by_point = self.assert_each_point_once_with_the_numbers_of_one_rig(cid, spec)
        self.assertEqual(by_point, {i: (other if i in rerun else first) for i in range(3)})
        rigs = {r["rig_id"]: r for r in lab.cli_json("rigs")["rigs"]}
        self.assertEqual(rigs[first]["state"], "unreachable")
        print(f"failover: rig killed -> its points running on {other} in {failover_s:.2f} s")

    def test_a_campaign_that_asks_to_be_interrupted_on_a_rig_loss_ends_with_its_finished_points(self):
        lab = self.start_lab(args=("--rig-timeout", "2"))
        spec = self.write_spec(REALTIME_SPEC)
        cid = lab.cli_json("submit", "--spec", spec, "--pacing", "realtime",
                           "--on-rig-loss", "interrupt")["campaign_id"]
        first = wait_for(lambda: lab.cli_json("show", cid)["rig_id"] or None, what="dispatch")
        wait_for(lambda: lab.cli_json("show", cid)["points_done"] >= 1 or None, timeout_s=60,
                 what="the first point")
        self.rigs[first].kill()
        self.assertEqual(lab.cli("wait", cid, check=False).returncode, 1)  # it did not finish
        ended = lab.cli_json("show", cid)
        self.assertEqual(ended["state"], "interrupted")
        self.assertIn("unfinished: interrupted (on_rig_loss), the finished points kept",
                      " | ".join(ended["history"]))
        self.assertEqual(len(ended["attempts"]), 1)  # not run elsewhere
        points = lab.cli_json("results", cid)["points"]
        finished = [p for p in points if p["axes"]]
        self.assertGreaterEqual(len(finished), 1)
        self.assertEqual({p["rig_id"] for p in finished}, {first})
        bad = lab.cli("submit", "--spec", spec, "--on-rig-loss", "vanish", check=False)
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("requeue", bad.stderr)

    def test_a_frozen_rig_loses_its_campaign_and_its_stale_run_is_cancelled_when_it_returns(self):
        lab = self.start_lab(args=("--rig-timeout", "2"))
        spec = self.write_spec(REALTIME_SPEC)
        cid = lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
        first = wait_for(lambda: lab.cli_json("show", cid)["rig_campaign_id"] and
                         lab.cli_json("show", cid)["rig_id"], what="dispatch")
        stale = lab.cli_json("show", cid)["rig_campaign_id"]
        frozen = self.rigs[first]
        wait_for(lambda: lab.cli_json("show", cid)["points_done"] >= 1 or None, timeout_s=60,
                 what="the first point")
        # WHEN its rig is frozen (SIGSTOP: no gRPC, no heartbeat) for longer than the timeout,
        # then resumed
        frozen.proc.send_signal(signal.SIGSTOP)
        other = ({"rig-a", "rig-b"} - {first}).pop()
        try:
            wait_for(lambda: lab.cli_json("show", cid)["rig_id"] == other, timeout_s=30,
                     what="the campaign on the other rig")
        finally:
            frozen.proc.send_signal(signal.SIGCONT)
        # THEN it finishes on the other rig; the resumed rig's stale run is cancelled (not left
        # to move the platform for nothing) and nothing is in the results twice
        ended = lab.cli_json("wait", cid)
        self.assertEqual((ended["state"], ended["rig_id"]), ("finished", other))
        by_point = self.assert_each_point_once_with_the_numbers_of_one_rig(cid, spec)
        self.assertEqual(by_point[0], first)
        self.assertEqual(by_point[2], other)
        wait_for(lambda: frozen.cli_json("campaign", "show", stale)["state"] in
                 ("cancelled", "finished"), timeout_s=30, what="the stale run to end")
        self.assertEqual(frozen.cli_json("campaign", "show", stale)["state"], "cancelled")
        self.assertIn(f"rig {first} came back still running it", " | ".join(
            lab.cli_json("show", cid)["history"]))

    def test_a_rig_whose_grpc_is_cut_but_which_still_beats_keeps_its_campaign(self):
        # GIVEN a lab that reaches rig-a's gRPC through a proxy, and rig-a's DDS heartbeats
        proxy = TcpProxy(self.rigs["rig-a"].target)
        self.addCleanup(proxy.close)
        self.lab = LabServer(self.lab_db, {"rig-a": proxy.target}, ("--rig-timeout", "2"))
        self.lab.wait_rigs_good(1)
        spec = self.write_spec(REALTIME_SPEC)
        cid = self.lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
        wait_for(lambda: self.lab.cli_json("show", cid)["rig_campaign_id"] or None,
                 what="dispatch")
        # WHEN the gRPC link is cut for twice the timeout
        proxy.cut()
        time.sleep(4.0)
        rig = self.lab.cli_json("rigs")["rigs"][0]
        shown = self.lab.cli_json("show", cid)
        proxy.restore()
        # THEN the rig is alive by its heartbeat, keeps the campaign, and finishes it
        self.assertEqual(rig["state"], "running", rig)
        self.assertGreater(rig["last_seen_s"], 2.0)
        self.assertTrue(0.0 <= rig["heartbeat_age_s"] < 2.0, rig)
        self.assertIn("heartbeat is live", rig["error"])
        self.assertEqual((shown["state"], shown["rig_id"]), ("running", "rig-a"))
        ended = self.lab.cli_json("wait", cid)
        self.assertEqual(ended["state"], "finished")
        self.assertEqual(len(ended["attempts"]), 1)
        self.assertNotIn("stopped answering", " | ".join(ended["history"]))
        self.assertEqual(set(self.assert_each_point_once_with_the_numbers_of_one_rig(
            cid, spec).values()), {"rig-a"})

    def test_a_partitioned_rigs_points_finished_meanwhile_are_adopted_when_it_returns(self):
        # GIVEN a lab following rig-a by gRPC alone (its DDS does not reach labd), through a link
        # that is cut once the campaign runs there
        proxy = TcpProxy(self.rigs["rig-a"].target)
        self.addCleanup(proxy.close)
        self.lab = LabServer(self.lab_db, {"rig-a": proxy.target},
                             ("--rig-timeout", "2", "--no-heartbeats"))
        self.lab.wait_rigs_good(1)
        spec = self.write_spec(REALTIME_SPEC)
        cid = self.lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
        run = wait_for(lambda: self.lab.cli_json("show", cid)["rig_campaign_id"] or None,
                       what="dispatch")
        proxy.cut()
        # WHEN the lab gives up on it (no other rig: the campaign waits) while the rig, unaware,
        # finishes its run, and the link comes back
        wait_for(lambda: self.lab.cli_json("show", cid)["state"] == "queued" or None,
                 timeout_s=30, what="the failover")
        wait_for(lambda: self.rigs["rig-a"].cli_json("campaign", "show", run)["state"] ==
                 "finished" or None, timeout_s=60, what="the rig to finish on its own")
        proxy.restore()
        # THEN the lab adopts the three points it finished (not run again) and the campaign ends
        ended = self.lab.cli_json("wait", cid)
        self.assertEqual(ended["state"], "finished", ended)
        history = " | ".join(ended["history"])
        self.assertIn("3 of 3 points requeued", history)
        self.assertIn(f"rig rig-a came back with its run {run}: 3 points it finished meanwhile "
                      "adopted", history)
        self.assertIn("every point was finished by an earlier attempt", history)
        self.assertEqual(len(ended["attempts"]), 1)
        self.assertEqual(set(self.assert_each_point_once_with_the_numbers_of_one_rig(
            cid, spec).values()), {"rig-a"})
        lab_runs = [c for c in self.rigs["rig-a"].cli_json("campaign", "list")["campaigns"]
                    if c["request_id"].startswith(cid)]
        self.assertEqual([c["request_id"] for c in lab_runs], [cid + "#0"])

    def test_labd_killed_at_seeded_moments_resumes_without_losing_or_repeating_anything(self):
        lab = self.start_lab()
        spec = self.write_spec(REALTIME_SPEC)
        ids = [lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
               for _ in range(3)]
        # WHEN labd is killed (SIGKILL) at seeded moments through the campaigns — queued,
        # dispatched, mid-point, between points — and started again each time on its database
        moments = random.Random(20261221)
        for kill in range(4):
            time.sleep(moments.uniform(0.2, 3.0))
            self.lab.kill()
            self.lab = LabServer(self.lab_db, {k: v.target for k, v in self.rigs.items()})
        # THEN every campaign finishes, each point once with one rig's numbers, and each lab
        # campaign ran once on the rigs: one rig campaign per dispatch attempt, never twice
        for i in ids:
            self.assertEqual(self.lab.cli_json("wait", i)["state"], "finished")
            self.assert_each_point_once_with_the_numbers_of_one_rig(i, spec)
        runs = []
        for rig in self.rigs.values():
            runs += [c["request_id"] for c in rig.cli_json("campaign", "list")["campaigns"]
                     if c["request_id"].startswith("lab-")]
        self.assertEqual(sorted(runs), sorted(i + "#0" for i in ids))

    def test_the_eta_plays_the_queue_forward_on_the_rigs_planned_motion_times(self):
        # GIVEN one rig, realtime pacing (one wall second per planned second)
        self.rigs["rig-b"].stop()
        del self.rigs["rig-b"]
        lab = self.start_lab()
        one = dict(REALTIME_SPEC, points=REALTIME_SPEC["points"][:1])
        spec = self.write_spec(one)
        ids = [lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
               for _ in range(3)]
        wait_for(lambda: lab.cli_json("show", ids[0])["rig_campaign_id"] or None, what="dispatch")
        # WHEN the first runs and two wait behind it
        shown = [lab.cli_json("show", i) for i in ids]
        motion_s = shown[0]["motion_s"]
        self.assertGreater(motion_s, 2.0)
        # THEN the running one ends within its motion time, each queued one a motion time after
        # the one before it (to the time between the calls)
        self.assertEqual([c["state"] for c in shown], ["running", "queued", "queued"])
        self.assertTrue(0.0 <= shown[0]["eta_s"] <= motion_s, shown[0])
        self.assertAlmostEqual(shown[1]["eta_s"], shown[0]["eta_s"] + motion_s, delta=0.5)
        self.assertAlmostEqual(shown[2]["eta_s"], shown[0]["eta_s"] + 2 * motion_s, delta=0.5)
        predicted_end = time.time() + shown[2]["eta_s"]
        self.assertIn(" eta ", lab.cli("list").stdout.splitlines()[0].replace("  ", " "))
        # and the last one does end about then (the dispatch gaps and health checks aside)
        ended = lab.cli_json("wait", ids[2])
        self.assertEqual(ended["state"], "finished")
        self.assertLess(abs(ended["finished_unix_s"] - predicted_end), 0.2 * shown[2]["eta_s"] + 2.0)
        self.assertEqual(ended["eta_s"], 0.0)
        # A drained lab has no rig in service: the ETA of what is queued is unknown (-1)
        lab.cli("drain", "rig-a")
        queued = lab.cli_json("submit", "--spec", spec, "--pacing", "realtime")["campaign_id"]
        self.assertEqual(lab.cli_json("show", queued)["eta_s"], -1.0)

    def test_a_database_from_before_the_finished_column_is_migrated(self):
        # GIVEN a lab database whose lab_points has no `finished` column (an earlier labd's)
        lab = self.start_lab()
        cid = lab.cli_json("submit", "--preset", "paper-classical", "--freqs", "1,2",
                           "--replicates", "1", "--pacing", "fast")["campaign_id"]
        self.assertEqual(lab.cli_json("wait", cid)["state"], "finished")
        lab.stop()
        with sqlite3.connect(self.lab_db) as db:
            db.execute("ALTER TABLE lab_points DROP COLUMN finished")
        # WHEN labd opens it again
        self.lab = LabServer(self.lab_db, {k: v.target for k, v in self.rigs.items()})
        # THEN the column is back, each stored point marked finished from its results
        with sqlite3.connect(self.lab_db) as db:
            rows = db.execute("SELECT point_index, finished FROM lab_points WHERE campaign_id = ? "
                              "ORDER BY point_index", (cid,)).fetchall()
        self.assertEqual(rows, [(0, 1), (1, 1)])
        self.assertEqual(len(self.lab.cli_json("results", cid)["points"]), 2)
        # and a row an earlier labd wrote unmarked (0) into the migrated database is marked again
        self.lab.stop()
        with sqlite3.connect(self.lab_db) as db:
            db.execute("UPDATE lab_points SET finished = 0 WHERE campaign_id = ?", (cid,))
        self.lab = LabServer(self.lab_db, {k: v.target for k, v in self.rigs.items()})
        with sqlite3.connect(self.lab_db) as db:
            rows = db.execute("SELECT point_index, finished FROM lab_points WHERE campaign_id = ? "
                              "ORDER BY point_index", (cid,)).fetchall()
        self.assertEqual(rows, [(0, 1), (1, 1)])

    def test_the_queue_orders_by_priority_aging_and_fair_share(self):
        # GIVEN a lab of one rig, callers with tokens, aging of 20 priority points a second and
        # a fair-share penalty of 100 per campaign a submitter has run within the hour
        self.rigs["rig-b"].stop()
        del self.rigs["rig-b"]
        names = ("admin", "alice", "bob", "carol", "dave")
        tokens, entries = {}, []
        for name in names:
            tokens[name], entry = new_token(name, "admin" if name == "admin" else "operator")
            entries.append(entry)
        config = os.path.join(self.dir.name, "labd.json")
        with open(config, "w") as f:
            json.dump({"plaintext": True, "tokens": entries, "aging_per_minute": 1200,
                       "fair_share_penalty": 100}, f)
        admin_token = os.path.join(self.dir.name, "admin.token")
        with open(admin_token, "w") as f:
            f.write(tokens["admin"])
        lab = self.start_lab(args=("--config", config), token_file=admin_token)
        clients = {n: LabClient(lab.target, token=tokens[n]) for n in names}
        try:
            # WHEN the rig is busy with a realtime campaign, dave queues a priority-0 campaign
            # and waits 5 s, then alice queues 20, bob 5 and carol 5 at priority 80
            blocker = dict(REALTIME_SPEC, points=[dict(p, periods=4) for p in REALTIME_SPEC["points"]])
            first = clients["admin"].submit(spec=blocker, pacing="realtime")["campaign_id"]
            wait_for(lambda: clients["admin"].get(first)["rig_campaign_id"], what="the blocker")
            short = dict(SHORT_SPEC)
            dave = clients["dave"].submit(spec=short, pacing="fast", priority=0)["campaign_id"]
            time.sleep(5.0)
            submitted = {"alice": [], "bob": [], "carol": []}
            for name, count, priority in (("alice", 20, 50), ("bob", 5, 50), ("carol", 5, 80)):
                for _ in range(count):
                    submitted[name].append(clients[name].submit(
                        spec=short, pacing="fast", priority=priority)["campaign_id"])
            self.assertGreater(clients["bob"].get(submitted["bob"][0])["queue_position"], 0)
            every = [first, dave] + submitted["alice"] + submitted["bob"] + submitted["carol"]
            self.assertEqual(len(every), 32)
            for cid in every:
                self.assertEqual(clients["admin"].wait(cid)["state"], "finished", cid)
            started = {cid: clients["admin"].get(cid)["started_unix_s"] for cid in every}
            order = sorted(every[1:], key=lambda cid: started[cid])
            # THEN the aged priority-0 campaign runs first; carol's priority 80 before alice's;
            # bob's first does not wait behind alice's twenty (fair share); each ran once
            self.assertEqual(order[0], dave)
            self.assertLess(order.index(submitted["carol"][0]), order.index(submitted["alice"][0]))
            self.assertLess(order.index(submitted["bob"][0]), order.index(submitted["alice"][2]))
            runs = [c["request_id"] for c in self.rigs["rig-a"].cli_json(
                "campaign", "list", "--limit", "100")["campaigns"] if c["request_id"].startswith("lab-")]
            self.assertEqual(sorted(runs), sorted(cid + "#0" for cid in every))
        finally:
            for c in clients.values():
                c.close()


if __name__ == "__main__":
    unittest.main()
