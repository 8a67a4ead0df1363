"""Failure paths of the rig server for real: storage faults injected under SQLite (a VFS shim the
server enables with --storage-fault-file), platform faults injected under the twin
(--inject-platform-fault) driving the watchdog through the whole stack, and the campaign's
interrupt policy across kill -9 and SIGTERM."""
import os
import sqlite3
import tempfile
import time
import unittest

from harness import SHORT_SPEC, Server, wait_for
from conelab_client import RigError

MULTI_SPEC = dict(SHORT_SPEC, points=SHORT_SPEC["points"] * 40)


class StorageFaultTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.db = os.path.join(self.dir.name, "rig.db")
        self.trigger = os.path.join(self.dir.name, "storage.fault")
        self.server = Server(self.db, args=["--storage-fault-file", self.trigger])

    def tearDown(self):
        if os.path.exists(self.trigger):
            os.unlink(self.trigger)
        self.server.stop()
        self.dir.cleanup()

    def inject(self, kind):
        with open(self.trigger, "w") as f:
            f.write(kind + "\n")

    def check_fault(self, kind):
        rig = self.server.client
        cid = rig.submit(spec=MULTI_SPEC)
        wait_for(lambda: rig.get(cid)["runs_done"] >= 2, what="two runs")
        self.inject(kind)
        # The campaign fails with a clear state and message, the server keeps serving.
        failed = wait_for(lambda: (lambda c: c if c["state"] == "failed" else None)(rig.get(cid)),
                          what="the campaign to fail")
        self.assertIn("storing point", failed["message"])
        info = rig.info()
        self.assertIn("storage", info["storage_error"])
        self.assertEqual(len(rig.list()), 1)
        self.assertTrue(rig.results(cid))  # the runs stored before the fault are readable
        with self.assertRaises(RigError) as e:
            rig.submit(spec=SHORT_SPEC)
        self.assertEqual(e.exception.code, "UNAVAILABLE")
        self.assertIn("storage", str(e.exception))
        # While the disk is broken the latched error survives a reset.
        if kind == "ioerr":
            self.assertIn("storage_error", rig.reset_faults())
        # The disk recovers and an operator resets: the failed state reaches the database, new
        # campaigns run.
        os.unlink(self.trigger)
        time.sleep(0.6)
        self.assertIn("storage_error", rig.info())  # latched until reset
        self.assertNotIn("storage_error", rig.reset_faults())
        ok = rig.submit(spec=SHORT_SPEC)
        self.assertEqual(rig.wait(ok)["state"], "finished")
        db = sqlite3.connect(self.db)
        self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
        state, message, done = db.execute(
            "SELECT state, message, runs_done FROM campaigns WHERE campaign_id = ?",
            (cid,)).fetchone()
        self.assertEqual(state, "CAMPAIGN_STATE_FAILED")
        self.assertIn("storing point", message)
        # No half-written run: every stored run has its results and traces, and the count
        # matches the campaign's progress.
        runs = db.execute("SELECT count(*) FROM runs WHERE campaign_id = ?", (cid,)).fetchone()[0]
        self.assertEqual(runs, done)
        orphans = db.execute(
            "SELECT count(*) FROM axis_results a WHERE a.campaign_id = ? AND NOT EXISTS (SELECT 1 "
            "FROM runs r WHERE (r.campaign_id, r.point_index, r.replicate) = "
            "(a.campaign_id, a.point_index, a.replicate))", (cid,)).fetchone()[0]
        self.assertEqual(orphans, 0)
        db.close()

    def test_io_error_fails_the_campaign_and_the_server_keeps_serving(self):
        self.check_fault("ioerr")

    def test_disk_full_fails_the_campaign_and_the_server_keeps_serving(self):
        self.check_fault("full")


class PlatformFaultTest(unittest.TestCase):
    """Each watchdog path through the server: the run is aborted naming the fault, the rig
    latches it (rig info, queue held) until ResetFaults."""

    def test_each_platform_fault_aborts_latches_and_resets(self):
        cases = {"leg-offset@1.5": "tracking error", "read-failure@1.5": "measurements lost",
                 "frozen@1.5": "stopped arriving", "corrupt@1.5": "watchdog"}
        for fault, message in cases.items():
            with self.subTest(fault=fault), tempfile.TemporaryDirectory() as d:
                server = Server(os.path.join(d, "rig.db"), args=["--inject-platform-fault", fault])
                try:
                    rig = server.client
                    cid = rig.submit(spec=SHORT_SPEC)
                    final = rig.wait(cid)
                    self.assertEqual(final["state"], "failed")
                    self.assertIn("watchdog", final["message"])
                    self.assertIn(message, final["message"])
                    self.assertIn("ramped home", final["message"])
                    self.assertIn(message, rig.info()["fault"])
                    held = rig.submit(spec=SHORT_SPEC)
                    time.sleep(1.0)
                    self.assertEqual(rig.get(held)["state"], "queued")
                    self.assertNotIn("fault", rig.reset_faults())
                    # The platform still has its fault: the held campaign runs and is stopped too.
                    self.assertEqual(rig.wait(held)["state"], "failed")
                finally:
                    server.stop()


class SlowWatcherTest(unittest.TestCase):
    """A watcher that stops reading is cut off after max_watch_backlog events (its HTTP/2 window
    made small so that the server's writes block); a reading watcher gets every event."""

    def test_a_slow_watcher_is_dropped_a_reading_one_is_not(self):
        import grpc
        from conelab.v1 import rig_service_pb2, rig_service_pb2_grpc
        with tempfile.TemporaryDirectory() as d:
            config = os.path.join(d, "rigd.json")
            with open(config, "w") as f:
                # The backlog cut-off alone (the write deadline has its own test, test_hostile).
                f.write('{"limits": {"max_watch_backlog": 10, "watch_write_timeout_s": 3600}}')
            server = Server(os.path.join(d, "rig.db"), args=["--config", config])
            try:
                cid = server.client.submit(spec=dict(SHORT_SPEC, points=SHORT_SPEC["points"] * 120))
                channel = grpc.insecure_channel(server.target, options=[
                    ("grpc.http2.lookahead_bytes", 1024), ("grpc.http2.bdp_probe", 0)])
                stub = rig_service_pb2_grpc.RigServiceStub(channel)
                slow = stub.WatchCampaign(rig_service_pb2.WatchCampaignRequest(campaign_id=cid))
                self.assertEqual(next(slow).WhichOneof("event"), "snapshot")
                reader = list(server.client.watch(cid))  # reads as the events come
                self.assertEqual(reader[-1]["kind"], "campaign_finished")
                self.assertEqual(sum(e["kind"] == "point_finished" for e in reader), 120)
                received = 0
                with self.assertRaises(grpc.RpcError) as e:
                    for _ in slow:
                        received += 1
                self.assertEqual(e.exception.code(), grpc.StatusCode.RESOURCE_EXHAUSTED)
                self.assertIn("fell 10 events behind", e.exception.details())
                self.assertLess(received, 100)
                channel.close()
            finally:
                server.stop()


class InterruptPolicyTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.db = os.path.join(self.dir.name, "rig.db")

    def tearDown(self):
        self.dir.cleanup()

    def run_and_interrupt(self, policy, how):
        server = Server(self.db, pacing="realtime")
        spec = dict(SHORT_SPEC, points=SHORT_SPEC["points"] * 3, on_interrupt=policy)
        cid = server.client.submit(spec=spec)
        wait_for(lambda: server.client.get(cid)["runs_done"] >= 1, what="a finished run")
        if how == "kill":
            server.kill()
        else:
            self.assertEqual(server.stop(), 0)
        return cid

    def test_mark_interrupted_after_kill_and_after_stop(self):
        for how in ("kill", "stop"):
            with self.subTest(how=how):
                cid = self.run_and_interrupt("INTERRUPT_POLICY_MARK_INTERRUPTED", how)
                server = Server(self.db)
                try:
                    c = server.client.get(cid)
                    self.assertEqual(c["state"], "interrupted")
                    self.assertGreaterEqual(c["runs_done"], 1)
                    self.assertIn("not to resume", c["message"])
                    time.sleep(0.5)
                    self.assertEqual(server.client.get(cid)["state"], "interrupted")
                    self.assertEqual(len(server.client.results(cid)), 1)
                    self.assertEqual(server.cli_json("campaign", "list", "--state",
                                                     "interrupted")["campaigns"][0]["campaign_id"],
                                     cid)
                finally:
                    server.stop()

    def test_resume_is_the_default(self):
        cid = self.run_and_interrupt("INTERRUPT_POLICY_RESUME", "kill")
        server = Server(self.db)
        try:
            final = server.client.wait(cid)
            self.assertEqual((final["state"], final["runs_done"]), ("finished", 3))
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main()
