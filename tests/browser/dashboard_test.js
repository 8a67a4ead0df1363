// The rig server's dashboard in a real browser: Debian's chromium, headless, driven by
// puppeteer-core, against a real conelab-rigd (--http on loopback) with a real campaign.
// Every page loads without console errors; the S(f) plot draws the API's numbers; the
// campaigns page filters and pages; a viewer's cancel is refused; screenshots go to
// $CONELAB_SCREENSHOTS. Environment (CTest): CONELAB_BIN, CONELAB_RIGD, CONELAB_DDS_DOMAIN,
// CONELAB_NODE_MODULES, CONELAB_SCREENSHOTS, CYCLONEDDS_URI.
"use strict";

const assert = require("node:assert/strict");
const {execFileSync, spawn} = require("node:child_process");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const readline = require("node:readline");
const puppeteer = require(path.join(process.env.CONELAB_NODE_MODULES, "puppeteer-core"));

const BIN = process.env.CONELAB_BIN;
const RIGD = process.env.CONELAB_RIGD;
const SHOTS = process.env.CONELAB_SCREENSHOTS;
const CHROMIUM = process.env.CONELAB_CHROMIUM || "/usr/bin/chromium";

function token(name, role) {
  return JSON.parse(execFileSync(BIN, ["token", "new", "--name", name, "--role", role, "--json"]));
}

// A server on ephemeral loopback ports, its gRPC and HTTP lines read: {proc, target, http}.
function startServer(binary, args) {
  return new Promise((resolve, reject) => {
    const proc = spawn(binary, [...args, "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0"],
                       {stdio: ["ignore", "pipe", "inherit"]});
    const lines = [];
    readline.createInterface({input: proc.stdout}).on("line", line => {
      lines.push(line);
      if (lines.length === 2) resolve({proc, target: lines[0].split(" ").pop(), http: "http://" + lines[1].split(" ").pop()});
    });
    proc.on("exit", code => reject(new Error("conelab-rigd exited " + code)));
  });
}

function cli(target, operator, ...args) {
  const tokenFile = path.join(os.tmpdir(), `conelab-browser-${process.pid}.token`);
  fs.writeFileSync(tokenFile, operator);
  return JSON.parse(execFileSync(BIN, [...args, "--server", target, "--token-file", tokenFile, "--json"]));
}

async function main() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "conelab-browser-"));
  const viewer = token("vera", "viewer");
  const operator = token("otto", "operator");
  const config = path.join(dir, "rigd.json");
  fs.writeFileSync(config, JSON.stringify({plaintext: true, tokens: [viewer.entry, operator.entry]}));
  const rig = await startServer(RIGD, ["--db", path.join(dir, "web.db"), "--config", config, "--dds-domain",
                                      process.env.CONELAB_DDS_DOMAIN, "--pacing", "fast", "--rig-id", "rig-browser"]);
  const browser = await puppeteer.launch({executablePath: CHROMIUM, headless: true,
                                          args: ["--no-sandbox", "--disable-gpu"]});
  try {
    // Two finished campaigns and the results the API has for the first.
    const first = cli(rig.target, operator.token, "campaign", "submit", "--preset", "paper-classical",
                      "--freqs", "0.5,1,2,3,4", "--replicates", "2").campaign_id;
    const second = cli(rig.target, operator.token, "campaign", "submit", "--preset", "paper-classical",
                       "--freqs", "1", "--replicates", "1").campaign_id;
    for (const id of [first, second]) cli(rig.target, operator.token, "campaign", "wait", id);
    const results = await (await fetch(`${rig.http}/api/campaigns/${first}/results`,
                                       {headers: {Authorization: "Bearer " + viewer.token}})).json();

    const page = await browser.newPage();
    await page.setViewport({width: 1280, height: 800});
    const errors = [];
    page.on("console", m => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", e => errors.push(String(e)));
    // The token is the viewer's, kept in the page's localStorage as a user would type it.
    await page.goto(rig.http + "/", {waitUntil: "networkidle0"});
    await page.evaluate(t => localStorage.setItem("conelab-token", t), viewer.token);
    errors.length = 0;  // that first load, without the token, was refused (401)

    const visit = async (route, shot, ready) => {
      await page.goto(rig.http + route, {waitUntil: "networkidle0"});
      await page.waitForFunction(ready, {timeout: 15000});
      await page.screenshot({path: path.join(SHOTS, shot), fullPage: true});
    };
    await visit("/", "rig.png", () => document.querySelector("h1") && document.querySelector("h1").textContent.startsWith("Rig"));
    assert.match(await page.$eval("h1", e => e.textContent), /Rig rig-browser/);

    await visit("/campaigns", "campaigns.png", () => document.querySelectorAll("table tr").length > 1);
    const listed = await page.$$eval("table tr td a", as => as.map(a => a.textContent));
    assert.deepEqual(new Set(listed), new Set([first, second]));
    // Paging: one a page, the next page holds the other
    await visit("/campaigns?page_size=1", "campaigns-page1.png", () => document.querySelectorAll("table tr").length === 2);
    const onFirst = await page.$$eval("table tr td a", as => as.map(a => a.textContent));
    await page.click("#next");
    await page.waitForFunction(() => location.search.includes("page_token"));
    await page.waitForFunction(() => document.querySelectorAll("table tr").length === 2);
    const onSecond = await page.$$eval("table tr td a", as => as.map(a => a.textContent));
    assert.equal(onFirst.length + onSecond.length, 2);
    assert.notDeepEqual(onFirst, onSecond);
    // Filters: no campaign is running
    await visit("/campaigns?state=running", "campaigns-running.png", () => document.querySelector("table"));
    assert.equal(await page.$$eval("table tr", rows => rows.length), 1);

    await visit("/campaigns/" + first, "campaign.png", () => document.querySelectorAll(".plot canvas").length >= 6);
    // The S(f) roll plot draws the API's numbers, in frequency order
    const drawn = JSON.parse(await page.$eval('.plot[data-quantity="sensitivity_db"][data-axis="roll"]',
                                              e => e.dataset.values));
    const expected = results.points.slice().sort((a, b) => a.freq_hz - b.freq_hz)
      .map(p => p.stats.find(s => s.axis === "roll").sensitivity_db);
    assert.deepEqual(drawn, expected);
    assert.match(await page.$eval("#progress", e => e.textContent), /finished, 10 of 10 runs/);
    const titles = await page.$$eval(".plot h3", hs => hs.map(h => h.textContent));
    assert.ok(titles.includes("tilt sensitivity S, roll") && titles.includes("relative drift V_p, pitch"), titles.join("; "));

    // A comparison campaign (cones and turntable swings): one curve per motion, the deviation
    // table, the replicates; the compare page over two campaigns; the trend of the rig's device.
    const specFile = path.join(dir, "comparison.json");
    const point = (motion, f) => ({motion, freq_hz: f, cone_angle_deg: 3, periods: 2, settle_s: 1,
                                   ...(motion === "MOTION_TURNTABLE" ? {axis: "SWING_AXIS_ROLL"} : {})});
    fs.writeFileSync(specFile, JSON.stringify({name: "cone-vs-table", replicates: 2, points: [
      point("MOTION_CLASSICAL", 1), point("MOTION_CLASSICAL", 2), point("MOTION_TURNTABLE", 1), point("MOTION_TURNTABLE", 2)]}));
    const third = cli(rig.target, operator.token, "campaign", "submit", "--spec", specFile).campaign_id;
    cli(rig.target, operator.token, "campaign", "wait", third);
    const api = async route => (await fetch(rig.http + "/api" + route, {headers: {Authorization: "Bearer " + viewer.token}})).json();
    const thirdResults = await api(`/campaigns/${third}/results`);
    await visit("/campaigns/" + third, "campaign-comparison.png", () => document.querySelectorAll(".plot canvas").length >= 6);
    const families = JSON.parse(await page.$eval('.plot[data-quantity="sensitivity_db"][data-axis="roll"]', e => e.dataset.series));
    assert.deepEqual(families, ["classical cone", "turntable swing"]);
    const sOf = (results, motion, f) => results.points.find(p => p.motion === motion && p.freq_hz === f)
      .stats.find(s => s.axis === "roll").sensitivity_db;
    const deviationRows = await page.$$eval("table", ts => {
      const t = ts.find(x => x.textContent.includes("S cone − S turntable [dB]"));
      return t ? [...t.querySelectorAll("tr")].slice(1).map(r => [...r.cells].map(c => c.textContent)) : null;
    });
    assert.ok(deviationRows, "the deviation table");
    for (const [f, axis, , , deviation] of deviationRows) {
      assert.equal(axis, "roll");
      const expected = sOf(thirdResults, "classical", Number(f)) - sOf(thirdResults, "turntable", Number(f));
      assert.ok(Math.abs(Number(deviation) - expected) <= 5e-5 || deviation === expected.toExponential(3),
                `deviation at ${f} Hz: ${deviation} against ${expected}`);
    }
    assert.equal(deviationRows.length, 2);
    assert.match(await page.$eval("#replicates summary", e => e.textContent), /Replicates \([1-9][0-9]* axis results\)/);
    await visit(`/compare?ids=${first},${third}`, "compare.png", () => document.querySelectorAll(".plot canvas").length >= 6);
    const compared = JSON.parse(await page.$eval('.plot[data-quantity="sensitivity_db"][data-axis="roll"]', e => e.dataset.series));
    assert.equal(compared.length, 3, compared.join("; "));  // the first's cones, the third's cones and swings
    await visit("/trend?device_serial=twin-rig-browser&freq=1", "trend.png", () => document.querySelector("#trend canvas"));
    const trend = JSON.parse(await page.$eval("#trend", e => e.dataset.values));
    // The three campaigns with a classical 1 Hz point, each its roll S.
    const firstResults = results;
    const secondResults = await api(`/campaigns/${second}/results`);
    const expectedTrend = [firstResults, secondResults, thirdResults].map(r => sOf(r, "classical", 1));
    assert.deepEqual(trend.slice().sort(), expectedTrend.slice().sort());

    // The live page updates from the DDS streams while a realtime point runs: the running
    // campaign's pose, legs and tilt, several times a second.
    const running = cli(rig.target, operator.token, "campaign", "submit", "--preset", "paper-classical",
                        "--freqs", "1", "--replicates", "1", "--pacing", "realtime").campaign_id;
    await page.goto(rig.http + "/live", {waitUntil: "domcontentloaded"});
    const liveStart = Date.now();
    await page.waitForFunction(id => Number(document.getElementById("main").dataset.events || 0) >= 20 &&
                                     JSON.parse(document.getElementById("main").dataset.last || "{}").campaign_id === id,
                               {timeout: 30000}, running);
    const liveEvents = Number(await page.$eval("#main", e => e.dataset.events));
    const last = JSON.parse(await page.$eval("#main", e => e.dataset.last));
    assert.equal(last.rig_id, "rig-browser");
    assert.equal(last.legs_measured_m.length, 6);
    assert.ok(last.pose_samples > 0 && last.tilt_samples > 0, JSON.stringify(last));
    // The platform's tilt is within the point's cone (the preset's automatic angle, at most 10 deg)
    const cone = 10;
    assert.ok(Math.hypot(last.actual_rpy_deg[0], last.actual_rpy_deg[1]) <= cone * 1.05 + 0.05,
              `actual tilt ${JSON.stringify(last.actual_rpy_deg)} against the ${cone} deg cone`);
    await page.screenshot({path: path.join(SHOTS, "live.png"), fullPage: true});
    const liveRate = liveEvents / ((Date.now() - liveStart) / 1000);
    console.log(`live: ${liveEvents} updates, ${liveRate.toFixed(1)} a second (max_hz 10)`);
    assert.ok(liveRate > 3, `live updates ${liveRate} a second`);
    cli(rig.target, operator.token, "campaign", "cancel", running);

    // Every page so far loaded without a console error
    assert.deepEqual(errors, [], "console errors: " + errors.join("\n"));
    // A viewer may look, not cancel: the API refuses it with 403
    const cancel = await page.evaluate(async id => {
      const r = await fetch(`/api/campaigns/${id}/cancel`, {method: "POST",
        headers: {Authorization: "Bearer " + localStorage.getItem("conelab-token")}});
      return r.status;
    }, first);
    assert.equal(cancel, 403);
    // Without the token the page says why instead of drawing nothing
    await page.evaluate(() => localStorage.removeItem("conelab-token"));
    await visit("/campaigns/" + first, "campaign-no-token.png", () => document.querySelector(".error"));
    assert.match(await page.$eval(".error", e => e.textContent), /401 UNAUTHENTICATED/);
    // The browser logs the refused requests (403, 401), nothing else
    const unexpected = errors.filter(e => !e.includes("status of 403") && !e.includes("status of 401"));
    assert.deepEqual(unexpected, [], "console errors: " + unexpected.join("\n"));
    // The lab server's dashboard over the same rig: its rigs and a lab campaign's plots.
    const labToken = path.join(dir, "lab-operator.token");
    fs.writeFileSync(labToken, operator.token);
    const labConfig = path.join(dir, "labd.json");
    fs.writeFileSync(labConfig, JSON.stringify({plaintext: true, poll_interval_s: 0.1,
      rigs: [{id: "rig-browser", endpoint: rig.target, token_file: labToken}]}));
    const lab = await startServer(process.env.CONELAB_LABD, ["--db", path.join(dir, "lab.db"), "--config", labConfig,
                                                             "--dds-domain", process.env.CONELAB_DDS_DOMAIN]);
    try {
      const labCli = (...args) => JSON.parse(execFileSync(BIN, ["lab", ...args, "--server", lab.target, "--json"]));
      const deadline = Date.now() + 60000;
      while (Date.now() < deadline && labCli("rigs").rigs[0].health !== "good") await new Promise(r => setTimeout(r, 200));
      const labId = labCli("submit", "--preset", "paper-classical", "--freqs", "1,2,4", "--replicates", "2",
                           "--pacing", "fast").campaign_id;
      try { execFileSync(BIN, ["lab", "wait", labId, "--server", lab.target]); } catch (e) { throw new Error("lab wait: " + e); }
      const labResults = labCli("results", labId);
      errors.length = 0;
      await page.goto(lab.http + "/", {waitUntil: "networkidle0"});
      await page.waitForFunction(() => document.querySelectorAll("table tr").length > 1, {timeout: 15000});
      await page.screenshot({path: path.join(SHOTS, "lab-rigs.png"), fullPage: true});
      assert.match(await page.$eval("table", t => t.textContent), /rig-browser.*good/);
      await page.goto(lab.http + "/campaigns/" + labId, {waitUntil: "networkidle0"});
      await page.waitForFunction(() => document.querySelectorAll(".plot canvas").length >= 6, {timeout: 15000});
      await page.screenshot({path: path.join(SHOTS, "lab-campaign.png"), fullPage: true});
      const labDrawn = JSON.parse(await page.$eval('.plot[data-quantity="sensitivity_db"][data-axis="pitch"]',
                                                   e => e.dataset.values));
      assert.deepEqual(labDrawn, labResults.points.slice().sort((a, b) => a.freq_hz - b.freq_hz)
        .map(p => p.axes.pitch.sensitivity_db));
      assert.match(await page.$eval("#progress", e => e.textContent), /finished, 3 of 3 points on rig-browser/);
      assert.deepEqual(errors, [], "console errors on the lab's pages: " + errors.join("\n"));
    } finally {
      lab.proc.kill("SIGTERM");
    }
    console.log(`dashboard: every page loaded; S(f) roll drew ${drawn.length} points equal to the API's; ` +
                `screenshots in ${SHOTS}`);
  } finally {
    await browser.close();
    rig.proc.kill("SIGTERM");
  }
}

main().catch(e => {
  console.error(e);
  process.exit(1);
});
