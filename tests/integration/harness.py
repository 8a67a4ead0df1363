"""A conelab-rigd process for integration tests: loopback, ephemeral port, its own SQLite file
and DDS domain. Environment (set by CTest): CONELAB_BIN, CONELAB_RIGD, CONELAB_PYTHONPATH,
CONELAB_DDS_DOMAIN."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

BIN = os.environ["CONELAB_BIN"]
RIGD = os.environ["CONELAB_RIGD"]
sys.path.insert(0, os.environ["CONELAB_PYTHONPATH"])
DOMAIN = os.environ.get("CONELAB_DDS_DOMAIN", "61")

from conelab_client import RigClient  # noqa: E402

SHORT_SPEC = {"name": "short", "device": "bw-vg500", "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 2.0, "cone_angle_deg": 3, "periods": 1,
     "settle_s": 0}]}


def wait_for(predicate, timeout_s=30.0, what="condition"):
    """Polls predicate every 50 ms until it returns something true, which it returns."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def new_token(name, role):
    """A new bearer token from `conelab token new`: (token, its config entry)."""
    out = subprocess.run([BIN, "token", "new", "--name", name, "--role", role, "--json"],
                         capture_output=True, text=True, check=True)
    j = json.loads(out.stdout)
    return j["token"], j["entry"]


class Server:
    """conelab-rigd with `args` (default: plaintext loopback). client_kwargs go to RigClient."""

    def __init__(self, db, pacing="fast", args=(), client_kwargs=None, plaintext=True):
        self.db = db
        self.log = tempfile.TemporaryFile("w+")
        command = [RIGD, "--listen", "127.0.0.1:0", "--db", db, "--dds-domain", DOMAIN,
                   "--pacing", pacing, "--rig-id", "rig-test", *args]
        if plaintext:
            command.append("--plaintext")
        self.proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on 127.0.0.1:"):
            raise AssertionError(line + self.stderr())
        self.target = line.split()[-1]
        self.client = RigClient(self.target, **(client_kwargs or {}))

    def stderr(self):
        self.log.seek(0)
        return self.log.read()

    def cli(self, *args, check=True, extra=()):
        proc = subprocess.run([BIN, *args, "--server", self.target, *extra], capture_output=True,
                              text=True, timeout=300)
        if check:
            assert proc.returncode == 0, f"{args}: {proc.returncode}: {proc.stderr}"
        return proc

    def cli_json(self, *args, extra=()):
        return json.loads(self.cli(*args, "--json", extra=extra).stdout)

    def kill(self):
        """SIGKILL: no clean-up at all."""
        self.client.close()
        self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.log.close()

    def stop(self):
        self.client.close()
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=30)
        self.proc.stdout.close()
        self.log.close()
        return self.proc.returncode
