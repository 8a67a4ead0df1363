"""conelab-rigd's dashboard for real: `--http 127.0.0.1:0` next to the gRPC port, the pages and
their JSON under /api/ fetched over loopback HTTP. Every /api answer is the RigService's own
(through the in-process channel), so it is checked against the gRPC client's for the same
campaign, and every role check against the tokens of the gRPC service.

Run by CTest with CONELAB_BIN, CONELAB_RIGD, CONELAB_PYTHONPATH and CONELAB_DDS_DOMAIN set.
"""
import json
import math
import os
import sqlite3
import subprocess
import tempfile
import time
import unittest
import urllib.error
import urllib.parse
import urllib.request

from harness import BIN, RIGD, DOMAIN, new_token  # noqa: E402

LABD = os.environ["CONELAB_LABD"]
from conelab_client import RigClient  # noqa: E402


class Dashboard:
    """conelab-rigd with --http on ephemeral loopback ports."""

    def __init__(self, db, args=()):
        self.log = tempfile.TemporaryFile("w+")
        self.proc = subprocess.Popen(
            [RIGD, "--listen", "127.0.0.1:0", "--db", db, "--dds-domain", DOMAIN, "--pacing", "fast",
             "--rig-id", "rig-web", "--http", "127.0.0.1:0", *args],
            stdout=subprocess.PIPE, stderr=self.log, text=True)
        first, second = self.proc.stdout.readline(), self.proc.stdout.readline()
        assert first.startswith("listening on 127.0.0.1:"), first + self.stderr()
        assert second.startswith("http listening on 127.0.0.1:"), second + self.stderr()
        self.target = first.split()[-1]
        self.http = "http://" + second.split()[-1]

    def stderr(self):
        self.log.seek(0)
        return self.log.read()

    def get(self, path, token=None, method="GET"):
        """(HTTP status, content type, body) of a request."""
        request = urllib.request.Request(self.http + path, method=method,
                                         data=b"" if method == "POST" else None)
        if token:
            request.add_header("Authorization", "Bearer " + token)
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return r.status, r.headers.get("Content-Type"), r.read().decode()
        except urllib.error.HTTPError as e:
            return e.code, e.headers.get("Content-Type"), e.read().decode()

    def api(self, path, token=None, method="GET"):
        status, kind, body = self.get("/api" + path, token, method)
        assert kind.startswith("application/json"), kind
        return status, json.loads(body)

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=30)
        self.proc.stdout.close()
        self.log.close()


class DashboardTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.server = None

    def tearDown(self):
        if self.server is not None:
            self.server.stop()
        self.dir.cleanup()

    def test_the_pages_and_the_api_are_the_services_answers(self):
        self.server = server = Dashboard(os.path.join(self.dir.name, "web.db"), ("--plaintext",))
        rig = RigClient(server.target)
        cid = rig.submit(preset="paper-classical", freqs=[0.5, 2, 4], replicates=2)
        self.assertEqual(rig.wait(cid)["state"], "finished")
        # The pages: one HTML page (the script routes), its script, style and the pinned plotting
        # library, served from the binary
        for page in ("/", "/campaigns", "/campaigns/" + cid):
            status, kind, body = server.get(page)
            self.assertEqual((status, kind), (200, "text/html; charset=utf-8"), page)
            self.assertIn('<script src="/static/uPlot.iife.min.js">', body)
        for name, kind in (("app.js", "text/javascript"), ("style.css", "text/css"),
                           ("uPlot.iife.min.js", "text/javascript"), ("uPlot.min.css", "text/css")):
            status, got, body = server.get("/static/" + name)
            self.assertEqual(status, 200, name)
            self.assertTrue(got.startswith(kind), got)
        with open(os.path.join(os.path.dirname(__file__), "..", "..", "server", "web", "vendor",
                               "uPlot.iife.min.js"), encoding="utf-8") as f:
            self.assertEqual(server.get("/static/uPlot.iife.min.js")[2], f.read())
        # /api: the RigService's answers, as the gRPC client has them
        status, info = server.api("/rig")
        self.assertEqual((status, info["rig_id"], info["backend"]), (200, "rig-web", "twin"))
        status, listed = server.api("/campaigns?state=finished&page_size=5")
        self.assertEqual(status, 200)
        self.assertEqual([c["campaign_id"] for c in listed["campaigns"]], [cid])
        self.assertEqual(server.api("/campaigns?state=queued")[1]["campaigns"], [])
        status, shown = server.api("/campaigns/" + cid)
        self.assertEqual((shown["state"], shown["runs_done"], shown["runs_total"]),
                         ("CAMPAIGN_STATE_FINISHED", 6, 6))
        status, results = server.api("/campaigns/" + cid + "/results")
        self.assertEqual(status, 200)
        local = json.loads(subprocess.run(
            [BIN, "campaign", "results", "--server", server.target, cid, "--json"],
            capture_output=True, text=True, check=True).stdout)
        self.assertEqual(len(results["points"]), len(local["points"]))
        for api_point, cli_point in zip(results["points"], local["points"]):
            self.assertEqual(api_point["freq_hz"], cli_point["freq_hz"])
            for s in api_point["stats"]:
                mine = cli_point["axes"][s["axis"]]
                # The same double, printed by two JSON writers
                self.assertEqual(s["sensitivity_db"], mine["sensitivity_db"])
                self.assertEqual(s["phase_deg"], mine["phase_deg"])
                self.assertEqual(s["relative_drift_u_pct_s"], mine["relative_drift_u_pct_s"])
        # Errors name the code and the field, with the HTTP status of the gRPC code
        self.assertEqual(server.api("/campaigns/cmp-nope"), (404, {
            "error": "NOT_FOUND", "message": "campaign 'cmp-nope' not found"}))
        status, bad = server.api("/campaigns?state=bogus")
        self.assertEqual((status, bad["error"]), (400, "INVALID_ARGUMENT"))
        self.assertIn("got 'bogus'", bad["message"])
        self.assertEqual(server.api("/campaigns?page_size=0")[0], 400)
        status, ended = server.api("/campaigns/" + cid + "/cancel", method="POST")
        self.assertEqual((status, ended["error"]), (409, "FAILED_PRECONDITION"))
        self.assertEqual(server.api("/nothing/here")[0], 404)

    def test_the_pages_figures_are_the_public_sql_views(self):
        # GIVEN a finished cone + turntable campaign on a rig with a device serial
        db = os.path.join(self.dir.name, "views.db")
        self.server = server = Dashboard(db, ("--plaintext", "--device-serial", "SN-0042"))
        rig = RigClient(server.target)
        spec = {"name": "views", "replicates": 2, "points": [
            {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 3, "periods": 2, "settle_s": 1},
            {"motion": "MOTION_TURNTABLE", "axis": "SWING_AXIS_ROLL", "freq_hz": 1.0, "cone_angle_deg": 3,
             "periods": 2, "settle_s": 1},
            {"motion": "MOTION_CLASSICAL", "freq_hz": 2.0, "cone_angle_deg": 3, "periods": 2, "settle_s": 1,
             "device": "ideal"}]}
        path = os.path.join(self.dir.name, "views.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        cid = json.loads(subprocess.run([BIN, "campaign", "submit", "--spec", path, "--server", server.target,
                                         "--json"], capture_output=True, text=True, check=True).stdout)["campaign_id"]
        self.assertEqual(rig.wait(cid)["state"], "finished")
        self.assertEqual(server.api("/campaigns/" + cid)[1]["device_serial"], "SN-0042")
        results = server.api("/campaigns/" + cid + "/results")[1]
        # THEN the view, read with Python's own sqlite3, holds the API's numbers exactly
        conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        conn.row_factory = sqlite3.Row
        summary = {(r["point_index"], r["axis"]): dict(r) for r in conn.execute(
            "SELECT * FROM point_summary WHERE campaign_id = ?", (cid,))}
        expected = {}
        for p in results["points"]:
            for st in p["stats"]:
                expected[(p.get("point_index", 0), st["axis"])] = st
        self.assertEqual(set(summary), set(expected))
        for key, st in expected.items():
            row = summary[key]
            self.assertEqual(row["device_serial"], "SN-0042")
            # Each point's own device profile, else the campaign's (the default here)
            self.assertEqual(row["device"], "ideal" if key[0] == 2 else "bw-vg500", key)
            self.assertEqual(row["replicates"], 2)
            for column, value in (("sensitivity_db", st["sensitivity_db"]),
                                  ("sensitivity_u_db", st["sensitivity_u_db"]),
                                  ("sensitivity_expanded_u_db", st["uncertainty"]["sensitivity_db"]["expanded"]),
                                  ("sensitivity_k", st["uncertainty"]["sensitivity_db"]["coverage_factor"]),
                                  ("phase_deg", st["phase_deg"]),
                                  ("relative_drift_pct_s", st["relative_drift_pct_s"]),
                                  ("relative_drift_expanded_u_pct_s",
                                   st["uncertainty"]["relative_drift_pct_s"]["expanded"]),
                                  ("tilt_offset_deg", st.get("tilt_offset_deg", 0.0)),
                                  ("axis_freq_hz", st["freq_hz"])):
                self.assertEqual(row[column], value, (key, column))
        # The long format: a row per quantity; the dashboard's /figures is that view, row for row
        sql_rows = [dict(r) for r in conn.execute(
            "SELECT * FROM point_figures WHERE campaign_id = ? ORDER BY point_index, axis DESC, quantity", (cid,))]
        self.assertEqual(len(sql_rows), 4 * len(expected))
        status, figures = server.api("/campaigns/" + cid + "/figures")
        self.assertEqual(status, 200)
        self.assertEqual(figures["figures"], sql_rows)
        # device_trends: the finished campaign under its serial; /api/devices and /api/trends read it
        trend_rows = [dict(r) for r in conn.execute(
            "SELECT * FROM device_trends WHERE device_serial = 'SN-0042' AND quantity = 'sensitivity' "
            "ORDER BY finished_unix_s, campaign_id, point_index, axis DESC, quantity")]
        conn.close()
        self.assertEqual(len(trend_rows), len(expected))
        self.assertEqual(server.api("/trends?device_serial=SN-0042&quantity=sensitivity")[1]["trends"], trend_rows)
        devices = server.api("/devices")[1]["devices"]
        self.assertEqual([(d["device_serial"], d["device"], d["campaigns"]) for d in devices],
                         [("SN-0042", "bw-vg500", 1), ("SN-0042", "ideal", 1)])
        self.assertEqual(server.api("/trends?device_serial=nobody")[1]["trends"], [])
        status, bad = server.api("/trends")
        self.assertEqual((status, bad["error"]), (400, "INVALID_ARGUMENT"))
        status, bad = server.api("/trends?device_serial=SN-0042&quantity=mass")
        self.assertEqual(status, 400)
        self.assertIn("got 'mass'", bad["message"])
        self.assertEqual(server.api("/campaigns/cmp-nope/figures"), (404, {
            "error": "NOT_FOUND", "message": "campaign 'cmp-nope' not found"}))
        for page in ("/compare", "/trend"):
            self.assertEqual(server.get(page)[0], 200, page)
        # `conelab campaign trace`: a run's stored trace as CSV (names with units) or JSON, the
        # same numbers as the API's (Python's client), to the last bit
        for source, stream in (("platform", "platform"), ("device", "tilt")):
            api_trace = rig.trace(cid, 0, replicate=1, stream=stream)
            csv_out = subprocess.run([BIN, "campaign", "trace", cid, "--point", "0", "--replicate", "1",
                                      "--source", source, "--server", server.target],
                                     capture_output=True, text=True, check=True).stdout.splitlines()
            self.assertEqual(csv_out[0].split(","), api_trace["columns"])
            self.assertIn("t_s", api_trace["columns"])
            self.assertEqual([[float(v) for v in line.split(",")] for line in csv_out[1:]], api_trace["rows"])
            as_json = json.loads(subprocess.run([BIN, "campaign", "trace", cid, "--point", "0", "--replicate", "1",
                                                 "--source", source, "--format", "json", "--server", server.target],
                                                capture_output=True, text=True, check=True).stdout)
            self.assertEqual((as_json["columns"], as_json["rows"]), (api_trace["columns"], api_trace["rows"]))
        as_flag = json.loads(subprocess.run([BIN, "campaign", "trace", cid, "--point", "0", "--json",
                                             "--server", server.target], capture_output=True, text=True,
                                            check=True).stdout)
        self.assertEqual(as_flag["rows"], rig.trace(cid, 0)["rows"])
        bad = subprocess.run([BIN, "campaign", "trace", cid, "--point", "9", "--server", server.target],
                             capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2, bad.stderr)

    def live_events(self, server, seconds, query="", token=None, until=None):
        """The data events of /api/live read for `seconds` (or until `until(event)`), with the
        time each arrived."""
        request = urllib.request.Request(server.http + "/api/live" + query)
        if token:
            request.add_header("Authorization", "Bearer " + token)
        events = []
        deadline = time.time() + seconds
        with urllib.request.urlopen(request, timeout=30) as r:
            self.assertTrue(r.headers.get("Content-Type").startswith("text/event-stream"))
            self.assertIsNone(r.headers.get("Content-Encoding"))
            while time.time() < deadline:
                line = r.readline().decode()
                if line.startswith("data: "):
                    events.append((time.time(), json.loads(line[6:])))
                    if until is not None and until(events[-1][1]):
                        break
        return events

    def test_the_live_view_is_the_dds_streams_decimated(self):
        # GIVEN a rig running a 3 deg cone at 1 Hz in realtime pacing
        self.server = server = Dashboard(os.path.join(self.dir.name, "live.db"), ("--plaintext",))
        spec = {"name": "live", "points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 3,
                                            "periods": 2, "settle_s": 12}]}
        path = os.path.join(self.dir.name, "live.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        cid = json.loads(subprocess.run([BIN, "campaign", "submit", "--spec", path, "--pacing", "realtime",
                                         "--server", server.target, "--json"],
                                        capture_output=True, text=True, check=True).stdout)["campaign_id"]
        # WHEN a browser's stream is read at max_hz 5 once the cone holds (after its ramp-in)
        self.live_events(server, 30, "?max_hz=5", until=lambda e: e["rigs"] and e["rigs"][0]["pose_t_s"] > 6)
        events = self.live_events(server, 3, "?max_hz=5&rig_id=rig-web")
        # THEN about 5 events a second, each the running campaign's latest samples
        self.assertGreaterEqual(len(events), 12)
        self.assertLessEqual(len(events), 17)
        gaps = [b[0] - a[0] for a, b in zip(events, events[1:])]
        self.assertGreaterEqual(min(gaps), 0.15)  # never above max_hz (0.2 s, less the read's jitter)
        for _, e in events:
            self.assertEqual(len(e["rigs"]), 1)
            live = e["rigs"][0]
            self.assertEqual((live["rig_id"], live["campaign_id"], live["point_index"]), ("rig-web", cid, 0))
            self.assertLess(live["age_s"], 1.0)
            self.assertEqual(len(live["legs_measured_m"]), 6)
            # The classical cone's commanded tilt is its half-angle at every instant (R = Rz Ry Rx:
            # cos tilt = cos roll cos pitch)
            roll, pitch = (math.radians(v) for v in live["commanded_rpy_deg"][:2])
            self.assertAlmostEqual(math.degrees(math.acos(math.cos(roll) * math.cos(pitch))), 3.0, places=4)
            # ... and the platform follows it within a fraction of a degree
            roll, pitch = (math.radians(v) for v in live["actual_rpy_deg"][:2])
            self.assertAlmostEqual(math.degrees(math.acos(math.cos(roll) * math.cos(pitch))), 3.0, delta=0.3)
        counts = [e["rigs"][0]["pose_samples"] for _, e in events]
        self.assertEqual(counts, sorted(counts))
        self.assertGreater(counts[-1], counts[0])
        # Bad input and the bound on streams: max_hz out of range; a fifth stream at once
        for bad in ("0", "21", "fast"):
            status, body = server.api("/live?max_hz=" + bad)
            self.assertEqual((status, body["error"]), (400, "INVALID_ARGUMENT"), bad)
        def open_live():
            """A live stream, once the server has noticed the ones closed before (on its next
            write to them)."""
            deadline = time.time() + 10
            while True:
                try:
                    return urllib.request.urlopen(server.http + "/api/live", timeout=30)
                except urllib.error.HTTPError as e:
                    if e.code != 429 or time.time() > deadline:
                        raise
                    time.sleep(0.2)
        held = [open_live() for _ in range(4)]
        try:
            status, body = server.api("/live")
            self.assertEqual((status, body["error"]), (429, "RESOURCE_EXHAUSTED"))
        finally:
            for r in held:
                r.close()
        # A closed stream frees its place (the server notices on its next write)
        def live_status():
            try:
                with urllib.request.urlopen(server.http + "/api/live", timeout=30) as r:
                    return r.status
            except urllib.error.HTTPError as e:
                return e.code
        deadline = time.time() + 10
        status = live_status()
        while status != 200 and time.time() < deadline:
            time.sleep(0.2)
            status = live_status()
        self.assertEqual(status, 200)
        # `conelab stream --list` / `--rate` (as ros2 topic list / hz) see the same streams: pose
        # and legs at the 1 kHz servo rate, tilt at the device's 100 Hz, the 1 Hz heartbeat
        survey = json.loads(subprocess.run(
            [BIN, "stream", "--list", "--dds-domain", DOMAIN, "--timeout", "2", "--json"],
            capture_output=True, text=True, check=True, timeout=60).stdout)
        rates = {t["topic"]: {r["rig_id"]: r["rate_hz"] for r in t["rigs"]} for t in survey["topics"]}
        self.assertGreater(rates["conelab_pose"]["rig-web"], 800)
        self.assertLess(rates["conelab_pose"]["rig-web"], 1200)
        self.assertGreater(rates["conelab_tilt"]["rig-web"], 80)
        self.assertLess(rates["conelab_tilt"]["rig-web"], 120)
        self.assertIn("rig-web", rates["conelab_status"])
        self.assertEqual(rates["conelab_imu"], {})  # off unless rigd --raw-imu on
        rate = json.loads(subprocess.run(
            [BIN, "stream", "--rate", "--topic", "legs", "--dds-domain", DOMAIN, "--timeout", "1", "--json"],
            capture_output=True, text=True, check=True, timeout=60).stdout)
        self.assertEqual([t["topic"] for t in rate["topics"]], ["conelab_legs"])
        self.assertGreater(rate["topics"][0]["rate_hz"], 800)
        # A stream says why it stopped: its count reached (exit 0), or the timeout first (exit 1)
        done = subprocess.run([BIN, "stream", "--topic", "tilt", "--count", "5", "--dds-domain", DOMAIN,
                               "--timeout", "10"], capture_output=True, text=True, timeout=60)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertEqual(len(done.stdout.splitlines()), 5)
        self.assertIn("5 samples (--count reached)", done.stderr)
        short = subprocess.run([BIN, "stream", "--topic", "imu", "--count", "5", "--dds-domain", DOMAIN,
                                "--timeout", "0.5"], capture_output=True, text=True, timeout=60)
        self.assertEqual(short.returncode, 1)
        self.assertIn("0 of 5 samples within the 0.5 s timeout", short.stderr)
        subprocess.run([BIN, "campaign", "cancel", cid, "--server", server.target], capture_output=True)

    def test_roles_are_the_grpc_services(self):
        viewer, viewer_entry = new_token("vera", "viewer")
        operator, operator_entry = new_token("otto", "operator")
        config = os.path.join(self.dir.name, "rigd.json")
        with open(config, "w") as f:
            json.dump({"plaintext": True, "tokens": [viewer_entry, operator_entry]}, f)
        self.server = server = Dashboard(os.path.join(self.dir.name, "roles.db"), ("--config", config))
        rig = RigClient(server.target, token=operator)
        cid = rig.submit(preset="paper-classical", freqs=[0.5], replicates=1)
        # No token: 401; a viewer may look and not cancel; the operator who submitted may
        self.assertEqual(server.api("/rig")[0], 401)
        self.assertEqual(server.api("/rig", token="not-a-token")[0], 401)
        self.assertEqual(server.api("/rig", token=viewer)[0], 200)
        self.assertEqual(server.api("/campaigns/" + cid, token=viewer)[0], 200)
        status, refused = server.api("/campaigns/" + cid + "/cancel", token=viewer, method="POST")
        self.assertEqual((status, refused["error"]), (403, "PERMISSION_DENIED"))
        status, _ = server.api("/campaigns/" + cid + "/cancel", token=operator, method="POST")
        self.assertIn(status, (200, 409))  # cancelled, or already finished
        # The live view too
        self.assertEqual(server.api("/live")[0], 401)
        self.assertEqual(server.api("/live", token="not-a-token")[0], 401)
        # The views' routes ask the service too: no token, no figures
        self.assertEqual(server.api("/campaigns/" + cid + "/figures")[0], 401)
        self.assertEqual(server.api("/devices", token="not-a-token")[0], 401)
        self.assertEqual(server.api("/campaigns/" + cid + "/figures", token=viewer)[0], 200)
        # The campaigns filters: by submitter (the token's name), device profile and serial, time
        rig.wait(cid)
        other = RigClient(server.target, token=operator).submit(preset="paper-classical", freqs=[0.5],
                                                                replicates=1, device="lowpass:fc=2")
        RigClient(server.target, token=operator).wait(other)
        ids = lambda q: [c["campaign_id"] for c in server.api("/campaigns?" + q, token=viewer)[1]["campaigns"]]
        self.assertEqual(ids("submitter=otto"), [other, cid])
        self.assertEqual(ids("submitter=vera"), [])
        self.assertEqual(ids("device=" + urllib.parse.quote("lowpass:fc=2", safe="")), [other])
        self.assertEqual(ids("device=bw-vg500"), [cid])
        self.assertEqual(ids("device_serial=twin-rig-web"), [other, cid])
        self.assertEqual(ids("device_serial=SN-other"), [])
        shown = server.api("/campaigns/" + other, token=viewer)[1]
        self.assertEqual(ids(f"submitted_after_unix_s={shown['submitted_unix_s']}"), [other])
        self.assertEqual(ids(f"submitted_before_unix_s={shown['submitted_unix_s']}"), [cid])
        self.assertEqual(ids("submitted_after_unix_s=1&submitted_before_unix_s=2"), [])
        status, bad = server.api("/campaigns?submitted_after_unix_s=soon", token=viewer)
        self.assertEqual((status, bad["error"]), (400, "INVALID_ARGUMENT"))
        self.assertEqual([c["campaign_id"] for c in RigClient(server.target, token=viewer).list(device="lowpass:fc=2")],
                         [other])
        listed = json.loads(subprocess.run(
            [BIN, "campaign", "list", "--server", server.target, "--submitter", "otto", "--device", "bw-vg500",
             "--before", "2100-01-01T00:00:00Z", "--json"],
            capture_output=True, text=True, check=True, env={**os.environ, "CONELAB_TOKEN": viewer}).stdout)
        self.assertEqual([c["campaign_id"] for c in listed["campaigns"]], [cid])
        bad = subprocess.run([BIN, "campaign", "list", "--server", server.target, "--after", "tomorrow"],
                             capture_output=True, text=True, env={**os.environ, "CONELAB_TOKEN": viewer})
        self.assertEqual(bad.returncode, 2)
        self.assertIn("--after: a UTC time", bad.stderr)
        # The pages themselves carry no data: they load without a token
        self.assertEqual(server.get("/")[0], 200)

    def test_the_lab_servers_dashboard_answers_with_the_lab_service(self):
        # GIVEN a rig and a lab server over it with --http
        self.server = rig = Dashboard(os.path.join(self.dir.name, "rig.db"), ("--plaintext",))
        labd = subprocess.Popen([LABD, "--listen", "127.0.0.1:0", "--db", os.path.join(self.dir.name, "lab.db"),
                                 "--plaintext", "--poll-interval", "0.1", "--dds-domain", DOMAIN,
                                 "--rig", "rig-web=" + rig.target, "--http", "127.0.0.1:0"],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            target = labd.stdout.readline().split()[-1]
            http = labd.stdout.readline()
            self.assertTrue(http.startswith("http listening on 127.0.0.1:"), http)
            lab = Dashboard.__new__(Dashboard)
            lab.http = "http://" + http.split()[-1]

            def lab_cli(*args):
                return json.loads(subprocess.run([BIN, "lab", *args, "--server", target, "--json"],
                                                 capture_output=True, text=True, check=True).stdout)
            deadline = time.time() + 60
            while time.time() < deadline and lab_cli("rigs")["rigs"][0]["health"] != "good":
                time.sleep(0.2)
            cid = lab_cli("submit", "--preset", "paper-classical", "--freqs", "1,2", "--replicates", "2",
                          "--pacing", "fast")["campaign_id"]
            subprocess.run([BIN, "lab", "wait", cid, "--server", target], check=True, capture_output=True)
            # THEN its /api speaks the LabService: rigs, lab campaigns, the lab's results
            self.assertEqual(lab.api("/server"), (200, {"kind": "lab"}))
            status, rigs = lab.api("/rigs")
            self.assertEqual([(r["rig_id"], r["health"]) for r in rigs["rigs"]], [("rig-web", "good")])
            self.assertEqual([c["campaign_id"] for c in lab.api("/campaigns")[1]["campaigns"]], [cid])
            status, shown = lab.api("/campaigns/" + cid)
            self.assertEqual((shown["state"], shown["points_done"], shown["rig_id"]),
                             ("CAMPAIGN_STATE_FINISHED", 2, "rig-web"))
            results = lab.api("/campaigns/" + cid + "/results")[1]
            mine = lab_cli("results", cid)
            self.assertEqual([p["rig_id"] for p in results["points"]], ["rig-web", "rig-web"])
            for api_point, cli_point in zip(results["points"], mine["points"]):
                for s in api_point["stats"]:
                    self.assertEqual(s["sensitivity_db"], cli_point["axes"][s["axis"]]["sensitivity_db"])
            self.assertEqual(lab.get("/campaigns/" + cid)[0], 200)
            # The lab's pages read its own SQL views: point_figures equals the lab's results
            conn = sqlite3.connect(f"file:{os.path.join(self.dir.name, 'lab.db')}?mode=ro", uri=True)
            conn.row_factory = sqlite3.Row
            sql_rows = [dict(r) for r in conn.execute(
                "SELECT * FROM point_figures WHERE campaign_id = ? ORDER BY point_index, axis DESC, quantity", (cid,))]
            trends = [dict(r) for r in conn.execute("SELECT * FROM device_trends WHERE campaign_id = ?", (cid,))]
            conn.close()
            self.assertEqual(lab.api("/campaigns/" + cid + "/figures")[1]["figures"], sql_rows)
            by_key = {(r["point_index"], r["axis"], r["quantity"]): r for r in sql_rows}
            for p in mine["points"]:
                for axis, st in p["axes"].items():
                    row = by_key[(p["point_index"], axis, "sensitivity")]
                    self.assertEqual(row["value"], st["sensitivity_db"])
                    self.assertEqual(row["expanded_u"], st["uncertainty"]["sensitivity_db"]["expanded"])
                    self.assertEqual(row["device_serial"], "twin-rig-web")
                    self.assertEqual(row["campaign_state"], "finished")
                    self.assertEqual(by_key[(p["point_index"], axis, "phase")]["value"], st["phase_deg"])
            self.assertEqual(len(trends), len(sql_rows))
            self.assertEqual([d["device_serial"] for d in lab.api("/devices")[1]["devices"]], ["twin-rig-web"])
            # The rig's own trends leave out the lab's health checks of it (request ids chk-…)
            conn = sqlite3.connect(f"file:{os.path.join(self.dir.name, 'rig.db')}?mode=ro", uri=True)
            checks = conn.execute("SELECT COUNT(*) FROM campaigns WHERE request_id LIKE 'chk-%' AND "
                                  "state = 'CAMPAIGN_STATE_FINISHED'").fetchone()[0]
            in_trends = conn.execute("SELECT COUNT(*) FROM device_trends WHERE campaign_id IN (SELECT campaign_id "
                                     "FROM campaigns WHERE request_id LIKE 'chk-%')").fetchone()[0]
            figures = conn.execute("SELECT COUNT(*) FROM point_figures WHERE campaign_id IN (SELECT campaign_id "
                                   "FROM campaigns WHERE request_id LIKE 'chk-%')").fetchone()[0]
            conn.close()
            self.assertGreaterEqual(checks, 1)
            self.assertGreater(figures, 0)  # its figures are the rig's, in point_figures
            self.assertEqual(in_trends, 0)
            self.assertEqual(lab.api("/rig")[0], 404)  # a rig server's route, not the lab's
            self.assertEqual(rig.api("/server"), (200, {"kind": "rig"}))
        finally:
            labd.terminate()
            labd.wait(timeout=30)
            labd.stdout.close()

    def test_the_servers_print_their_version(self):
        for binary, name in ((RIGD, "conelab-rigd"), (LABD, "conelab-labd")):
            proc = subprocess.run([binary, "--version"], capture_output=True, text=True, timeout=30)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assertRegex(proc.stdout, r"^%s \d+\.\d+\.\d+\n$" % name)

    def test_a_dashboard_off_loopback_is_refused_at_start(self):
        proc = subprocess.run([RIGD, "--plaintext", "--listen", "127.0.0.1:0", "--db",
                               os.path.join(self.dir.name, "x.db"), "--http", "0.0.0.0:0"],
                              capture_output=True, text=True, timeout=30)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("http_listen 0.0.0.0:0 is not a loopback address", proc.stderr)


if __name__ == "__main__":
    unittest.main()
