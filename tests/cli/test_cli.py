"""The `conelab` command line as a user runs it: the JSON contract of every command and the
handling of bad input (exit status 2, one line on stderr naming the option, nothing on stdout).

Truths are computed here independently of the C++ code: the paper's quaternion formulas, ZYX
Euler angles from a rotation matrix, Pythagoras for leg lengths, IK -> FK round trips.
Run by CTest with CONELAB_BIN pointing at the binary.
"""
import json
import math
import os
import subprocess
import tempfile
import unittest

BIN = os.environ.get("CONELAB_BIN", "conelab")
SOURCE = os.environ.get("CONELAB_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def run(*args):
    proc = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=60)
    return proc.returncode, proc.stdout, proc.stderr


def run_json(*args):
    code, out, err = run(*args, "--json")
    assert code == 0, f"{args}: exit {code}: {err}"
    lines = out.splitlines()
    assert len(lines) == 1, f"expected one JSON line, got {out!r}"
    return json.loads(lines[0])


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw]


def rpy_from_quat(q):
    w, x, y, z = q
    r31 = 2 * (x * z - w * y)
    r32 = 2 * (y * z + w * x)
    r33 = 1 - 2 * (x * x + y * y)
    r21 = 2 * (x * y + w * z)
    r11 = 1 - 2 * (y * y + z * z)
    return (math.degrees(math.atan2(r32, r33)), math.degrees(-math.asin(max(-1, min(1, r31)))),
            math.degrees(math.atan2(r21, r11)))


def quat_from_rpy(roll_deg, pitch_deg, yaw_deg):
    def axis(angle_deg, i):
        h = math.radians(angle_deg) / 2
        q = [math.cos(h), 0.0, 0.0, 0.0]
        q[1 + i] = math.sin(h)
        return q
    return quat_mul(quat_mul(axis(yaw_deg, 2), axis(pitch_deg, 1)), axis(roll_deg, 0))


class MotionSampleTest(unittest.TestCase):
    def assert_quat(self, got, expected, tol=1e-12):
        sign = 1 if sum(g * e for g, e in zip(got, expected)) >= 0 else -1
        for g, e in zip(got, expected):
            self.assertAlmostEqual(g, sign * e, delta=tol)

    def test_classical_is_the_paper_quaternion(self):
        a, f, t = 10.0, 1.0, 0.3
        out = run_json("motion", "sample", "--motion", "classical", "--cone-angle", str(a),
                       "--freq", str(f), "--t", str(t))
        self.assertTrue({"q", "roll_deg", "pitch_deg", "yaw_deg"} <= out.keys())
        h, wt = math.radians(a) / 2, 2 * math.pi * f * t
        q = [math.cos(h), math.sin(h) * math.cos(wt), math.sin(h) * math.sin(wt), 0.0]
        self.assert_quat(out["q"], q)
        for got, exp in zip((out["roll_deg"], out["pitch_deg"], out["yaw_deg"]), rpy_from_quat(q)):
            self.assertAlmostEqual(got, exp, delta=1e-10)
        self.assertAlmostEqual(out["tilt_deg"], a, delta=1e-10)

    def test_attitude_composes_the_deflection_on_the_right(self):
        a, f, t, d = 10.0, 2.0, 0.11, (1.0, 0.0, 0.0)
        out = run_json("motion", "sample", "--motion", "attitude", "--cone-angle", str(a),
                       "--freq", str(f), "--t", str(t), "--deflection-deg", "1,0,0")
        h, wt = math.radians(a) / 2, 2 * math.pi * f * t
        cone = [math.cos(h), math.sin(h) * math.cos(wt), math.sin(h) * math.sin(wt), 0.0]
        self.assert_quat(out["q"], quat_mul(cone, quat_from_rpy(*d)))

    def test_dual_frequency_is_the_paper_quaternion(self):
        a, fx, fy, t = 8.0, 2.0, 0.5, 0.7
        out = run_json("motion", "sample", "--motion", "dual", "--cone-angle", str(a),
                       "--freq-x", str(fx), "--freq-y", str(fy), "--t", str(t))
        s = math.sin(math.radians(a) / 2)
        x, y = s * math.cos(2 * math.pi * fx * t), s * math.sin(2 * math.pi * fy * t)
        self.assert_quat(out["q"], [math.sqrt(1 - x * x - y * y), x, y, 0.0])

    def test_turntable_swing_is_a_sine(self):
        for axis, key in (("roll", "roll_deg"), ("pitch", "pitch_deg")):
            out = run_json("motion", "sample", "--motion", "turntable", "--axis", axis,
                           "--amplitude", "5", "--freq", "0.8", "--t", "0.2")
            self.assertAlmostEqual(out[key], 5 * math.sin(2 * math.pi * 0.8 * 0.2), delta=1e-12)

    def test_same_input_same_bits(self):
        args = ("motion", "sample", "--motion", "dual", "--cone-angle", "7", "--freq-x", "1.1",
                "--freq-y", "0.3", "--t", "123.456", "--json")
        self.assertEqual(run(*args), run(*args))


class KinematicsTest(unittest.TestCase):
    def test_geometry_shape(self):
        g = run_json("kinematics", "geometry")
        self.assertEqual(len(g["base_joints_m"]), 6)
        self.assertEqual(len(g["platform_joints_m"]), 6)
        for joint in g["base_joints_m"] + g["platform_joints_m"]:
            self.assertEqual(len(joint), 3)
        self.assertLess(g["leg_min_m"], g["leg_max_m"])
        self.assertGreater(g["home_height_m"], 0)

    def test_ik_at_home_is_pythagoras(self):
        g = run_json("kinematics", "geometry")
        h = g["home_height_m"]
        legs = run_json("kinematics", "ik", "--pose", f"0,0,{h},0,0,0")["legs_m"]
        self.assertEqual(len(legs), 6)
        for a, b, length in zip(g["base_joints_m"], g["platform_joints_m"], legs):
            expected = math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + h * h)
            self.assertAlmostEqual(length, expected, delta=1e-14)

    def test_ik_then_fk_round_trips(self):
        pose = [0.01, -0.02, 0.62, 5.0, -3.0, 2.0]
        legs = run_json("kinematics", "ik", "--pose", ",".join(map(repr, pose)))["legs_m"]
        fk = run_json("kinematics", "fk", "--legs", ",".join(map(repr, legs)))
        self.assertTrue({"pose", "iterations", "residual_m"} <= fk.keys())
        for got, exp, tol in zip(fk["pose"], pose, [1e-9] * 3 + [1e-7] * 3):
            self.assertAlmostEqual(got, exp, delta=tol)
        self.assertLessEqual(fk["residual_m"], 1e-9)
        self.assertGreater(fk["iterations"], 0)

    def test_global_options_may_come_before_the_command(self):
        after = run_json("kinematics", "envelope", "--motion", "classical", "--freq", "1")
        code, out, err = run("--json", "kinematics", "envelope", "--motion", "classical",
                             "--freq", "1")
        self.assertEqual(code, 0, err)
        self.assertEqual(json.loads(out), after)
        # Before the command they are checked as after it: a value is needed, and a command
        # that does not take the option says so.
        code, out, err = run("--server")
        self.assertEqual((code, out), (2, ""))
        self.assertIn("--server needs a value", err)
        code, out, err = run("--server", "127.0.0.1:1", "kinematics", "envelope", "--motion",
                             "classical", "--freq", "1")
        self.assertEqual((code, out), (2, ""))
        self.assertIn("unknown option --server for 'kinematics envelope'", err)
        # A server command takes them before or after: here nothing listens, so the call fails
        # the same way both times (UNAVAILABLE, exit 1), not as a usage error.
        for args in (["--server=127.0.0.1:1", "campaign", "list"],
                     ["campaign", "--server", "127.0.0.1:1", "list"],
                     ["campaign", "list", "--server", "127.0.0.1:1"]):
            code, out, err = run(*args)
            self.assertEqual(code, 1, (args, err))
            self.assertIn("UNAVAILABLE", err)

    def test_version_and_the_server_address(self):
        # conelab --version prints NAME VERSION and exits 0 (the servers': test_server)
        code, out, err = run("--version")
        self.assertEqual(code, 0, err)
        self.assertRegex(out, r"^conelab \d+\.\d+\.\d+\n$")
        # --server is HOST:PORT with a port in [1, 65535]: anything else is exit 2, never a wrapped
        # port or a name lookup of a URL
        for bad in ("127.0.0.1:99999", "127.0.0.1:0", "http://127.0.0.1:50051", "127.0.0.1", ":50051",
                    "host:50051x", "a b:1"):
            code, out, err = run("campaign", "list", "--server", bad)
            self.assertEqual(code, 2, (bad, err))
            self.assertIn("--server must be HOST:PORT with a port in [1, 65535]", err)
        # $CONELAB_SERVER is the default server (and checked the same way); --server wins
        env = {**os.environ, "CONELAB_SERVER": "127.0.0.1:2"}
        proc = subprocess.run([BIN, "campaign", "list"], capture_output=True, text=True, env=env)
        self.assertEqual(proc.returncode, 1, proc.stderr)
        self.assertIn("cannot reach the server at 127.0.0.1:2", proc.stderr)
        proc = subprocess.run([BIN, "campaign", "list", "--server", "127.0.0.1:3"], capture_output=True,
                              text=True, env=env)
        self.assertIn("cannot reach the server at 127.0.0.1:3", proc.stderr)
        proc = subprocess.run([BIN, "campaign", "list"], capture_output=True, text=True,
                              env={**os.environ, "CONELAB_SERVER": "nonsense"})
        self.assertEqual(proc.returncode, 2)
        self.assertIn("$CONELAB_SERVER must be HOST:PORT", proc.stderr)
        # ... and $CONELAB_LAB_SERVER the lab's
        proc = subprocess.run([BIN, "lab", "list"], capture_output=True, text=True,
                              env={**os.environ, "CONELAB_LAB_SERVER": "127.0.0.1:4"})
        self.assertEqual(proc.returncode, 1, proc.stderr)
        self.assertIn("cannot reach the server at 127.0.0.1:4", proc.stderr)

    def test_global_options_may_come_between_the_group_and_the_command(self):
        after = run_json("kinematics", "envelope", "--motion", "classical", "--freq", "1")
        code, out, err = run("kinematics", "--json", "envelope", "--motion", "classical",
                             "--freq", "1")
        self.assertEqual(code, 0, err)
        self.assertEqual(json.loads(out), after)
        # An option before the command that is none of them is named as such.
        code, out, err = run("--bogus", "campaign", "list")
        self.assertEqual((code, out), (2, ""))
        self.assertIn("unknown option --bogus before the command", err)

    def test_simulate_reports_its_drift_protocol(self):
        # A window in seconds becomes whole periods: 10 s at 4 Hz is 40 periods, 10 s.
        r = run_json("simulate", "--motion", "classical", "--cone-angle", "3", "--freq", "4",
                     "--window", "10", "--settle", "20", "--device", "ideal")
        self.assertEqual((r["settle_s"], r["window_s"]), (20, 10))
        # 5 s of a dual cone whose slow component is 0.3 Hz: 2 periods of it.
        r = run_json("simulate", "--motion", "dual", "--cone-angle", "3", "--freq-x", "2",
                     "--freq-y", "0.3", "--window", "5", "--device", "ideal")
        self.assertAlmostEqual(r["window_s"], 2 / 0.3, places=12)
        code, out, err = run("simulate", "--motion", "classical", "--cone-angle", "3", "--freq",
                             "1", "--window", "3", "--periods", "2")
        self.assertEqual((code, out), (2, ""))
        self.assertIn("--periods or --window, not both", err)
        # An amplitude too small to measure is refused, not run as a zero cone.
        code, out, err = run("simulate", "--motion", "classical", "--cone-angle", "1e-300",
                             "--freq", "1")
        self.assertEqual((code, out), (2, ""))
        self.assertIn("at least 0.001 deg", err)

    def test_stream_timeout_says_when_the_count_was_not_reached(self):
        # A domain nobody publishes on (the loopback configuration is built in).
        code, out, err = run("stream", "--topic", "status", "--count", "3", "--timeout", "0.5",
                             "--dds-domain", "231")
        self.assertEqual((code, out), (1, ""))
        self.assertIn("0 of 3 samples within the 0.5 s timeout", err)
        code, out, err = run("stream", "--topic", "status", "--timeout", "0.5", "--dds-domain", "231")
        self.assertEqual((code, out, err), (0, "", ""))

    def test_envelope_shape_and_monotonic(self):
        previous = 1e9
        for f in ("0.1", "1", "2", "4"):
            e = run_json("kinematics", "envelope", "--motion", "classical", "--freq", f)
            self.assertIn(e["limiting"], ("stroke", "leg_speed", "leg_acceleration"))
            self.assertLessEqual(e["max_cone_angle_deg"], previous)
            previous = e["max_cone_angle_deg"]
        low = run_json("kinematics", "envelope", "--motion", "classical", "--freq", "0.1")
        self.assertGreaterEqual(low["max_cone_angle_deg"], 10.0)

    def test_envelope_text_is_a_table_of_the_limits(self):
        e = run_json("kinematics", "envelope", "--motion", "classical", "--freq", "2")
        code, out, err = run("kinematics", "envelope", "--motion", "classical", "--freq", "2")
        self.assertEqual(code, 0, err)
        lines = out.splitlines()
        self.assertEqual(lines[0].split(), ["limit", "max", "cone", "angle", "[°]"])
        rows = {line.split()[0]: line.split()[1:] for line in lines[1:4]}
        for limit in ("stroke", "leg_speed", "leg_acceleration"):
            self.assertEqual(rows[limit][0], "%.3f" % e[limit + "_max_deg"])
            self.assertEqual(len(rows[limit]) > 1, limit == e["limiting"])  # "<- binds"
        self.assertIn("largest cone angle: %.3f° (%s)" % (e["max_cone_angle_deg"], e["limiting"]), lines[4])
        self.assertIn("0.000, 0.000, 0.100 m", lines[4])

    def test_envelope_and_simulate_share_the_default_apex(self):
        # Both say it (pivot_m), both use 0.1 m above the plate, and simulate refuses a cone just
        # above the envelope's maximum at that apex with the envelope's own figure
        e = run_json("kinematics", "envelope", "--motion", "classical", "--freq", "4")
        self.assertEqual(e["pivot_m"], [0, 0, 0.1])
        self.assertEqual(e, run_json("kinematics", "envelope", "--motion", "classical", "--freq", "4",
                                     "--pivot", "0,0,0.1"))
        s = run_json("simulate", "--motion", "classical", "--freq", "1", "--cone-angle", "2", "--device", "ideal")
        self.assertEqual(s["pivot_m"], [0, 0, 0.1])
        code, _, err = run("simulate", "--motion", "classical", "--freq", "4", "--cone-angle",
                           "%.6f" % (e["max_cone_angle_deg"] + 0.05), "--device", "ideal")
        self.assertEqual(code, 2, err)
        self.assertIn("at most", err)

    def test_geometry_file_is_honoured(self):
        default_file = os.path.join(SOURCE, "deploy", "geometry-default.json")
        self.assertEqual(run_json("kinematics", "geometry", "--geometry", default_file),
                         run_json("kinematics", "geometry"))
        with open(default_file) as f:
            geometry = json.load(f)
        geometry["home_height_m"] = 0.65
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(geometry, f)
        try:
            g = run_json("kinematics", "geometry", "--geometry", f.name)
            self.assertEqual(g["home_height_m"], 0.65)
            legs = run_json("kinematics", "ik", "--pose", "0,0,0.65,0,0,0", "--geometry", f.name)
            self.assertEqual(len(legs["legs_m"]), 6)
        finally:
            os.unlink(f.name)


class UsageErrorCase(unittest.TestCase):
    """Bad input: exit 2, one line on stderr with the needles, nothing on stdout."""

    def assert_usage_error(self, args, *needles):
        code, out, err = run(*args)
        self.assertEqual(code, 2, f"{args}: {err}")
        self.assertEqual(out, "", "nothing on stdout after bad input")
        lines = err.strip().splitlines()
        self.assertEqual(len(lines), 1, err)
        for needle in needles:
            self.assertIn(needle, lines[0])
        code_json, out_json, _ = run(*args, "--json")
        self.assertEqual((code_json, out_json), (2, ""))


class BadInputTest(UsageErrorCase):
    def test_frequencies(self):
        base = ["motion", "sample", "--motion", "classical", "--cone-angle", "10", "--t", "0"]
        for bad in ("nan", "inf", "-1", "0", "abc", "1e400"):
            self.assert_usage_error(base + ["--freq", bad], "--freq", "(0, 100] Hz")
        self.assert_usage_error(["kinematics", "envelope", "--motion", "classical", "--freq",
                                 "-2"], "--freq")

    def test_unknown_motion_and_missing_option(self):
        self.assert_usage_error(["motion", "sample", "--motion", "spiral", "--t", "0"],
                                "--motion", "classical|attitude|dual|turntable")
        self.assert_usage_error(["motion", "sample", "--motion", "classical", "--cone-angle", "3",
                                 "--t", "0"], "--freq", "required")
        self.assert_usage_error(["motion", "sample", "--motion", "classical", "--freq", "1",
                                 "--t", "0", "--cone-angle", "60"], "--cone-angle", "[0, 45] deg")
        self.assert_usage_error(["motion", "sample", "--motion", "classical", "--freq", "1",
                                 "--t", "0", "--cone-angle", "5", "--freq-x", "2"], "--freq-x")
        self.assert_usage_error(["motion", "sample", "--motion", "attitude", "--freq", "1",
                                 "--t", "0", "--cone-angle", "5", "--deflection-deg", "1,0"],
                                "--deflection-deg", "3")
        self.assert_usage_error(["motion", "sample", "--bogus", "1"], "--bogus")
        self.assert_usage_error(["motion", "wobble"], "motion wobble")

    def test_pose_outside_workspace(self):
        self.assert_usage_error(["kinematics", "ik", "--pose", "0,0,0.95,0,0,0"], "--pose",
                                "leg 1", "stroke")
        self.assert_usage_error(["kinematics", "ik", "--pose", "0,0,0.6,0,0"], "--pose", "6")

    def test_legs_no_pose_satisfies(self):
        self.assert_usage_error(["kinematics", "fk", "--legs", "0.6,0.6,0.6,0.6,0.6,2"],
                                "--legs", "L6", "stroke")
        # Inside a wide stroke [0.1, 2] m, yet contradictory: with legs 1-5 at 0.1 m every
        # platform joint but the sixth is within 0.1 m of the base, so by the triangle inequality
        # |b6 - a6| <= |b6 - b5| + L5 + |a5 - a6| <= 0.6 + 0.1 + 1.0 = 1.7 m < L6 = 2 m.
        with open(os.path.join(SOURCE, "deploy", "geometry-default.json")) as f:
            geometry = json.load(f)
        geometry.update(leg_min_m=0.1, leg_max_m=2.0)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(geometry, f)
        try:
            self.assert_usage_error(["kinematics", "fk", "--legs", "0.1,0.1,0.1,0.1,0.1,2",
                                     "--geometry", f.name], "--legs", "no pose")
        finally:
            os.unlink(f.name)

    def test_malformed_geometry_file(self):
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write('{"symmetric": {"base_radius_m": 0.5}, "home_height_m": "high"}')
        try:
            self.assert_usage_error(["kinematics", "geometry", "--geometry", f.name],
                                    "--geometry", f.name)
        finally:
            os.unlink(f.name)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write('{"symmetric": {"base_radius_m": 0.5, "platform_radius_m": 0.3}, '
                    '"home_height_m": 0.6, "leg_min_m": 0.7, "leg_max_m": 0.65, '
                    '"leg_speed_max_m_s": 0.5, "leg_acceleration_max_m_s2": 20}')
        try:
            self.assert_usage_error(["kinematics", "ik", "--pose", "0,0,0.6,0,0,0",
                                     "--geometry", f.name], "leg_max_m")
        finally:
            os.unlink(f.name)
        self.assert_usage_error(["kinematics", "geometry", "--geometry", "/no/such/file.json"],
                                "/no/such/file.json")


AXIS_KEYS = {"platform_amplitude_deg", "sensor_amplitude_deg", "sensitivity_db", "phase_deg",
             "relative_drift_pct_s", "residual_rms_deg", "sensitivity_u_db", "phase_u_deg",
             "relative_drift_u_pct_s", "relative_drift_interval_pct_s", "tilt_offset_deg",
             "tilt_offset_u_deg", "uncertainty"}


def write_json(obj):
    f = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
    json.dump(obj, f, indent=2)
    f.close()
    return f.name


class SimulateTest(unittest.TestCase):
    def test_json_shape_and_lowpass_truth(self):
        fc, f = 1.0, 2.0
        out = run_json("simulate", "--motion", "classical", "--cone-angle", "4", "--freq", str(f),
                       "--device", f"lowpass:fc={fc}")
        self.assertEqual(set(out["axes"]), {"roll", "pitch"})
        for axis in out["axes"].values():
            self.assertTrue(AXIS_KEYS <= axis.keys(), axis.keys())
            self.assertAlmostEqual(axis["sensitivity_db"], -10 * math.log10(1 + (f / fc) ** 2),
                                   delta=0.01)
            self.assertAlmostEqual(axis["phase_deg"], -math.degrees(math.atan(f / fc)), delta=0.2)

    def test_same_seed_same_bits_other_seed_other_noise(self):
        args = ["simulate", "--motion", "dual", "--cone-angle", "3", "--freq-x", "2", "--freq-y",
                "1", "--device", "bw-vg500", "--json"]
        a = run(*args, "--seed", "4")
        self.assertEqual(a[0], 0, a[2])
        self.assertEqual(a, run(*args, "--seed", "4"))
        self.assertNotEqual(a[1], run(*args, "--seed", "5")[1])

    def test_turntable_has_one_axis(self):
        out = run_json("simulate", "--motion", "turntable", "--axis", "pitch", "--amplitude", "5",
                       "--freq", "1", "--device", "ideal")
        self.assertEqual(set(out["axes"]), {"pitch"})
        self.assertAlmostEqual(out["axes"]["pitch"]["sensitivity_db"], 0.0, delta=0.01)


class SweepTest(unittest.TestCase):
    def test_preset_subset_shape_and_parallel_equals_serial(self):
        args = ["sweep", "--preset", "paper-classical", "--freqs", "0.5,2", "--replicates", "2",
                "--json"]
        serial = run(*args, "--jobs", "1")
        self.assertEqual(serial[0], 0, serial[2])
        self.assertEqual(serial[1], run(*args, "--jobs", "2")[1])
        points = json.loads(serial[1])["points"]
        self.assertEqual([p["freq_hz"] for p in points], [0.5, 2.0])
        for p in points:
            self.assertTrue({"motion", "freq_hz", "freq_x_hz", "freq_y_hz", "cone_angle_deg",
                             "axes"} <= p.keys())
            self.assertEqual(p["motion"], "classical")
            for axis in p["axes"].values():
                self.assertTrue(AXIS_KEYS | {"sensitivity_db_std"} <= axis.keys())
                self.assertGreaterEqual(axis["sensitivity_db_std"], 0.0)
        self.assertEqual(points[0]["cone_angle_deg"], 10.0)

    def test_spec_file_is_the_campaign_message(self):
        spec = {"name": "mine", "replicates": 1, "device": "ideal", "points": [
            {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 5},
            {"motion": "MOTION_DUAL", "freq_x_hz": 2.0, "freq_y_hz": 0.5,
             "auto_angle": {"max_deg": 6}},
            {"motion": "MOTION_ATTITUDE", "freq_hz": 1.0, "cone_angle_deg": 5,
             "deflection": {"phi_deg": 1.0}},
            {"motion": "MOTION_TURNTABLE", "freq_hz": 1.0, "cone_angle_deg": 5,
             "axis": "SWING_AXIS_ROLL"}]}
        path = write_json(spec)
        try:
            points = run_json("sweep", "--spec", path)["points"]
        finally:
            os.unlink(path)
        self.assertEqual([p["motion"] for p in points], ["classical", "dual", "attitude", "turntable"])
        self.assertEqual((points[1]["freq_x_hz"], points[1]["freq_y_hz"]), (2.0, 0.5))
        self.assertEqual(points[2]["deflection_deg"], [1.0, 0.0, 0.0])
        self.assertEqual(set(points[3]["axes"]), {"roll"})
        for p in points:
            for axis in p["axes"].values():
                self.assertAlmostEqual(axis["sensitivity_db"], 0.0, delta=0.02)

    def test_points_carry_the_devices_time_constant(self):
        # 1 / (2 pi fc) for a first-order low-pass; the complementary filter's own 2 s.
        out = run_json("sweep", "--preset", "paper-classical", "--freqs", "1", "--replicates",
                       "1", "--device", "lowpass:fc=1.5")
        self.assertAlmostEqual(out["points"][0]["filter_time_constant_s"],
                               1 / (2 * math.pi * 1.5), places=12)
        out = run_json("sweep", "--preset", "paper-classical", "--freqs", "1", "--replicates",
                       "1", "--device", "bw-vg500:filter=complementary")
        self.assertAlmostEqual(out["points"][0]["filter_time_constant_s"], 2.0, delta=0.2)

    def test_compare_shape(self):
        out = run_json("compare", "--freqs", "1,4", "--replicates", "1")
        self.assertEqual([p["freq_hz"] for p in out["points"]], [1.0, 4.0])
        for p in out["points"]:
            self.assertLess(abs(p["roll_deviation_db"]), 0.26)
            self.assertLess(abs(p["pitch_deviation_db"]), 0.26)


class IdentifyTest(UsageErrorCase):
    """`conelab identify` on campaigns of reference devices whose response is known exactly."""

    FREQS = "0.2,0.5,1,1.5,2,2.5,3,3.5,4"
    DT = 1e-3  # the twin's physics step: the discretised filters' bias is O((2 pi f dt)^2)

    def identify(self, device):
        sweep = run_json("sweep", "--preset", "paper-classical", "--freqs", self.FREQS,
                         "--replicates", "1", "--device", device)
        path = write_json(sweep)
        try:
            return run_json("identify", "--input", path)["axes"]
        finally:
            os.unlink(path)

    def tolerance(self, value, u, f_hz):
        return max(3 * u, (2 * math.pi * f_hz * self.DT) ** 2 * abs(value))

    def test_first_order_profile_and_a_scale_factor(self):
        sweep = run_json("sweep", "--preset", "paper-classical", "--freqs", self.FREQS,
                         "--replicates", "1", "--device", "lowpass:fc=1.5")
        # A device reading 0.05 dB high everywhere (a scale-factor error) has the same bandwidth:
        # the model's DC gain takes the offset.
        for p in sweep["points"]:
            for axis in p["axes"].values():
                axis["sensitivity_db"] += 0.05
        path = write_json(sweep)
        try:
            shifted = run_json("identify", "--input", path)["axes"]
        finally:
            os.unlink(path)
        for axis in shifted.values():
            self.assertAlmostEqual(axis["dc_gain_db"], 0.05, delta=3 * axis["dc_gain_u_db"])
            self.assertAlmostEqual(axis["bandwidth_hz"], 1.5,
                                   delta=self.tolerance(1.5, axis["bandwidth_u_hz"], 1.5))
        for axis in self.identify("lowpass:fc=1.5").values():
            self.assertEqual(axis["order"], 1)
            self.assertIsNone(axis["damping"])
            self.assertAlmostEqual(axis["bandwidth_hz"], 1.5,
                                   delta=self.tolerance(1.5, axis["bandwidth_u_hz"], 1.5))
            self.assertLess(abs(axis["delay_s"]), 3 * axis["delay_u_s"])

    def test_second_order_profile(self):
        fn, zeta = 2.0, 0.5
        bandwidth = fn * math.sqrt(1 - 2 * zeta ** 2 + math.sqrt((1 - 2 * zeta ** 2) ** 2 + 1))
        for axis in self.identify(f"lowpass2:fn={fn},zeta={zeta}").values():
            self.assertEqual(axis["order"], 2)
            self.assertAlmostEqual(axis["bandwidth_hz"], bandwidth,
                                   delta=self.tolerance(bandwidth, axis["bandwidth_u_hz"], fn))
            self.assertAlmostEqual(axis["damping"], zeta,
                                   delta=self.tolerance(zeta, axis["damping_u"], fn))
            self.assertLess(abs(axis["delay_s"]), 3 * axis["delay_u_s"])
            self.assertEqual(set(axis) >= {"order", "bandwidth_hz", "bandwidth_u_hz", "damping",
                                           "delay_s", "delay_u_s"}, True)

    def test_bad_input(self):
        self.assert_usage_error(["identify"], "--input is required")
        self.assert_usage_error(["identify", "--input", "/no/such/file.json"], "/no/such/file.json")
        path = write_json({"points": 3})
        try:
            self.assert_usage_error(["identify", "--input", path], "no \"points\" array")
        finally:
            os.unlink(path)
        # The ideal device does not fall: no bandwidth to identify.
        ideal = run_json("sweep", "--preset", "paper-classical", "--freqs", "0.5,1,2,4",
                         "--replicates", "1", "--device", "ideal")
        path = write_json(ideal)
        try:
            self.assert_usage_error(["identify", "--input", path], "bandwidth is not determined",
                                    "4 Hz")
        finally:
            os.unlink(path)
        ideal["points"][0]["axes"]["roll"]["sensitivity_u_db"] = -1
        path = write_json(ideal)
        try:
            self.assert_usage_error(["identify", "--input", path],
                                    "points[0].axes.roll.sensitivity_u_db must be a number >= 0")
        finally:
            os.unlink(path)
        path = write_json({"points": [{"axes": {"roll": {"freq_hz": 1, "sensitivity_db": 0,
                                                          "phase_deg": 0}}}]})
        try:
            self.assert_usage_error(["identify", "--input", path, "--order", "2"], "roll",
                                    "needs at least 3 distinct frequencies")
            self.assert_usage_error(["identify", "--input", path, "--order", "3"], "--order")
        finally:
            os.unlink(path)


class SimulationBadInputTest(UsageErrorCase):
    def test_unknown_device(self):
        self.assert_usage_error(["simulate", "--motion", "classical", "--cone-angle", "3",
                                 "--freq", "1", "--device", "gyro9000"], "--device", "gyro9000",
                                "bw-vg500")

    def test_cone_beyond_envelope_names_the_limit(self):
        self.assert_usage_error(["simulate", "--motion", "classical", "--cone-angle", "12",
                                 "--freq", "4"], "--cone-angle", "leg_speed", "at most")

    def test_periods(self):
        self.assert_usage_error(["simulate", "--motion", "classical", "--cone-angle", "3",
                                 "--freq", "1", "--periods", "0"], "--periods", "[1, 10000]")

    def test_bad_spec_file_names_line_and_field(self):
        path = write_json({"points": [{"motion": "MOTION_CLASSICAL", "freq_hz": 1,
                                       "cone_angle_deg": 2},
                                      {"motion": "MOTION_CLASSICAL", "freq_hz": -3,
                                       "cone_angle_deg": 2}]})
        try:
            self.assert_usage_error(["sweep", "--spec", path], path, "line ",
                                    "points[1].freq_hz")
        finally:
            os.unlink(path)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            f.write('{"points": [\n  {"motion": "MOTION_CLASSICAL" "freq_hz": 1}]}')
        try:
            self.assert_usage_error(["sweep", "--spec", f.name], "line 2, column")
        finally:
            os.unlink(f.name)

    def test_preset_and_frequencies(self):
        self.assert_usage_error(["sweep", "--preset", "paper-nothing"], "--preset", "paper-classical")
        self.assert_usage_error(["sweep", "--preset", "paper-classical", "--freqs", "0.55"],
                                "--freqs", "0.55")
        self.assert_usage_error(["sweep"], "--preset", "--spec")


class HelpTest(unittest.TestCase):
    def test_help_describes_every_option_with_its_unit(self):
        # The top-level help: every command on a line of its own, in one screen
        code, out, _ = run("--help")
        self.assertEqual(code, 0)
        for command in ("motion sample", "kinematics geometry", "kinematics ik", "kinematics fk",
                        "kinematics envelope", "simulate", "campaign submit", "lab submit", "report",
                        "lab report", "identify", "stream"):
            self.assertRegex(out, r"\n  %s  " % command, command)
        self.assertLess(len(out.splitlines()), 80)
        self.assertLessEqual(max(len(line) for line in out.splitlines()), 100)
        # ... each command's own help: every option with its unit
        code, out, _ = run("simulate", "--help")
        self.assertEqual(code, 0)
        for text in ("--cone-angle DEG", "[deg]", "[Hz]", "[m]", "--geometry FILE", "--json"):
            self.assertIn(text, out)
        code, out, _ = run("kinematics", "envelope", "--help")
        self.assertEqual(code, 0)
        self.assertIn("--pivot X,Y,Z", out)


if __name__ == "__main__":
    unittest.main()
