"""conelab-rigd and conelab-labd as services an operator runs: systemd readiness (sd_notify on
$NOTIFY_SOCKET once the port is bound), the log (levels, one line per campaign and point
transition, refusals with their code, gRPC's own messages routed into it, never a token) and
--log-level."""
import json
import os
import re
import signal
import socket
import subprocess
import tempfile
import time
import unittest

from harness import BIN, DOMAIN, RIGD, SHORT_SPEC, Server, new_token, wait_for
from test_security import make_pki

from conelab_client import RigClient, RigError

LABD = os.environ["CONELAB_LABD"]
# Our line: "2026-12-23T15:40:02.125Z conelab-rigd info message".
LINE = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z conelab-(rigd|labd) "
                  r"(debug|info|warning|error|critical) ")
# gRPC's own format when it logs by itself: "E1215 10:32:01.123456 ... chttp2_transport.cc:…]".
RAW_GRPC = re.compile(r"^[EWID]\d{4} \d\d:\d\d:\d\d\.\d+")


class NotifySocket:
    """A unix datagram socket standing in for systemd's $NOTIFY_SOCKET."""

    def __init__(self, d):
        self.path = os.path.join(d, "notify.sock")
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.sock.bind(self.path)
        self.sock.settimeout(30)

    def close(self):
        self.sock.close()

    def receive(self):
        return dict(line.split("=", 1) for line in self.sock.recv(4096).decode().splitlines())


def log_lines(text):
    return [line for line in text.splitlines() if line]


class ReadinessTest(unittest.TestCase):
    def run_until_ready(self, command, when_ready):
        """Starts `command` with a NOTIFY_SOCKET; at READY=1 calls when_ready(first stdout line,
        the READY message); then SIGTERM must bring STOPPING=1 and exit 0."""
        with tempfile.TemporaryDirectory() as d:
            notify = NotifySocket(d)
            proc = subprocess.Popen([part.replace("{dir}", d) for part in command],
                                    env=dict(os.environ, NOTIFY_SOCKET=notify.path), stdout=subprocess.PIPE,
                                    stderr=subprocess.DEVNULL, text=True)
            try:
                first = proc.stdout.readline()
                ready = notify.receive()
                self.assertEqual(ready.get("READY"), "1")
                when_ready(first, ready)
                proc.send_signal(signal.SIGTERM)
                self.assertEqual(notify.receive().get("STOPPING"), "1")
                self.assertEqual(proc.wait(timeout=30), 0)
            finally:
                if proc.poll() is None:
                    proc.kill()
                proc.stdout.close()
                notify.close()

    def test_rigd_is_ready_once_it_serves_and_says_when_it_stops(self):
        def serves(first, ready):
            # GIVEN the READY=1 message THEN the server answers at once (the port is bound and
            # the service runs).
            target = first.split()[-1]
            self.assertIn(target.split(":")[1], ready.get("STATUS", ""))
            with RigClient(target, timeout_s=5) as rig:
                self.assertEqual(rig.info()["rig_id"], "rig-ready")
        self.run_until_ready([RIGD, "--listen", "127.0.0.1:0", "--db", "{dir}/x.db", "--plaintext", "--pacing",
                              "fast", "--dds-domain", DOMAIN, "--rig-id", "rig-ready"], serves)

    def test_labd_is_ready_once_it_serves(self):
        def serves(first, ready):
            port = first.split(":")[-1].strip()
            self.assertIn(port, ready.get("STATUS", ""))
            socket.create_connection(("127.0.0.1", int(port)), timeout=5).close()
        self.run_until_ready([LABD, "--listen", "127.0.0.1:0", "--db", "{dir}/lab.db", "--plaintext",
                              "--no-heartbeats"], serves)


class LogTest(unittest.TestCase):
    def test_a_campaign_leaves_one_line_per_transition(self):
        with tempfile.TemporaryDirectory() as d:
            server = Server(os.path.join(d, "x.db"))
            try:
                spec = dict(SHORT_SPEC, replicates=2)
                spec["points"] = [dict(SHORT_SPEC["points"][0]), dict(SHORT_SPEC["points"][0], freq_hz=1.0)]
                cid = server.client.submit(spec=spec)
                self.assertEqual(server.client.wait(cid)["state"], "finished")
                with self.assertRaises(RigError):
                    server.client.get("cmp-no-such-campaign")
                log = log_lines(server.stderr())
            finally:
                server.stop()
            for line in log:
                self.assertRegex(line, LINE)
            mine = [line.split(" ", 3)[3] for line in log if cid in line]
            # queued, running, 2 points x 2 replicates started and finished, finished.
            self.assertEqual(mine[0], f"campaign {cid} queued by anonymous")
            self.assertEqual(mine[1], f"campaign {cid} running")
            runs = [(p, r) for p in (0, 1) for r in (0, 1)]
            started = [m for m in mine if " started " in m]
            finished_runs = [m for m in mine if re.search(r"replicate \d finished", m)]
            self.assertEqual(started, [f"campaign {cid} point {p} replicate {r} started ({2 * p + r} of 4 runs done)"
                                       for p, r in runs])
            self.assertEqual(len(finished_runs), 4)
            for m in finished_runs:
                self.assertRegex(m, r"roll S -?\d+\.\d{3} dB phase -?\d+\.\d{2} deg, pitch S ")
            self.assertEqual(mine[-1], f"campaign {cid} finished (4 of 4 runs done)")
            self.assertEqual(len(mine), 2 + 4 + 4 + 1)
            refusal = [line for line in log if "refused /conelab.v1.RigService/GetCampaign NOT_FOUND" in line]
            self.assertEqual(len(refusal), 1, log)
            self.assertIn(" info ", refusal[0])
            startup = [line for line in log if "conelab-rigd " in line.split(" ", 3)[3][:13]]
            self.assertEqual(len(startup), 1, log)
            self.assertIn("rig rig-test", startup[0])
            self.assertIn("db " + os.path.join(d, "x.db"), startup[0])

    def test_log_level_warn_keeps_only_warnings_and_errors(self):
        with tempfile.TemporaryDirectory() as d:
            server = Server(os.path.join(d, "x.db"), args=("--log-level", "warn"))
            try:
                cid = server.client.submit(spec=SHORT_SPEC)
                server.client.wait(cid)
                log = log_lines(server.stderr())
            finally:
                server.stop()
            # Without tokens the development-mode warning is the one line.
            self.assertEqual(len(log), 1, log)
            self.assertIn(" warning no tokens configured", log[0])

    def test_an_unknown_log_level_is_refused(self):
        for program in (RIGD, LABD):
            with tempfile.TemporaryDirectory() as d:
                r = subprocess.run([program, "--log-level", "loud", "--db", os.path.join(d, "x.db")],
                                   capture_output=True, text=True, timeout=30)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn("--log-level must be one of debug, info, warn, error, off, got 'loud'",
                              r.stderr)

    def test_grpc_messages_come_through_the_log_and_tokens_never_do(self):
        with tempfile.TemporaryDirectory() as d:
            make_pki(d)
            token, entry = new_token("ops", "operator")
            config = os.path.join(d, "rigd.json")
            with open(config, "w") as f:
                json.dump({"tokens": [entry]}, f)
            server = Server(os.path.join(d, "x.db"), plaintext=False,
                            args=("--config", config, "--tls-cert", os.path.join(d, "server.crt"),
                                  "--tls-key", os.path.join(d, "server.key")),
                            client_kwargs={"token": token, "ca_file": os.path.join(d, "ca.crt")})
            try:
                # WHEN a client speaks plaintext HTTP/2 to the TLS port, gRPC reports the failed
                # handshake: THEN in our log, at error, not as its own raw line.
                port = int(server.target.split(":")[1])
                with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
                    s.sendall(b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes(64))
                    try:
                        s.recv(100)
                    except OSError:
                        pass
                wait_for(lambda: "Handshake failed" in server.stderr(), 10, "gRPC's handshake error")
                log = log_lines(server.stderr())
            finally:
                server.stop()
            handshake = [line for line in log if "Handshake failed" in line]
            self.assertRegex(handshake[0], LINE)
            self.assertIn(" error grpc: ", handshake[0])
            for line in log:
                self.assertNotRegex(line, RAW_GRPC)
                self.assertNotIn(token, line)
                self.assertNotIn(entry["sha256_hex"], line)
            self.assertTrue(any("tokens [ops (operator)]" in line for line in log), log)


if __name__ == "__main__":
    unittest.main()
