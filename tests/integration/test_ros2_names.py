"""dds.ros2_names: the rig's streams under ROS 2's names, read by another vendor's DDS (an
eProsima Fast DDS subscriber built from the generated conelab_msgs.idl) by the topic and type
names ROS 2 tools use, and by `conelab stream --ros2-names`; the generated .msg files are the
IDL's structs field for field."""
import json
import math
import os
import re
import subprocess
import tempfile
import time
import unittest

from harness import BIN, DOMAIN, Server

PEER = os.environ["CONELAB_FASTDDS_PEER"]
LABD = os.environ["CONELAB_LABD"]
MSG_DIR = os.environ["CONELAB_ROS2_MSG_DIR"]
SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CONE_DEG = 4.0
# A short run in realtime pacing: the rig publishes every device reading (nothing dropped).
SPEC = {"name": "ros2", "device": "ideal", "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 2.0, "cone_angle_deg": CONE_DEG, "settle_s": 0,
     "window_s": 1}]}


class Ros2NamesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        config = os.path.join(cls.dir.name, "rigd.json")
        with open(config, "w") as f:
            json.dump({"dds": {"ros2_names": True}}, f)
        cls.server = Server(os.path.join(cls.dir.name, "x.db"), args=("--config", config))

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.dir.cleanup()

    def peer(self, kind, topic, count, timeout_s):
        return subprocess.Popen([PEER, DOMAIN, kind, topic, str(count), str(timeout_s)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def test_fast_dds_reads_the_tilt_by_ros2_names(self):
        # GIVEN a Fast DDS reader of rt/conelab/tilt (ROS 2's /conelab/tilt) joined before the run,
        # reading for 12 s
        peer = self.peer("tilt", "rt/conelab/tilt", 0, 20)
        time.sleep(2.0)
        # WHEN a classical cone of 4 deg runs
        cid = self.server.client.submit(spec=SPEC, pacing="realtime")
        self.assertEqual(self.server.client.wait(cid)["state"], "finished")
        out, err = peer.communicate(timeout=90)
        self.assertEqual(peer.returncode, 0, out + err)
        got = json.loads(out)
        # THEN it received the rig's samples under ROS 2's type name — nearly all the device
        # readings the rig stored (best effort, loopback) — and the true roll they carry peaks at the
        # platform's achieved tilt amplitude
        self.assertEqual(got["type"], "conelab_msgs::msg::dds_::TiltSample_")
        stored = len(self.server.client.trace(cid, 0, stream="tilt")["rows"])
        self.assertGreater(stored, 200)
        self.assertGreaterEqual(got["samples"], 0.98 * stored)
        self.assertLessEqual(got["samples"], stored)
        self.assertEqual(got["rig_ids"], ["rig-test"])
        # The platform's achieved roll amplitude, as the rig's own analysis fitted it (the servo
        # tracks a 2 Hz cone with a gain a little below 1): the peak of 50 samples a period is
        # within 0.2 % of a sine's amplitude.
        achieved = math.radians(self.server.client.results(cid)[0]["axes"]["roll"]["platform_amplitude_deg"])
        self.assertAlmostEqual(got["max_abs_true_roll_rad"], achieved, delta=0.01 * achieved)
        self.assertTrue(0.85 * math.radians(CONE_DEG) < achieved <= math.radians(CONE_DEG))

    def test_fast_dds_reads_the_heartbeat(self):
        peer = self.peer("status", "rt/conelab/status", 2, 30)
        out, err = peer.communicate(timeout=60)
        self.assertEqual(peer.returncode, 0, out + err)
        self.assertEqual(json.loads(out)["rig_ids"], ["rig-test"])

    def test_the_cli_follows_the_naming(self):
        listed = subprocess.run([BIN, "stream", "--list", "--ros2-names", "--dds-domain", DOMAIN, "--timeout", "2.5",
                                 "--json"], capture_output=True, text=True, timeout=60)
        self.assertEqual(listed.returncode, 0, listed.stderr)
        topics = {t["topic"]: t for t in json.loads(listed.stdout)["topics"]}
        self.assertEqual(set(topics), {"rt/conelab/" + t for t in ("pose", "legs", "tilt", "events", "status", "imu")})
        self.assertTrue(topics["rt/conelab/status"]["live"])
        self.assertEqual([r["rig_id"] for r in topics["rt/conelab/status"]["rigs"]], ["rig-test"])
        # Under conelab's own names this rig is silent.
        plain = subprocess.run([BIN, "stream", "--topic", "status", "--count", "1", "--timeout", "2",
                                "--dds-domain", DOMAIN], capture_output=True, text=True, timeout=60)
        self.assertEqual(plain.returncode, 1, plain.stderr)
        self.assertIn("0 of 1 samples", plain.stderr)

    def test_a_lab_with_the_same_naming_hears_the_heartbeats(self):
        config = os.path.join(self.dir.name, "labd.json")
        with open(config, "w") as f:
            json.dump({"dds": {"ros2_names": True}, "dds_domain": int(DOMAIN),
                       "rigs": [{"id": "rig-test", "endpoint": self.server.target}],
                       "health_check": {"disabled": True}}, f)
        lab = subprocess.Popen([LABD, "--config", config, "--listen", "127.0.0.1:0", "--plaintext",
                                "--db", os.path.join(self.dir.name, "lab.db")],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        try:
            target = lab.stdout.readline().split()[-1]

            def heard():
                r = subprocess.run([BIN, "lab", "rigs", "--server", target, "--json"], capture_output=True,
                                   text=True, timeout=30)
                rigs = json.loads(r.stdout)["rigs"] if r.returncode == 0 else []
                return rigs and rigs[0]["heartbeats"] >= 2 and rigs[0]["heartbeat_age_s"] >= 0
            deadline = time.time() + 20
            while not heard() and time.time() < deadline:
                time.sleep(0.3)
            self.assertTrue(heard(), "labd with ros2_names heard no heartbeat of rt/conelab/status")
        finally:
            lab.terminate()
            lab.wait(timeout=30)
            lab.stdout.close()

    def test_the_msg_files_are_the_idl_field_for_field(self):
        idl = open(os.path.join(SOURCE, "proto", "dds", "conelab_stream.idl")).read()
        structs = dict(re.findall(r"struct (\w+) \{([^}]*)\}", idl))
        self.assertEqual(sorted(os.listdir(MSG_DIR)), sorted(name + ".msg" for name in structs))
        for name, body in structs.items():
            idl_fields = re.findall(r"(\w+)(?:\[\d+\])?;", body)
            msg_lines = [line for line in open(os.path.join(MSG_DIR, name + ".msg")) if not line.startswith("#")]
            self.assertEqual([line.split()[1] for line in msg_lines], idl_fields, name)
        # The ROS 2 package builds every one of them.
        package = open(os.path.join(SOURCE, "deploy", "ros2", "conelab_msgs", "CMakeLists.txt")).read()
        self.assertEqual(sorted(re.findall(r"msg/(\w+)\.msg", package)), sorted(structs))


if __name__ == "__main__":
    unittest.main()
