"""Calibration reports for real: `conelab report` against a conelab-rigd twin and `conelab lab
report` against a conelab-labd, to self-contained HTML and to PDF printed by Debian's headless
chromium, the PDF then read back with poppler (pdfinfo, pdftotext, pdftoppm).

What is checked: every figure the report prints equals the API's to its printed digits (parsed
back from the results table), the ISO/IEC 17025 §7.8 fields are there, the report id is on every
printed page, the same campaign and fields give the same bytes (HTML and PDF) and only the issue
time changes with --issued-at, nothing in the file reaches off the machine, and bad input is
refused with exit 2 and no file.

Run by CTest with CONELAB_BIN, CONELAB_RIGD, CONELAB_LABD, CONELAB_PYTHONPATH and
CONELAB_DDS_DOMAIN set; CONELAB_SCREENSHOTS (optional): where the PDF's pages go as PNG.
"""
import html.parser
import json
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from harness import BIN, Server  # noqa: E402
from test_lab import LabServer  # noqa: E402

# A cone and a turntable swing at two frequencies, two replicates each: the deviation table.
SPEC = {"name": "report-check", "device": "bw-vg500", "replicates": 2, "seed": 7, "points": [
    {"motion": "MOTION_CLASSICAL", "freq_hz": 0.5, "cone_angle_deg": 3, "periods": 2, "settle_s": 1},
    {"motion": "MOTION_CLASSICAL", "freq_hz": 2.0, "cone_angle_deg": 3, "periods": 4, "settle_s": 1},
    {"motion": "MOTION_TURNTABLE", "axis": "SWING_AXIS_ROLL", "freq_hz": 0.5, "cone_angle_deg": 3,
     "periods": 2, "settle_s": 1},
    {"motion": "MOTION_TURNTABLE", "axis": "SWING_AXIS_ROLL", "freq_hz": 2.0, "cone_angle_deg": 3,
     "periods": 4, "settle_s": 1}]}

ISSUED = "2100-01-01T10:00:00Z"  # after any campaign a test runs: an issue time is not before it
TRACEABILITY = "Leg encoders: certificate LAB-ENC-0042 (test statement)"


class ResultsTable(html.parser.HTMLParser):
    """The rows of the report's results table (<table class="results">), as lists of cell text."""

    def __init__(self):
        super().__init__()
        self.rows, self._in, self._row, self._cell = [], False, None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table" and ("class", "results") in attrs:
            self._in = True
        elif self._in and tag == "tr":
            self._row = []
        elif self._in and tag == "td":
            self._cell = ""

    def handle_endtag(self, tag):
        if tag == "table" and self._in:
            self._in = False
        elif self._in and tag == "tr" and self._row:
            self.rows.append(self._row)
        elif self._in and tag == "td" and self._cell is not None:
            self._row.append(self._cell)
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def value_and_u(cell):
    """('-5.9412 ± 0.0021 k 2.87') -> (value, U, decimals printed); the k is optional."""
    value, rest = cell.split(" ± ")
    u = rest.split(" k ")[0]
    decimals = len(value.split(".")[1]) if "." in value else 0
    return float(value), float(u), decimals


def k_of(cell):
    return float(cell.split(" k ")[1])


class ReportTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        config = os.path.join(self.dir.name, "rig.json")
        with open(config, "w") as f:
            json.dump({"traceability": TRACEABILITY}, f)
        self.rig = Server(os.path.join(self.dir.name, "rig.db"),
                          args=("--config", config, "--rig-id", "rig-report"))
        self.lab = None

    def tearDown(self):
        if self.lab is not None and self.lab.proc.poll() is None:
            self.lab.stop()
        self.rig.stop()
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def run_cli(self, *args, env=None):
        return subprocess.run([BIN, *args], capture_output=True, text=True, timeout=300,
                              env={**os.environ, **(env or {})})

    def report(self, cid, out, *extra, lab=False, env=None, issued=ISSUED):
        server = self.lab.target if lab else self.rig.target
        command = (["lab", "report"] if lab else ["report"]) + [
            cid, "--server", server, "--out", out, "--issued-at", issued, "--json", *extra]
        proc = self.run_cli(*command, env=env)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        return json.loads(proc.stdout)

    def finished_campaign(self):
        spec = self.path("spec.json")
        with open(spec, "w") as f:
            json.dump(SPEC, f)
        proc = self.run_cli("campaign", "submit", "--spec", spec, "--server", self.rig.target,
                            "--json")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        cid = json.loads(proc.stdout)["campaign_id"]
        self.assertEqual(self.run_cli("campaign", "wait", cid, "--server", self.rig.target).returncode, 0)
        results = json.loads(self.run_cli("campaign", "results", cid, "--server", self.rig.target,
                                          "--json").stdout)
        return cid, results

    def assert_figures_equal(self, html_text, points):
        """Every S, phase, V_p and offset of the report's table is the API's to its printed
        digits; every axis of every point with statistics has its row."""
        table = ResultsTable()
        table.feed(html_text)
        expected = {(p["point_index"], axis): stats for p in points
                    for axis, stats in p["axes"].items()}
        seen = set()
        for row in table.rows:
            point, axis = int(row[0]), row[3]
            stats = expected[(point, axis)]
            self.assertEqual(int(row[4]), stats["replicates"])
            for cell, key in ((row[5], "sensitivity_db"), (row[6], "phase_deg"),
                              (row[7], "relative_drift_pct_s"), (row[8], "tilt_offset_deg")):
                value, u, decimals = value_and_u(cell)
                half = 0.5 * 10 ** -decimals + 1e-12
                self.assertLessEqual(abs(value - stats[key]), half, (point, axis, key, cell))
                self.assertLessEqual(abs(u - stats["uncertainty"][key]["expanded"]), half,
                                     (point, axis, key, cell))
                # each U with its own coverage factor
                self.assertAlmostEqual(k_of(cell), stats["uncertainty"][key]["coverage_factor"], places=2)
            seen.add((point, axis))
        self.assertEqual(seen, set(expected))

    def assert_offline(self, html_text):
        """Nothing to load: no script, no link, no source, no URL but the SVG namespace."""
        self.assertNotIn("<script", html_text)
        self.assertNotRegex(html_text, r"<(link|img|iframe|object)\b")
        self.assertNotRegex(html_text, r"\bsrc=")
        urls = set(re.findall(r"https?://[^\s\"'<>)]+", html_text))
        self.assertLessEqual(urls, {"http://www.w3.org/2000/svg"})

    def test_html_report_of_a_rig_campaign(self):
        cid, results = self.finished_campaign()
        out = self.path("a.html")
        j = self.report(cid, out, "--authorized-by", "A. Metrologist", "--lab-name", "Test Lab",
                        "--lab-address", "1 Test Street", "--customer", "ACME Sensors")
        self.assertTrue(j["report_id"].startswith("CR-" + cid + "-"), j)
        self.assertEqual(j["format"], "html")
        with open(out, encoding="utf-8") as f:
            text = f.read()
        self.assert_offline(text)
        self.assert_figures_equal(text, results["points"])
        # The §7.8 fields.
        for field in ("Calibration report", "Test Lab", "ACME Sensors", "A. Metrologist", ISSUED,
                      j["report_id"], "rig-report", "twin-rig-report", "bw-vg500",
                      "Reference and traceability", "none: the rig is a simulation", TRACEABILITY,
                      "Measurement uncertainty", "U = k·u", "campaign seed", "conelab 0.",
                      "End of report", "Simulation:"):
            self.assertIn(field, text, field)
        self.assertNotIn("Incomplete", text)
        # Six plots (S, phase, V_p by axis), each with the cone's and the turntable's series
        # where the axis has them, titled and labelled with units.
        self.assertEqual(text.count("<svg"), 6)
        for title in ("tilt sensitivity S, roll", "phase, pitch", "relative drift V_p, roll"):
            self.assertIn("<title>" + title + "</title>", text)
        self.assertIn("tilt sensitivity S [dB]", text)
        self.assertIn("frequency [Hz]", text)
        self.assertIn('data-label="turntable swing"', text)
        # The cone against the turntable at each frequency: S cone - S turntable, roll.
        for f in (0.5, 2.0):
            cone = next(p for p in results["points"] if p["motion"] == "classical" and p["freq_hz"] == f)
            table = next(p for p in results["points"] if p["motion"] == "turntable" and p["freq_hz"] == f)
            deviation = cone["axes"]["roll"]["sensitivity_db"] - table["axes"]["roll"]["sensitivity_db"]
            row = re.search(r"<tr><td>%s</td><td>roll</td><td>[^<]+</td><td>[^<]+</td><td>([^<]+)</td>" %
                            re.escape("%.10g" % f), text)
            self.assertIsNotNone(row, f)
            value, _, decimals = value_and_u(row.group(1))
            self.assertLessEqual(abs(value - deviation), 0.5 * 10 ** -decimals + 1e-12)

        # The same campaign and fields: the same bytes, and the same id.
        again = self.report(cid, self.path("b.html"), "--authorized-by", "A. Metrologist",
                            "--lab-name", "Test Lab", "--lab-address", "1 Test Street", "--customer", "ACME Sensors")
        self.assertEqual(again["report_id"], j["report_id"])
        with open(self.path("b.html"), "rb") as f:
            self.assertEqual(f.read(), text.encode())
        # Another issue time changes the issue time and nothing else.
        later = self.report(cid, self.path("c.html"), "--authorized-by", "A. Metrologist",
                            "--lab-name", "Test Lab", "--lab-address", "1 Test Street", "--customer", "ACME Sensors",
                            issued="2100-06-01T08:30:00Z")
        self.assertNotEqual(later["report_id"], j["report_id"])  # a re-issue is another report (§7.8.8)
        with open(self.path("c.html"), encoding="utf-8") as f:
            self.assertEqual(f.read().replace("2100-06-01T08:30:00Z", ISSUED).replace(later["report_id"], j["report_id"]),
                             text)
        # SOURCE_DATE_EPOCH pins it too (4102480800 = 2100-01-01T10:00:00Z); an issue time before
        # the measurements is refused
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("d.html"),
                            "--json", env={"SOURCE_DATE_EPOCH": "4102480800"})
        self.assertEqual(json.loads(proc.stdout)["issued_utc"], "2100-01-01T10:00:00Z")
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("d.html"),
                            "--issued-at", "2020-01-01T00:00:00Z")
        self.assertEqual(proc.returncode, 2)
        self.assertIn("is before the campaign's end", proc.stderr)
        # Another signer is another report.
        other = self.report(cid, self.path("e.html"), "--authorized-by", "B. Checker", "--lab-name", "Test Lab",
                            "--lab-address", "1 Test Street", "--customer", "ACME Sensors")
        self.assertNotEqual(other["report_id"], j["report_id"])
        with open(self.path("e.html"), encoding="utf-8") as f:
            signed = f.read()
        self.assertIn("B. Checker", signed)
        self.assertNotIn("DRAFT", signed)
        # An authorised report names the laboratory and the customer
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("g.html"),
                            "--authorized-by", "B. Checker", "--issued-at", ISSUED)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("an authorised report names the laboratory", proc.stderr)
        unsigned = self.report(cid, self.path("f.html"))
        with open(self.path("f.html"), encoding="utf-8") as f:
            unsigned_text = f.read()
        self.assertIn("not authorised: a draft", unsigned_text)
        self.assertIn('@bottom-right { content: "DRAFT: not authorised"', unsigned_text)  # on every page
        self.assertIn("<th>laboratory</th><td><span class=\"missing\">not stated</span>", unsigned_text)
        self.assertIn("Draft: not authorised", unsigned_text)
        self.assertEqual(unsigned["authorized_by"], "")
        # The points' short drift protocol (settle 1 s < 5 filter time constants) is a deviation
        self.assertIn("A drift protocol shorter than the method's", text)
        self.assertIn("<th>pacing</th><td>fast", text)

    def test_pdf_report_pages_and_fields(self):
        cid, results = self.finished_campaign()
        out = self.path("r.pdf")
        signer = ("--authorized-by", "A. Metrologist", "--lab-name", "Test Lab", "--lab-address", "1 Test Street",
                  "--customer", "ACME Sensors")
        j = self.report(cid, out, *signer)
        self.assertEqual(j["format"], "pdf")
        with open(out, "rb") as f:
            pdf = f.read()
        self.assertTrue(pdf.startswith(b"%PDF-"))
        # Byte for byte the same when printed again (Chromium's own dates pinned to the issue time).
        self.report(cid, self.path("r2.pdf"), *signer)
        with open(self.path("r2.pdf"), "rb") as f:
            self.assertEqual(f.read(), pdf)
        self.assertIn(b"/CreationDate (D:21000101100000+00'00')", pdf)
        info = subprocess.run(["pdfinfo", out], capture_output=True, text=True, check=True).stdout
        pages = int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))
        self.assertGreaterEqual(pages, 2)
        text = subprocess.run(["pdftotext", "-layout", out, "-"], capture_output=True, text=True,
                              check=True).stdout
        page_texts = text.split("\f")[:pages]
        for i, page in enumerate(page_texts, start=1):
            self.assertIn(f"{j['report_id']} · page {i} of {pages}", page, f"page {i}")
            self.assertIn("Issued " + ISSUED, page, f"page {i}")
        for field in ("Calibration report", "Test Lab", "A. Metrologist", "Reference and traceability",
                      "Measurement uncertainty", "End of report", "tilt sensitivity S, roll"):
            self.assertIn(field, text, field)
        # The pages render (poppler) and are not blank.
        png_dir = os.environ.get("CONELAB_SCREENSHOTS") or self.path("png")
        os.makedirs(png_dir, exist_ok=True)
        prefix = os.path.join(png_dir, "report-page")
        for old in os.listdir(png_dir):  # a longer report's pages from an earlier run
            if old.startswith("report-page"):
                os.remove(os.path.join(png_dir, old))
        subprocess.run(["pdftoppm", "-r", "60", "-png", out, prefix], check=True, timeout=120)
        rendered = sorted(p for p in os.listdir(png_dir) if p.startswith("report-page"))
        self.assertEqual(len(rendered), pages, rendered)
        for name in rendered:
            self.assertGreater(os.path.getsize(os.path.join(png_dir, name)), 5000, name)

    def test_a_campaign_without_results_cannot_be_authorised(self):
        proc = self.run_cli("campaign", "submit", "--preset", "paper-classical", "--pacing", "realtime",
                            "--server", self.rig.target, "--json")
        cid = json.loads(proc.stdout)["campaign_id"]
        self.run_cli("campaign", "cancel", cid, "--server", self.rig.target)
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("none.html"),
                            "--authorized-by", "A. Metrologist", "--lab-name", "L", "--lab-address", "A",
                            "--customer", "C", "--issued-at", "2100-01-01T00:00:00Z")
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertIn("nothing to authorise", proc.stderr)
        self.assertFalse(os.path.exists(self.path("none.html")))

    def test_an_unfinished_campaign_says_so(self):
        # Realtime pacing: the report is made while it runs.
        proc = self.run_cli("campaign", "submit", "--preset", "paper-classical", "--pacing", "realtime",
                            "--server", self.rig.target, "--json")
        cid = json.loads(proc.stdout)["campaign_id"]
        j = self.report(cid, self.path("running.html"))
        self.assertIn(j["state"], ("queued", "running"))
        with open(self.path("running.html"), encoding="utf-8") as f:
            text = f.read()
        self.assertIn("Incomplete: the campaign is " + j["state"], text)
        self.assertIn("the campaign did not finish", text)
        self.run_cli("campaign", "cancel", cid, "--server", self.rig.target)

    def test_bad_input_is_refused_and_leaves_no_file(self):
        cid, _ = self.finished_campaign()
        cases = [
            (["--out", self.path("x.txt")], "--out must name a .html or a .pdf file"),
            ([], "--out is required"),
            (["--out", self.path("x.html"), "--issued-at", "2026-02-30T10:00:00Z"], "no such date"),
            (["--out", self.path("x.html"), "--issued-at", "yesterday"], "YYYY-MM-DDTHH:MM:SSZ"),
            (["--out", self.path("x.html"), "--lab-name", "a\tb"], "--lab-name: no control characters"),
            (["--out", self.path("x.html"), "--customer", "c" * 600], "--customer: at most 512 bytes"),
            (["--out", self.path("no/such/dir/x.html")], "cannot write"),
            (["--out", self.path("x.html"), "--authorized-by", "   ", "--lab-name", "L"], "--authorized-by: a name"),
        ]
        for extra, message in cases:
            proc = self.run_cli("report", cid, "--server", self.rig.target, *extra)
            self.assertEqual(proc.returncode, 2, (extra, proc.stderr))
            self.assertIn(message, proc.stderr, extra)
        proc = self.run_cli("report", "cmp-nosuch", "--server", self.rig.target, "--out", self.path("x.html"))
        self.assertEqual(proc.returncode, 2, proc.stderr)
        self.assertIn("cmp-nosuch", proc.stderr)
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("x.pdf"),
                            env={"CONELAB_CHROMIUM": "/nonexistent/chromium"})
        self.assertEqual(proc.returncode, 1, proc.stderr)
        self.assertIn("cannot run /nonexistent/chromium ($CONELAB_CHROMIUM): not an executable file", proc.stderr)
        proc = self.run_cli("report", cid, "--server", self.rig.target, "--out", self.path("x.html"),
                            env={"SOURCE_DATE_EPOCH": "soon"})
        self.assertEqual(proc.returncode, 2)
        self.assertIn("SOURCE_DATE_EPOCH", proc.stderr)
        leftovers = [n for n in os.listdir(self.dir.name) if n.startswith("x.")]
        self.assertEqual(leftovers, [])

    def test_lab_report_names_each_rig_and_seed(self):
        self.lab = LabServer(self.path("lab.db"), {"rig-report": self.rig.target})
        self.lab.wait_rigs_good(1)
        spec = self.path("lab-spec.json")
        with open(spec, "w") as f:
            json.dump(SPEC, f)
        cid = self.lab.cli_json("submit", "--spec", spec, "--pacing", "fast")["campaign_id"]
        self.lab.cli("wait", cid)
        results = self.lab.cli_json("results", cid)
        j = self.report(cid, self.path("lab.html"), "--authorized-by", "A. Metrologist", "--lab-name", "Test Lab",
                        "--lab-address", "1 Test Street", "--customer", "ACME Sensors", lab=True)
        self.assertTrue(j["report_id"].startswith("CR-" + cid + "-"))
        with open(self.path("lab.html"), encoding="utf-8") as f:
            text = f.read()
        self.assert_offline(text)
        self.assert_figures_equal(text, results["points"])
        self.assertIn("lab server " + self.lab.target, text)
        self.assertIn(TRACEABILITY, text)
        for p in results["points"]:
            for source in p["provenance"]:
                self.assertIn("<td>" + source["seed"] + "</td>", text)
                self.assertIn(source["geometry_digest"], text)
        # The method is the campaign as admitted: its seed and replicates.
        self.assertIn("<th>campaign seed</th><td>7</td>", text)
        self.assertIn("<th>replicates per point</th><td>2</td>", text)


if __name__ == "__main__":
    unittest.main()
