// The campaign page's load time in a real browser: conelab-rigd (fast pacing, --http on
// loopback) runs paper-classical with 5 replicates (40 points), then Debian's headless chromium
// at 1280x800 loads /campaigns/ID RUNS times; prints each load from navigation to the six plots
// and the table drawn.
//
//   node bench/page_bench.js BUILD_DIR [RUNS]
// (puppeteer-core from BUILD_DIR/browser/node_modules: the browser test's `npm ci` puts it there)
"use strict";

const {execFileSync, spawn} = require("node:child_process");
const fs = require("node:fs");
const os = require("node:os");
const path = require("node:path");
const readline = require("node:readline");

const build = path.resolve(process.argv[2] || "build");
const runs = Number(process.argv[3] || 5);
const puppeteer = require(path.join(build, "browser", "node_modules", "puppeteer-core"));
process.env.CYCLONEDDS_URI = process.env.CYCLONEDDS_URI ||
  "file://" + path.join(__dirname, "..", "deploy", "cyclonedds-loopback.xml");

function start(dir) {
  return new Promise((resolve, reject) => {
    const proc = spawn(path.join(build, "server", "conelab-rigd"),
                       ["--db", path.join(dir, "page.db"), "--plaintext", "--pacing", "fast", "--dds-domain", "85",
                        "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0"], {stdio: ["ignore", "pipe", "inherit"]});
    const lines = [];
    readline.createInterface({input: proc.stdout}).on("line", line => {
      lines.push(line);
      if (lines.length === 2) resolve({proc, target: lines[0].split(" ").pop(), http: "http://" + lines[1].split(" ").pop()});
    });
    proc.on("exit", code => reject(new Error("conelab-rigd exited " + code)));
  });
}

async function main() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "conelab-page-"));
  const rig = await start(dir);
  const cli = (...args) => JSON.parse(execFileSync(path.join(build, "clients", "cpp", "conelab"),
                                                   [...args, "--server", rig.target, "--json"]));
  const browser = await puppeteer.launch({executablePath: process.env.CONELAB_CHROMIUM || "/usr/bin/chromium",
                                          headless: true, args: ["--no-sandbox", "--disable-gpu"]});
  try {
    const id = cli("campaign", "submit", "--preset", "paper-classical", "--replicates", "5").campaign_id;
    cli("campaign", "wait", id);
    const page = await browser.newPage();
    await page.setViewport({width: 1280, height: 800});
    const times = [];
    for (let i = 0; i < runs; ++i) {
      const t0 = Date.now();
      await page.goto(`${rig.http}/campaigns/${id}`, {waitUntil: "domcontentloaded"});
      await page.waitForFunction(() => document.querySelectorAll(".plot canvas").length >= 6 &&
                                       document.querySelectorAll("table tr").length > 80, {timeout: 60000});
      times.push((Date.now() - t0) / 1000);
    }
    console.log(`campaign page, 40 points x 5 replicates, 1280x800: ${times.map(t => t.toFixed(2)).join(", ")} s`);
  } finally {
    await browser.close();
    rig.proc.kill("SIGTERM");
  }
}

main().catch(e => {
  console.error(e);
  process.exit(1);
});
