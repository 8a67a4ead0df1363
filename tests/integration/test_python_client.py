"""The Python client's traces and its Bode example against a real conelab-rigd: the numpy form of
RigClient.trace, the SQLite decoder (conelab_client.traces) against the server and the CLI bit
for bit, its refusal of damaged BLOBs, a physical truth of the recorded cone, and
clients/python/examples/bode_plot.py writing its PNG.

Run by CTest with CONELAB_BIN, CONELAB_RIGD, CONELAB_PYTHONPATH and CONELAB_DDS_DOMAIN set.
"""
import contextlib
import os
import sqlite3
import struct
import subprocess
import tempfile
import unittest
import zlib

from harness import Server  # noqa: E402  (puts CONELAB_PYTHONPATH on sys.path)

import numpy as np  # noqa: E402
from numpy.lib import recfunctions  # noqa: E402

from conelab_client import decode_trace_chunk, read_trace  # noqa: E402

EXAMPLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients",
                       "python", "examples", "bode_plot.py")
CONE_ANGLE_DEG = 5.0
CONE_FREQ_HZ = 0.5
# A classical cone with 3 analysed periods, two replicates; the server stores every 2nd servo
# cycle (1 kHz), so the platform trace spans two chunks of the store (4096 samples each).
CONE_SPEC = {"name": "python-client", "device": "bw-vg500", "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": CONE_FREQ_HZ, "cone_angle_deg": CONE_ANGLE_DEG,
     "periods": 3, "settle_s": 1}]}
TRACE_DECIMATION = 2


def bits(values):
    """The IEEE 754 bit patterns of a float64 table (a structured array or rows): equal bits
    mean equal numbers, -0.0 and NaN included."""
    if isinstance(values, np.ndarray) and values.dtype.names:
        values = recfunctions.structured_to_unstructured(values)
    return np.ascontiguousarray(values, dtype=np.float64).view(np.uint64)


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.db = os.path.join(cls.dir.name, "rig.db")
        cls.addClassCleanup(cls.dir.cleanup)
        cls.server = Server(cls.db, args=("--trace-decimation", str(TRACE_DECIMATION)))
        cls.addClassCleanup(cls.server.stop)
        cls.rig = cls.server.client
        cls.cid = cls.rig.submit(spec=CONE_SPEC, replicates=2)
        final = cls.rig.wait(cls.cid)
        assert final["state"] == "finished", final

    def read_only(self):
        """The server's database, opened read-only beside the running server."""
        return contextlib.closing(sqlite3.connect(f"file:{self.db}?mode=ro", uri=True))

    def cli_csv(self, *args):
        """`conelab campaign trace ... --format csv`: (header, rows of floats)."""
        out = self.server.cli("campaign", "trace", self.cid, "--format", "csv", *args).stdout
        lines = out.splitlines()
        return lines[0].split(","), [[float(x) for x in line.split(",")] for line in lines[1:]]

    def test_numpy_trace_equals_the_rows(self):
        for stream in ("platform", "tilt"):
            for replicate in (0, 1):
                for decimation in (1, 7):
                    with self.subTest(stream=stream, replicate=replicate, decimation=decimation):
                        plain = self.rig.trace(self.cid, 0, replicate, stream, decimation)
                        array = self.rig.trace(self.cid, 0, replicate, stream, decimation,
                                               as_numpy=True)
                        self.assertEqual(list(array.dtype.names), plain["columns"])
                        self.assertEqual(array.dtype[0], np.float64)
                        self.assertGreater(len(plain["rows"]), 100)
                        np.testing.assert_array_equal(bits(array), bits(plain["rows"]))
        # The rows form stays the default: lists.
        self.assertIsInstance(self.rig.trace(self.cid, 0)["rows"][0], list)

    def test_sqlite_file_gives_the_server_and_cli_values_bit_for_bit(self):
        # GIVEN the run's platform trace stored as several chunks in the server's own file
        with self.read_only() as db:
            chunks = db.execute("SELECT COUNT(*) FROM trace_chunks WHERE campaign_id = ? AND "
                                "stream = 'platform' AND replicate = 0", (self.cid,)).fetchone()
        self.assertGreater(chunks[0], 1)
        for stream, source, replicate, decimation in (("platform", "platform", 0, 1),
                                                      ("platform", "platform", 1, 7),
                                                      ("tilt", "device", 0, 1),
                                                      ("tilt", "device", 1, 3)):
            with self.subTest(stream=stream, replicate=replicate, decimation=decimation):
                # WHEN it is decoded straight from the file, asked of the server and of the CLI
                local = read_trace(self.db, self.cid, 0, replicate, stream, decimation)
                served = self.rig.trace(self.cid, 0, replicate, stream, decimation)
                header, rows = self.cli_csv("--point", "0", "--replicate", str(replicate),
                                            "--source", source, "--decimation", str(decimation))
                # THEN the three agree to the bit, names with units included
                self.assertEqual(list(local.dtype.names), served["columns"])
                self.assertEqual(header, served["columns"])
                np.testing.assert_array_equal(bits(local), bits(served["rows"]))
                np.testing.assert_array_equal(bits(local), bits(rows))
        self.assertEqual(read_trace(self.db, self.cid, 0).dtype.names[:2],
                         ("t_s", "cmd_roll_deg"))
        with self.assertRaises(LookupError):
            read_trace(self.db, self.cid, 1)

    def test_damaged_blobs_raise_value_error(self):
        with self.read_only() as db:
            blob = db.execute("SELECT data FROM trace_chunks WHERE campaign_id = ? AND "
                              "stream = 'platform' AND chunk_index = 0", (self.cid,)).fetchone()[0]
        self.assertEqual(decode_trace_chunk(blob).shape, (4096, 21))
        samples = struct.unpack_from("<I", blob, 8)[0]
        damaged = {f"cut to {n} bytes": blob[:n] for n in (0, 3, 11, 12, 13, len(blob) // 2,
                                                            len(blob) - 1)}
        damaged["a foreign magic"] = b"PK\x03\x04" + blob[4:]
        damaged["a bare zlib stream"] = zlib.compress(b"\0" * 64)
        middle = len(blob) // 2
        damaged["a flipped byte"] = blob[:middle] + bytes([blob[middle] ^ 0x5a]) + blob[middle + 1:]
        for what, n in (("fewer", samples - 1), ("more", samples + 1)):
            damaged[f"{what} samples in the header"] = blob[:8] + struct.pack("<I", n) + blob[12:]
        damaged["zero columns"] = blob[:4] + struct.pack("<I", 0) + blob[8:]
        damaged["bytes after the data"] = blob + b"\0\0"
        for what, data in damaged.items():
            with self.subTest(what):
                with self.assertRaises(ValueError) as caught:
                    decode_trace_chunk(data)
                self.assertIn("trace chunk", str(caught.exception))
        with self.assertRaisesRegex(ValueError, "truncated"):
            decode_trace_chunk(blob[:len(blob) - 100])
        with self.assertRaisesRegex(ValueError, "not a conelab trace chunk"):
            decode_trace_chunk(damaged["a foreign magic"])

        # In a copy of the database, a cut BLOB and a lost chunk are named, never read past.
        copy = os.path.join(self.dir.name, "copy.db")
        with self.read_only() as src, contextlib.closing(sqlite3.connect(copy)) as dst:
            src.backup(dst)
            dst.execute("UPDATE trace_chunks SET data = substr(data, 1, length(data) - 1) WHERE "
                        "campaign_id = ? AND replicate = 0 AND stream = 'platform' AND "
                        "chunk_index = 1", (self.cid,))
            dst.execute("DELETE FROM trace_chunks WHERE campaign_id = ? AND replicate = 1 AND "
                        "stream = 'platform' AND chunk_index = 0", (self.cid,))
            dst.commit()
        with self.assertRaisesRegex(ValueError, "chunk 1: trace chunk: .*truncated"):
            read_trace(copy, self.cid, 0)
        with self.assertRaisesRegex(ValueError, "chunk 0 is missing"):
            read_trace(copy, self.cid, 0, replicate=1)
        np.testing.assert_array_equal(bits(read_trace(copy, self.cid, 0, stream="tilt")),
                                      bits(read_trace(self.db, self.cid, 0, stream="tilt")))

    def test_platform_tilt_is_the_cone_angle_and_turns_at_the_cone_frequency(self):
        # GIVEN the platform's actual pose, recorded from forward kinematics of the measured legs
        trace = self.rig.trace(self.cid, 0, as_numpy=True)
        t = trace["t_s"]
        np.testing.assert_allclose(np.diff(t), TRACE_DECIMATION * 1e-3, atol=1e-9)
        # The steady cone: where the command tilts by the full angle (after the ramp-in).
        commanded = np.degrees(np.arccos(np.cos(np.radians(trace["cmd_roll_deg"])) *
                                         np.cos(np.radians(trace["cmd_pitch_deg"]))))
        steady = np.abs(commanded - CONE_ANGLE_DEG) < 1e-6
        self.assertGreater(t[steady].max() - t[steady].min(), 3 / CONE_FREQ_HZ)
        # WHEN its up axis z_P = R_BP e_z is formed from the ZYX angles (roll phi, pitch theta,
        # yaw psi): z_P = [c(phi) s(theta) c(psi) + s(phi) s(psi), c(phi) s(theta) s(psi) -
        # s(phi) c(psi), c(phi) c(theta)]
        phi, theta, psi = (np.radians(trace[k][steady]) for k in
                           ("act_roll_deg", "act_pitch_deg", "act_yaw_deg"))
        z = np.stack([np.cos(phi) * np.sin(theta) * np.cos(psi) + np.sin(phi) * np.sin(psi),
                      np.cos(phi) * np.sin(theta) * np.sin(psi) - np.sin(phi) * np.cos(psi),
                      np.cos(phi) * np.cos(theta)])
        tilt_deg = np.degrees(np.arccos(z[2]))
        # THEN a classical cone's tilt is its half-angle at every instant (PAPER.md, eqs. 1-5),
        # within the servo's amplitude error (tracking gain > 0.99 at 0.5 Hz), and constant
        self.assertLess(np.abs(tilt_deg - CONE_ANGLE_DEG).max(), 0.05)
        self.assertLess(tilt_deg.max() - tilt_deg.min(), 0.01)
        # and the tilt's direction turns once per period: 360 f deg/s
        azimuth_deg = np.degrees(np.unwrap(np.arctan2(z[1], z[0])))
        rate_deg_s = np.polyfit(t[steady], azimuth_deg, 1)[0]
        self.assertAlmostEqual(abs(rate_deg_s), 360 * CONE_FREQ_HZ,
                               delta=0.001 * 360 * CONE_FREQ_HZ)
        # The inclinometer, at 0.5 Hz well inside its bandwidth, sees about the same tilt.
        tilt = self.rig.trace(self.cid, 0, stream="tilt", as_numpy=True)
        inside = (tilt["t_s"] > t[steady].min() + 1) & (tilt["t_s"] < t[steady].max())
        seen = np.degrees(np.arccos(np.cos(np.radians(tilt["roll_deg"][inside])) *
                                    np.cos(np.radians(tilt["pitch_deg"][inside]))))
        self.assertLess(abs(np.median(seen) - CONE_ANGLE_DEG), 0.25)

    def run_example(self, *args):
        env = dict(os.environ, PYTHONPATH=os.environ["CONELAB_PYTHONPATH"])
        return subprocess.run(["/usr/bin/python3", EXAMPLE, "--server", self.server.target,
                               *args], capture_output=True, text=True, env=env, timeout=300)

    def test_bode_example_writes_a_png(self):
        png = os.path.join(self.dir.name, "bode.png")
        # One replicate: no std, and the plot still draws.
        proc = self.run_example("--replicates", "1", "--freqs", "0.5,3.4,4", "--out", png)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIn("wrote " + png, proc.stdout)
        with open(png, "rb") as f:
            data = f.read()
        self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n")
        self.assertEqual(data[12:16], b"IHDR")
        width, height = struct.unpack(">II", data[16:24])
        self.assertTrue(500 <= width <= 2000 and 400 <= height <= 2000, (width, height))
        self.assertTrue(data.endswith(b"IEND\xaeB`\x82"))
        self.assertTrue(10_000 < len(data) < 1_000_000, len(data))
        import matplotlib
        matplotlib.use("Agg")
        from matplotlib import image
        pixels = image.imread(png)
        self.assertEqual(pixels.shape[:2], (height, width))
        self.assertGreater(float(pixels.std()), 0.01)   # drawn, not blank
        # Bad input is exit 2 naming it, and no file.
        bad = self.run_example("--preset", "no-such-preset", "--out", png + ".bad")
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("no-such-preset", bad.stderr)
        self.assertFalse(os.path.exists(png + ".bad"))


if __name__ == "__main__":
    unittest.main()
