"""The CLI's human output and ids against a real rig server: campaign ids by unique prefix (as
git takes commits), readable times, a unit in every column header, no negative zeros, the std
column only where replicates give one."""
import json
import os
import re
import subprocess
import tempfile
import unittest
from datetime import datetime, timezone

from harness import BIN, Server

IDEAL_SPEC = {"name": "ideal", "device": "ideal", "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 1.0, "cone_angle_deg": 3, "periods": 2, "settle_s": 0}]}


def cli(server, *args, check=True):
    r = subprocess.run([BIN, *args, "--server", server.target], capture_output=True, text=True, timeout=120)
    if check and r.returncode != 0:
        raise AssertionError(f"{args} exited {r.returncode}: {r.stderr}")
    return r


class CliOutputTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        cls.server = Server(os.path.join(cls.dir.name, "x.db"))
        rig = cls.server.client
        cls.one = rig.submit(spec=IDEAL_SPEC)
        cls.three = rig.submit(spec=dict(IDEAL_SPEC, replicates=3))
        for cid in (cls.one, cls.three):
            assert rig.wait(cid)["state"] == "finished"

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.dir.cleanup()

    def test_campaign_ids_by_unique_prefix(self):
        a, b = self.one, self.three
        shared = 0
        while a[shared] == b[shared]:
            shared += 1
        unique = a[:shared + 1]
        # GIVEN a prefix only one campaign has, with or without "cmp-": THEN it names that one
        for given in (unique, unique[len("cmp-"):]):
            if not given:
                continue
            shown = json.loads(cli(self.server, "campaign", "show", given, "--json").stdout)
            self.assertEqual(shown["campaign_id"], a, given)
        full = json.loads(cli(self.server, "campaign", "results", a, "--json").stdout)
        by_prefix = json.loads(cli(self.server, "campaign", "results", unique, "--json").stdout)
        self.assertEqual(by_prefix, full)
        # Ids are lower-case: a prefix in capitals finds them too.
        shown = json.loads(cli(self.server, "campaign", "show", unique.upper(), "--json").stdout)
        self.assertEqual(shown["campaign_id"], a)
        # A prefix both share is bad input naming both; one nobody has is not found.
        r = cli(self.server, "campaign", "show", a[:shared], check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("is ambiguous", r.stderr)
        self.assertIn(a, r.stderr)
        self.assertIn(b, r.stderr)
        r = cli(self.server, "campaign", "show", "cmp-zzzz", check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("not found", r.stderr)

    def test_show_and_list_print_readable_times(self):
        shown = json.loads(cli(self.server, "campaign", "show", self.one, "--json").stdout)
        text = cli(self.server, "campaign", "show", self.one).stdout
        expected = datetime.fromtimestamp(int(shown["submitted_unix_s"]), timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
        self.assertRegex(text, r"(?m)^submitted \(UTC\): +" + re.escape(expected) + "$")
        self.assertNotIn("_unix_s", text)
        listed = cli(self.server, "campaign", "list").stdout.splitlines()
        self.assertIn("submitted (UTC)", listed[0])
        self.assertIn("device serial", listed[0])
        row = [line for line in listed if line.startswith(self.one)][0]
        self.assertIn(expected, row)
        self.assertIn("twin-rig-test", row)

    def test_results_table_has_units_no_negative_zero_and_std_only_with_replicates(self):
        one = cli(self.server, "campaign", "results", self.one).stdout
        three = cli(self.server, "campaign", "results", self.three).stdout
        for text in (one, three):
            header = text.splitlines()[1]
            for column in ("#", "fx [Hz]", "cone [°]", "roll S [dB]", "u [dB]", "phase [°]", "u [°]",
                           "V_p [%/s]", "u [%/s]", "pitch S [dB]"):
                self.assertIn(column, header)
            # the point's frequency with every digit it was given (1.0 Hz: "1")
            self.assertRegex(text.splitlines()[2], r"^ *0  classical +1 +1 +3\.000 ")
            # The ideal device reads S within 1e-6 dB of 0: printed as 0.0000, never -0.0000.
            self.assertNotRegex(text, r"-0\.0+(?![0-9])")
            self.assertRegex(text, r"\| +0\.0000 ")
        self.assertNotIn("std", one.splitlines()[1])
        self.assertIn("one replicate: no std", one)
        for unit in ("dB", "°", "%/s"):
            self.assertEqual(three.splitlines()[1].count("std [%s]" % unit), 2, unit)
        self.assertIn("std: over 3 replicates", three)


if __name__ == "__main__":
    unittest.main()
