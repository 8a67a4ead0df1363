// The pages of the dashboard of conelab-rigd and conelab-labd: they draw from the JSON under
// /api/ (docs/api.md), the RigService's or LabService's own answers (/api/server says which), so
// what a page shows is what the API says. The bearer token (when
// the server has tokens) is kept in this browser's localStorage and sent as the Authorization
// header; without it a server with tokens answers 401.
"use strict";

const main = document.getElementById("main");
const tokenInput = document.getElementById("token");
tokenInput.value = localStorage.getItem("conelab-token") || "";
tokenInput.addEventListener("change", () => {
  localStorage.setItem("conelab-token", tokenInput.value.trim());
  show();
});

async function api(path) {
  const headers = {};
  const token = localStorage.getItem("conelab-token");
  if (token) headers["Authorization"] = "Bearer " + token;
  const r = await fetch("/api" + path, {headers});
  const body = await r.json();
  if (r.status === 401) throw new Error(`401 ${body.error}: ${body.message} — give a bearer token in the token field above`);
  if (!r.ok) throw new Error(`${r.status} ${body.error}: ${body.message}`);
  return body;
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

function table(headers, rows) {
  const t = el("table");
  t.append(el("tr", {}, ...headers.map(h => el("th", {class: "text"}, h))));
  for (const row of rows) {
    // Counts and indices as whole numbers, measured values to 4 decimals (or exponents).
    t.append(el("tr", {}, ...row.map(c => el("td", {class: typeof c === "number" ? "" : "text"},
                                               c === undefined || c === null ? "–" : typeof c !== "number" ? c
                                               : Number.isInteger(c) ? String(c) : fmt(c)))));
  }
  return t;
}

function fmt(x, digits = 4) {
  if (x === undefined || x === null || Number.isNaN(x)) return "–";
  return Math.abs(x) >= 1e4 || (Math.abs(x) < 1e-3 && x !== 0) ? x.toExponential(3) : x.toFixed(digits);
}

function fail(e) {
  main.replaceChildren(el("p", {class: "error"}, String(e.message || e)));
  document.title = "conelab: error";
}

let serverKind = null;

async function kind() {
  if (serverKind === null) serverKind = (await api("/server")).kind;
  return serverKind;
}

const stateName = s => String(s || "").replace("CAMPAIGN_STATE_", "").toLowerCase();

async function labRigsPage() {
  const r = await api("/rigs");
  document.title = "conelab lab rigs";
  main.replaceChildren(
    el("h1", {}, "Lab rigs"),
    table(["rig", "kind", "health", "state", "lab campaign", "tags", "device serial", "stages", "last check", "fault / error"],
          (r.rigs || []).map(g => [g.rig_id, g.kind, g.health, g.state,
                                   g.campaign_id ? g.campaign_id + (g.running_point_index >= 0 ? `, point ${g.running_point_index}` : "") : "",
                                   (g.tags || []).join(","),
                                   g.device_serial || "", (g.has_hexapod ? "hexapod " : "") + (g.has_turntable ? "turntable" : ""),
                                   g.last_check ? `${g.last_check_passed ? "passed" : "FAILED"}: ${g.last_check}` : "",
                                   g.error || ""])));
}

async function labCampaignsPage() {
  const params = new URLSearchParams(location.search);
  document.title = "conelab lab campaigns";
  const r = await api("/campaigns");
  const f = filtersOf(params);
  const deviceOf = c => ((c.spec || {}).device) || "bw-vg500";
  const shown = (r.campaigns || []).filter(c =>
    (!f.state || stateName(c.state) === f.state) && (!f.name || c.name.includes(f.name)) &&
    (!f.submitter || c.submitter === f.submitter) && (!f.device || deviceOf(c) === f.device) &&
    (!f.after || (c.created_unix_s || 0) >= f.after) && (!f.before || (c.created_unix_s || 0) < f.before));
  // Paged here: the LabService answers with every campaign.
  const pageSize = Math.max(1, Math.min(1000, Number(params.get("page_size")) || 20));
  const page = Math.max(0, Number(params.get("page")) || 0);
  const more = shown.length > (page + 1) * pageSize;
  const next = new URLSearchParams(params);
  next.set("page", String(page + 1));
  main.replaceChildren(el("h1", {}, "Lab campaigns"), filterForm(params, true),
    table(["campaign", "name", "state", "points", "rig", "submitter", "eta [s]"],
          shown.slice(page * pageSize, (page + 1) * pageSize).map(c => [el("a", {href: "/campaigns/" + c.campaign_id}, c.campaign_id), c.name, stateName(c.state),
                          `${c.points_done || 0}/${c.points || 0}`, c.rig_id || "", c.submitter || "",
                          stateName(c.state) === "queued" || stateName(c.state) === "running" ? c.eta_s : ""])),
    more ? el("a", {id: "next", href: "/campaigns?" + next}, "next page") : "");
}

// The campaigns filters: state, name, submitter, device profile and serial, submission dates
// (from and to, UTC days: the API takes seconds since 1970).
const dayStart = d => d ? Date.parse(d + "T00:00:00Z") / 1000 : 0;
function filtersOf(params) {
  return {state: params.get("state") || "", name: params.get("name") || "", submitter: params.get("submitter") || "",
          device: params.get("device") || "", device_serial: params.get("device_serial") || "",
          after: dayStart(params.get("from")), before: params.get("to") ? dayStart(params.get("to")) + 86400 : 0};
}

function filterForm(params, lab = false) {
  const text = (name, label, size = 12) =>
    el("label", {}, label + " ", el("input", {name, size, value: params.get(name) || ""}));
  const day = (name, label) => el("label", {}, label + " ", el("input", {name, type: "date", value: params.get(name) || ""}));
  return el("form", {class: "filters", method: "get", action: "/campaigns"},
    el("label", {}, "state ", (() => {
      const s = el("select", {name: "state"});
      for (const v of ["", "queued", "running", "finished", "cancelled", "failed", "interrupted"]) {
        const o = el("option", {value: v}, v || "any");
        if (v === (params.get("state") || "")) o.selected = true;
        s.append(o);
      }
      return s;
    })()),
    text("name", "name contains"), text("submitter", "submitter", 10), text("device", "device", 10),
    lab ? "" : text("device_serial", "serial", 12), day("from", "from"), day("to", "to"),
    el("button", {type: "submit"}, "filter"));
}

async function rigPage() {
  const r = await api("/rig");
  document.title = `conelab rig ${r.rig_id}`;
  const c = r.counters || {};
  main.replaceChildren(
    el("h1", {}, `Rig ${r.rig_id}`),
    table(["field", "value"], [
      ["backend", r.backend], ["version", r.version], ["device serial", r.device_serial || ""],
      ["stages", (r.no_hexapod ? "" : "hexapod ") + (r.has_turntable ? "turntable" : "")],
      ["servo rate [Hz]", r.servo_rate_hz],
      ["running campaign", r.running_campaign_id
        ? el("span", {}, el("a", {href: "/campaigns/" + r.running_campaign_id}, r.running_campaign_id),
             r.running_point_index >= 0 ? `, point ${r.running_point_index} (` : " (", el("a", {href: "/live"}, "live"), ")")
        : "none"],
      ["queued campaigns", r.queued || 0], ["latched fault", r.fault || "none"],
      ["storage error", r.storage_error || "none"],
      ["realtime cycles / late", `${c.realtime_cycles || 0} / ${c.realtime_late_cycles || 0}`],
    ]),
    el("h2", {}, "Envelope (classical cone, apex 0.1 m above the plate)"),
    table(["f [Hz]", "max cone angle [deg]", "limit"],
          (r.envelope || []).map(e => [e.freq_hz, e.max_cone_angle_deg, e.limiting])));
}

async function campaignsPage() {
  const params = new URLSearchParams(location.search);
  document.title = "conelab campaigns";
  const query = new URLSearchParams();
  for (const k of ["state", "name", "submitter", "device", "device_serial", "page_token"]) {
    if (params.get(k)) query.set(k, params.get(k));
  }
  const f = filtersOf(params);
  if (f.after) query.set("submitted_after_unix_s", String(f.after));
  if (f.before) query.set("submitted_before_unix_s", String(f.before));
  query.set("page_size", params.get("page_size") || "20");
  const r = await api("/campaigns?" + query);
  const form = filterForm(params);
  const rows = (r.campaigns || []).map(c => [
    el("a", {href: "/campaigns/" + c.campaign_id}, c.campaign_id), c.name, c.state.replace("CAMPAIGN_STATE_", "").toLowerCase(),
    `${c.runs_done || 0}/${c.runs_total || 0}`, c.submitter || "", c.device_serial || "",
    c.submitted_unix_s ? new Date(c.submitted_unix_s * 1000).toISOString().replace(".000", "") : ""]);
  const children = [el("h1", {}, "Campaigns"), form,
                    table(["campaign", "name", "state", "runs", "submitter", "device serial", "submitted (UTC)"], rows)];
  if (r.next_page_token) {
    const next = new URLSearchParams(params);
    next.set("page_token", r.next_page_token);
    children.push(el("a", {id: "next", href: "/campaigns?" + next}, "next page"));
  }
  main.replaceChildren(...children);
}

// The rows every plot draws: one per point, axis and quantity, the SQL view point_figures
// (docs/sql.md) of the rig's or the lab's database (/api/campaigns/ID/figures).
const QUANTITIES = [
  {quantity: "sensitivity", key: "sensitivity_db", title: "tilt sensitivity S", unit: "dB"},
  {quantity: "phase", key: "phase_deg", title: "phase", unit: "deg"},
  {quantity: "relative_drift", key: "relative_drift_pct_s", title: "relative drift V_p", unit: "%/s"},
];

// The curve a point belongs to: a dual cone's Y frequency, the motion otherwise.
function familyOf(r) {
  if (r.motion === "dual") return `dual, f_y = ${r.freq_y_hz} Hz`;
  if (r.motion === "turntable") return "turntable swing";
  if (r.motion === "attitude") return "attitude cone";
  return "classical cone";
}
const xOf = r => r.motion === "dual" ? r.freq_x_hz : r.freq_hz;
const PALETTE = ["#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad", "#d35400", "#16a085", "#7f8c8d", "#b7950b"];

// The legend names the curves, not their +U and -U edges (every curve is followed by its two).
function legendOfCurvesOnly(box) {
  // uPlot's legend leaves out the x series here: row i is series i + 1.
  box.querySelectorAll(".u-legend .u-series").forEach((row, i) => { if (i % 3 !== 0) row.style.display = "none"; });
}

// Error bars (±U) at every point of every curve, drawn over the plot: a band needs two points,
// a bar shows one too.
function errorBars(u) {
  const ctx = u.ctx;
  ctx.save();
  for (let s = 1; s + 2 < u.series.length; s += 3) {
    ctx.strokeStyle = u.series[s]._stroke || "#000";
    ctx.lineWidth = 1;
    const [xs, hi, lo] = [u.data[0], u.data[s + 1], u.data[s + 2]];
    for (let i = 0; i < xs.length; ++i) {
      if (hi[i] === null || lo[i] === null) continue;
      const x = u.valToPos(xs[i], "x", true);
      ctx.beginPath();
      ctx.moveTo(x, u.valToPos(hi[i], "y", true));
      ctx.lineTo(x, u.valToPos(lo[i], "y", true));
      ctx.stroke();
    }
  }
  ctx.restore();
}

// A log-frequency axis over whole decades around the data, the same for roll and pitch.
// 1-2-5 steps: the one at or below the lowest frequency to the one at or above the highest (one
// frequency: a step on either side), as the report's plots.
function decades(min, max) {
  const below = v => { const d = 10 ** Math.floor(Math.log10(v) + 1e-9); return [5, 2, 1].map(m => m * d).find(x => x <= v * (1 + 1e-9)) || d; };
  const next = v => { const d = 10 ** Math.floor(Math.log10(v) + 1e-9), m = v / d; return m < 1.5 ? 2 * d : m < 3.5 ? 5 * d : 10 * d; };
  const prev = v => { const d = 10 ** Math.floor(Math.log10(v) + 1e-9), m = v / d; return m < 1.5 ? d / 2 : m < 3.5 ? d : 2 * d; };
  let lo = below(min), hi = below(max);
  if (hi < max * (1 - 1e-9)) hi = next(hi);
  if (hi <= lo * (1 + 1e-9)) { lo = prev(lo); hi = next(hi); }
  const splits = [];
  for (let v = lo; v <= hi * (1 + 1e-9); v = next(v)) splits.push(v);
  return [lo, hi, splits];
}

// One quantity of one axis against frequency (log), one curve per series (`seriesOf` names a
// row's), each with its expanded uncertainty U as a band. data-values holds the first curve's
// values in frequency order (what the browser test checks against the API).
function bodePlot(q, axis, rows, seriesOf = familyOf) {
  const mine = rows.filter(r => r.axis === axis && r.quantity === q.quantity && r.value !== null);
  const names = [...new Set(mine.map(seriesOf))];
  const box = el("div", {class: "plot", "data-quantity": q.key, "data-axis": axis});
  box.append(el("h3", {}, `${q.title}, ${axis}`));
  if (mine.length === 0) {
    box.append(el("p", {class: "note"}, "no points"));
    return box;
  }
  const xs = [...new Set(mine.map(xOf))].sort((a, b) => a - b);
  const data = [xs];
  const series = [{label: "f [Hz]"}];
  const bands = [];
  names.forEach((name, i) => {
    const at = new Map(mine.filter(r => seriesOf(r) === name).map(r => [xOf(r), r]));
    const y = xs.map(x => at.has(x) ? at.get(x).value : null);
    const u = xs.map(x => at.has(x) ? (at.get(x).expanded_u || 0) : null);
    if (i === 0) box.dataset.values = JSON.stringify(y.filter(v => v !== null));
    const color = PALETTE[i % PALETTE.length];
    const base = data.length;
    data.push(y, y.map((v, j) => v === null ? null : v + u[j]), y.map((v, j) => v === null ? null : v - u[j]));
    series.push({label: name, stroke: color, width: 2, points: {show: true, size: 5}, spanGaps: true},
                {label: "", stroke: color + "55", dash: [4, 4], spanGaps: true, points: {show: false}},
                {label: "", stroke: color + "55", dash: [4, 4], spanGaps: true, points: {show: false}});
    bands.push({series: [base + 1, base + 2], fill: color + "1f"});
  });
  box.dataset.series = JSON.stringify(names);
  const allX = rows.filter(r => r.value !== null).map(xOf).filter(x => x > 0);
  const [xmin, xmax, xsplits] = decades(Math.min(...allX), Math.max(...allX));
  new uPlot({
    width: 600, height: 300, title: "",
    scales: {x: {time: false, distr: 3, range: () => [xmin, xmax]}},
    hooks: {draw: [errorBars]},
    axes: [{label: "frequency [Hz]" + (mine.some(r => r.motion === "dual") ? " (dual cones: f_x)" : ""),
            splits: () => xsplits, values: (u, vals) => vals.map(v => v === null || v === undefined ? "" : String(+v.toPrecision(3)))},
           {label: `${q.title} [${q.unit}]`, size: 70}],
    series, bands,
    legend: {live: false},
  }, data, box);
  legendOfCurvesOnly(box);
  return box;
}

function toCsv(rows) {
  const head = ["point_index", "motion", "freq_hz", "freq_x_hz", "freq_y_hz", "cone_angle_deg", "axis",
                "axis_freq_hz", "replicates", "quantity", "value", "u", "expanded_u", "k"];
  const lines = [head.join(",")];
  for (const r of rows) lines.push(head.map(h => r[h] === null || r[h] === undefined ? "" : r[h]).join(","));
  return lines.join("\n") + "\n";
}

// Cone against turntable at the same frequency and axis, with the combined standard u.
function deviationTable(rows) {
  const s = rows.filter(r => r.quantity === "sensitivity" && r.value !== null);
  const out = [];
  for (const c of s.filter(r => r.motion === "classical")) {
    const t = s.find(r => r.motion === "turntable" && r.axis === c.axis && Math.abs(r.freq_hz - c.freq_hz) < 1e-9 * c.freq_hz);
    if (!t) continue;
    out.push([c.freq_hz, c.axis, c.value, t.value, c.value - t.value, Math.hypot(c.u || 0, t.u || 0)]);
  }
  if (out.length === 0) return [];
  return [el("h2", {}, "Cone against turntable swing (same frequency and axis)"),
          table(["f [Hz]", "axis", "S cone [dB]", "S turntable [dB]", "S cone − S turntable [dB]", "u (k = 1) [dB]"], out)];
}

// Every replicate of every point (the runs behind each mean).
function replicateTable(points) {
  const rows = [];
  for (const p of points) {
    for (const a of p.runs || []) {
      rows.push([p.point_index || 0, p.motion, a.axis, a.replicate || 0, a.freq_hz || 0, a.sensitivity_db || 0,
                 a.phase_deg || 0, a.relative_drift_pct_s || 0, a.tilt_offset_deg || 0, a.rig_id || p.rig_id || ""]);
    }
  }
  const details = el("details", {id: "replicates"});
  details.append(el("summary", {}, `Replicates (${rows.length} axis results)`),
                 table(["point", "motion", "axis", "replicate", "f [Hz]", "S [dB]", "phase [deg]", "V_p [%/s]",
                        "tilt offset [deg]", "rig"], rows));
  return details;
}

let refresh = null;

async function figuresOf(id) {
  return (await api("/campaigns/" + id + "/figures")).figures;
}

async function campaignPage(id) {
  const [c, r, rows] = await Promise.all([api("/campaigns/" + id), api("/campaigns/" + id + "/results"), figuresOf(id)]);
  const state = stateName(c.state);
  // A lab campaign counts points (and names its rigs), a rig's campaign runs.
  const progress = c.runs_total !== undefined ? `${c.runs_done || 0} of ${c.runs_total || 0} runs`
                                              : `${c.points_done || 0} of ${c.points || 0} points` + (c.rig_id ? ` on ${c.rig_id}` : "");
  document.title = `conelab ${c.name} (${state})`;
  const points = r.points || [];
  const plots = el("div", {class: "plots"});
  for (const q of QUANTITIES) for (const axis of ["roll", "pitch"]) plots.append(bodePlot(q, axis, rows));
  const byPoint = new Map();
  for (const row of rows) {
    const key = `${row.point_index}/${row.axis}`;
    if (!byPoint.has(key)) byPoint.set(key, {row, q: {}});
    byPoint.get(key).q[row.quantity] = row;
  }
  const withK = f => f && f.expanded_u !== null && f.expanded_u !== undefined ? `${fmt(f.expanded_u)} (k ${(f.k || 0).toFixed(2)})` : "–";
  const perPoint = [...byPoint.values()].map(({row, q}) => [
    row.point_index, familyOf(row), row.axis_freq_hz, row.cone_angle_deg, row.axis, row.replicates,
    (q.sensitivity || {}).value, (q.sensitivity || {}).u, withK(q.sensitivity),
    (q.phase || {}).value, withK(q.phase), (q.relative_drift || {}).value, withK(q.relative_drift),
    (q.tilt_offset || {}).value, withK(q.tilt_offset)]);
  const csv = URL.createObjectURL(new Blob([toCsv(rows)], {type: "text/csv"}));
  main.replaceChildren(
    el("h1", {}, `Campaign ${c.name}`),
    el("p", {id: "progress"}, `${c.campaign_id}: ${state}, ${progress}`,
       (c.message || c.error) ? ` — ${c.message || c.error}` : ""),
    el("p", {}, el("a", {href: "/api/campaigns/" + id + "/results", id: "json"}, "results as JSON"), " · ",
       el("a", {href: csv, download: id + ".csv", id: "csv"}, "figures as CSV"), " · ",
       el("a", {href: "/compare?ids=" + encodeURIComponent(id)}, "compare with others"),
       c.device_serial ? el("span", {}, " · ", el("a", {href: "/trend?device_serial=" + encodeURIComponent(c.device_serial)},
                                                  `trend of ${c.device_serial}`)) : ""),
    el("h2", {}, "Against frequency (one curve per motion family; bands: expanded uncertainty U, about 95 %)"), plots,
    ...deviationTable(rows),
    el("h2", {}, "Per point and axis (replicate means; u: standard uncertainty, U: expanded)"),
    table(["point", "motion", "f [Hz]", "cone [deg]", "axis", "n", "S [dB]", "u(S) [dB]", "U(S) [dB]",
           "phase [deg]", "U(phase) [deg]", "V_p [%/s]", "U(V_p) [%/s]", "tilt offset [deg]", "U(offset) [deg]"], perPoint),
    replicateTable(points));
  clearTimeout(refresh);
  if (state === "queued" || state === "running") refresh = setTimeout(show, 2000);
}

// Two or more campaigns on the same axes: /compare?ids=A,B,...
async function comparePage() {
  const params = new URLSearchParams(location.search);
  const ids = (params.get("ids") || "").split(",").map(s => s.trim()).filter(Boolean);
  document.title = "conelab compare";
  const form = el("form", {class: "filters", method: "get", action: "/compare"},
    el("label", {}, "campaign ids (comma-separated) ", el("input", {name: "ids", size: 80, value: ids.join(",")})),
    el("button", {type: "submit"}, "compare"));
  if (ids.length === 0) return main.replaceChildren(el("h1", {}, "Compare campaigns"), form);
  const rows = [];
  for (const id of ids) {
    const [c, figures] = await Promise.all([api("/campaigns/" + id), figuresOf(id)]);
    for (const row of figures) rows.push({...row, series: `${c.name} (${id.slice(0, 12)}…), ${familyOf(row)}`});
  }
  const plots = el("div", {class: "plots"});
  for (const q of QUANTITIES) for (const axis of ["roll", "pitch"]) plots.append(bodePlot(q, axis, rows, r => r.series));
  main.replaceChildren(el("h1", {}, `Compare ${ids.length} campaigns`), form, plots);
}

// One device over time, from the view device_trends: /trend?device_serial=S[&freq=F]
async function trendPage() {
  document.title = "conelab trend";
  const params = new URLSearchParams(location.search);
  const devices = (await api("/devices")).devices;
  const serial = params.get("device_serial") || "";
  // One trend per serial and profile: the same inclinometer under another profile is another series.
  const profile = params.get("device") || ((devices.find(d => d.device_serial === serial) || {}).device || "");
  const pick = el("select", {name: "pick"});
  for (const d of devices) {
    const o = el("option", {value: JSON.stringify([d.device_serial, d.device])},
                 `${d.device_serial} (${d.device}, ${d.campaigns} campaign${d.campaigns === 1 ? "" : "s"})`);
    if (d.device_serial === serial && d.device === profile) o.selected = true;
    pick.append(o);
  }
  const form = el("form", {class: "filters", method: "get", action: "/trend"}, el("label", {}, "device ", pick),
                  el("button", {type: "submit"}, "show"));
  form.addEventListener("submit", e => {
    e.preventDefault();
    const [ds, dp] = JSON.parse(pick.value);
    const next = new URLSearchParams({device_serial: ds, device: dp});
    const f = form.querySelector("select[name=freq]");
    if (f && ds === serial && dp === profile) next.set("freq", f.value);
    location.search = next.toString();
  });
  if (!serial) return main.replaceChildren(el("h1", {}, "Device trend"), form,
                                          devices.length ? "" : el("p", {}, "No finished campaign has a device serial yet."));
  const trends = (await api("/trends?device_serial=" + encodeURIComponent(serial) + "&quantity=sensitivity")).trends
    .filter(r => r.motion === "classical" && r.value !== null && r.device === profile);
  if (trends.length === 0) {
    return main.replaceChildren(el("h1", {}, `Trend of ${serial}`), form,
      el("p", {}, `No finished classical-cone campaign of ${serial}${profile ? " (" + profile + ")" : ""}.`));
  }
  const freqs = [...new Set(trends.map(r => r.axis_freq_hz))].sort((a, b) => a - b);
  const freq = params.has("freq") ? Number(params.get("freq")) : freqs[freqs.length - 1];
  const fpick = el("select", {name: "freq"});
  for (const f of freqs) {
    const o = el("option", {value: String(f)}, `${f} Hz`);
    if (f === freq) o.selected = true;
    fpick.append(o);
  }
  form.insertBefore(el("label", {}, "frequency ", fpick), form.lastChild);
  const at = trends.filter(r => r.axis_freq_hz === freq);
  const times = [...new Set(at.map(r => r.finished_unix_s))].sort((a, b) => a - b);
  const data = [times], series = [{label: "finished"}], bands = [];
  ["roll", "pitch"].forEach((axis, i) => {
    const byTime = new Map(at.filter(r => r.axis === axis).map(r => [r.finished_unix_s, r]));
    const y = times.map(t => byTime.has(t) ? byTime.get(t).value : null);
    const u = times.map(t => byTime.has(t) ? byTime.get(t).expanded_u || 0 : null);
    const color = PALETTE[i];
    const base = data.length;
    data.push(y, y.map((v, j) => v === null ? null : v + u[j]), y.map((v, j) => v === null ? null : v - u[j]));
    series.push({label: `S ${axis}`, stroke: color, width: 2, points: {show: true, size: 6}, spanGaps: true},
                {label: "", stroke: color + "55", dash: [4, 4], spanGaps: true, points: {show: false}},
                {label: "", stroke: color + "55", dash: [4, 4], spanGaps: true, points: {show: false}});
    bands.push({series: [base + 1, base + 2], fill: color + "1f"});
  });
  const box = el("div", {class: "plot", id: "trend", "data-values": JSON.stringify(data[1].filter(v => v !== null))});
  box.append(el("h3", {}, `tilt sensitivity S at ${freq} Hz (classical cone), ${serial} (${profile}), over time`));
  new uPlot({width: 1000, height: 320, title: "", scales: {x: {time: true}},
             tzDate: ts => uPlot.tzDate(new Date(ts * 1000), "Etc/UTC"),
             axes: [{label: "campaign finished (UTC)"}, {label: "S [dB]", size: 70}],
             series, bands, legend: {live: false}}, data, box);
  legendOfCurvesOnly(box);
  main.replaceChildren(el("h1", {}, `Trend of ${serial} (${profile})`), form, box,
    el("p", {class: "note"}, "Each point as its campaign ran it: compare like with like (the cone angle and the drift protocol are in the table)."),
    table(["finished (UTC)", "campaign", "axis", "cone [deg]", "S [dB]", "U [dB]", "n"],
          at.map(r => [new Date(r.finished_unix_s * 1000).toISOString().replace(".000", ""),
                       el("a", {href: "/campaigns/" + r.campaign_id}, r.campaign_id), r.axis, r.cone_angle_deg, r.value,
                       r.expanded_u, r.replicates])));
}

// The running point live, from the rigs' DDS streams: /api/live sends each rig's latest pose,
// legs and tilt as server-sent events (read with fetch, so the bearer token goes in its header).
let liveAbort = null;

async function livePage() {
  document.title = "conelab live";
  const params = new URLSearchParams(location.search);
  const want = params.get("rig_id") || "";
  const status = el("p", {id: "live-status"}, "connecting…");
  const info = el("div", {id: "live-info"});
  const chartBox = el("div", {class: "plot", id: "live-chart"});
  chartBox.append(el("h3", {}, "commanded and actual platform tilt, and the device's tilt (last 10 s)"));
  const window_s = 10;
  const data = [[], [], [], [], [], [], []];
  const chart = new uPlot({
    width: 1100, height: 340, title: "", scales: {x: {time: false}},
    axes: [{label: "rig time [s]"}, {label: "tilt [deg]", size: 60}],
    series: [{label: "t [s]"},
             {label: "commanded roll", stroke: "#9bb6d8", width: 1, dash: [6, 3]},
             {label: "actual roll", stroke: "#1f5fa8", width: 2},
             {label: "device roll", stroke: "#2e8b57", width: 2},
             {label: "commanded pitch", stroke: "#e0a8a0", width: 1, dash: [6, 3]},
             {label: "actual pitch", stroke: "#c0392b", width: 2},
             {label: "device pitch", stroke: "#d35400", width: 2}],
    legend: {live: false},
  }, data, chartBox);
  main.replaceChildren(el("h1", {}, "Live"), status, info, chartBox);
  if (liveAbort) liveAbort.abort();
  liveAbort = new AbortController();
  const headers = {};
  const token = localStorage.getItem("conelab-token");
  if (token) headers["Authorization"] = "Bearer " + token;
  const query = new URLSearchParams({max_hz: "10"});
  if (want) query.set("rig_id", want);
  const r = await fetch("/api/live?" + query, {headers, signal: liveAbort.signal});
  if (!r.ok) {
    const body = await r.json();
    throw new Error(`${r.status} ${body.error}: ${body.message}`);
  }
  const reader = r.body.getReader();
  const decoder = new TextDecoder();
  let buffer = "", events = 0;
  const started = performance.now();
  main.dataset.events = "0";
  for (;;) {
    const {value, done} = await reader.read();
    if (done) break;
    buffer += decoder.decode(value, {stream: true});
    let end;
    while ((end = buffer.indexOf("\n\n")) >= 0) {
      const block = buffer.slice(0, end);
      buffer = buffer.slice(end + 2);
      if (!block.startsWith("data: ")) continue;  // ": idle" keeps the stream open
      const rigs = JSON.parse(block.slice(6)).rigs;
      events += 1;
      main.dataset.events = String(events);
      const elapsed = (performance.now() - started) / 1000;
      // The rig asked for, else the one with the freshest samples (the one running).
      const live = rigs.find(g => want && g.rig_id === want) ||
                   rigs.slice().sort((a, b) => a.age_s - b.age_s)[0];
      status.textContent = `${events} updates` + (elapsed > 1 ? `, ${(events / elapsed).toFixed(1)} a second` : "") +
        (rigs.length === 0 ? "; no rig has published yet" : "") +
        (live && live.age_s > 2 ? `; nothing running: the last sample is ${live.age_s.toFixed(0)} s old` : "");
      if (rigs.length === 0) continue;
      main.dataset.last = JSON.stringify(live);
      // A lab's rigs run rig campaigns: their pages are on the rigs' dashboards.
      const link = id => serverKind === "rig" ? el("a", {href: "/campaigns/" + id}, id) : id;
      info.replaceChildren(
        table(["rig", "campaign", "point", "rig time [s]", "age [s]", "pose samples", "tilt samples"],
              rigs.map(g => [g.rig_id === live.rig_id ? g.rig_id + " (shown)" : el("a", {href: "/live?rig_id=" + encodeURIComponent(g.rig_id)}, g.rig_id),
                             g.campaign_id ? link(g.campaign_id) : "idle", g.point_index, g.pose_t_s, g.age_s,
                             g.pose_samples, g.tilt_samples])),
        table(["", "roll [deg]", "pitch [deg]", "yaw [deg]", "x [mm]", "y [mm]", "z [mm]"],
              [["commanded", ...live.commanded_rpy_deg, ...live.commanded_position_m.map(v => v * 1000)],
               ["actual", ...live.actual_rpy_deg, ...live.actual_position_m.map(v => v * 1000)],
               ["device", live.tilt_roll_deg, live.tilt_pitch_deg, "", "", "", ""]]),
        live.legs_measured_m === null ? el("p", {}, "legs: no sample of this point yet")
        : table(["leg", "1", "2", "3", "4", "5", "6"],
              [["commanded [mm]", ...live.legs_commanded_m.map(v => v * 1000)],
               ["measured [mm]", ...live.legs_measured_m.map(v => v * 1000)],
               ["measured − commanded [µm]", ...live.legs_measured_m.map((v, i) => ((v - live.legs_commanded_m[i]) * 1e6).toFixed(1))]]));
      const t = live.pose_t_s;
      if (data[0].length && t < data[0][data[0].length - 1]) data.forEach(a => a.length = 0);  // a new point
      [t, live.commanded_rpy_deg[0], live.actual_rpy_deg[0], live.tilt_roll_deg,
       live.commanded_rpy_deg[1], live.actual_rpy_deg[1], live.tilt_pitch_deg].forEach((v, i) => data[i].push(v));
      while (data[0].length && data[0][0] < t - window_s) data.forEach(a => a.shift());
      chart.setData(data);
    }
  }
}

async function route() {
  const path = location.pathname;
  const m = path.match(/^\/campaigns\/([^/]+)$/);
  const lab = (await kind()) === "lab";
  if (m) return campaignPage(decodeURIComponent(m[1]));
  if (path === "/campaigns") return lab ? labCampaignsPage() : campaignsPage();
  if (path === "/compare") return comparePage();
  if (path === "/trend") return trendPage();
  if (path === "/live") return livePage();
  return lab ? labRigsPage() : rigPage();
}

function show() {
  route().catch(fail);
}

show();
