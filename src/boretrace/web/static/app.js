// boretrace ui: plain JS over the JSON API (docs/ui.md). Every POST carries the CSRF token.
"use strict";

const TOKEN = document.querySelector('meta[name="csrf-token"]').content;
const $ = (id) => document.getElementById(id);

function say(text, ok = true) {
  const m = $("message");
  m.textContent = text;
  m.className = ok ? "ok" : "error";
}

async function call(path, body) {
  const opts = body === undefined ? {} : {
    method: "POST",
    headers: { "Content-Type": "application/json", "X-CSRF-Token": TOKEN },
    body: JSON.stringify(body),
  };
  const r = await fetch(path, opts);
  const data = await r.json();
  if (!r.ok) throw new Error(data.error || r.statusText);
  return data;
}

// run an action, show its message or its error
async function act(path, body, then) {
  try {
    const data = await call(path, body);
    if (data.message) say(data.message);
    if (then) await then(data);
    return data;
  } catch (e) {
    say(e.message, false);
    return null;
  }
}

function table(el, columns, titles) {
  const names = Object.keys(columns);
  const n = names.length ? columns[names[0]].length : 0;
  let html = "<tr>" + names.map((c) => `<th>${c}</th>`).join("") + "</tr>";
  for (let k = 0; k < n; k++) {
    html += "<tr>" + names.map((c) => {
      const v = columns[c][k];
      const cls = titles && titles.cls(c, k);
      const t = titles && titles.title(c, k);
      return `<td${cls ? ` class="${cls}"` : ""}${t ? ` title="${escapeHtml(t)}"` : ""}>` +
        escapeHtml(cell(v)) + "</td>";
    }).join("") + "</tr>";
  }
  el.innerHTML = html;
}

// numbers (also numeric CSV strings, but not times or flags) to 7 significant digits
function cell(v) {
  const x = typeof v === "number" ? v : /^-?\d+(\.\d+)?(e-?\d+)?$/.test(v) ? Number(v) : null;
  return x === null ? String(v) : String(Number.isInteger(x) ? x : +x.toPrecision(7));
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;",
    '"': "&quot;", "'": "&#39;" })[c]);
}

// ---- header and tabs ----

async function refreshState() {
  const s = await call("/api/state");
  $("demo-switch").checked = s.demo;
  $("state").textContent = `port: ${s.port || "-"} · job: ${s.job || "-"}`;
  $("demo-files").innerHTML = s.demo ? "Demo files: " + ["six_position.csv", "rotation.csv",
    "depth_log.csv"].map((f) => `<a href="/demo/${f}" download>${f}</a>`).join(", ") : "";
  return s;
}

document.querySelectorAll(".tab").forEach((b) => b.addEventListener("click", () => {
  document.querySelectorAll(".tab").forEach((t) => t.classList.toggle("active", t === b));
  document.querySelectorAll(".page").forEach((p) =>
    p.classList.toggle("active", p.id === "page-" + b.dataset.page));
  if (b.dataset.page === "job") refreshJobs();
}));

$("demo-switch").addEventListener("change", async (e) => {
  say(e.target.checked ? "starting the simulator and the virtual module…" : "stopping…");
  await act("/api/demo", { on: e.target.checked }, async (s) => {
    say(s.demo ? "demo instrument running: scan the ports" : "demo instrument stopped");
    await refreshState();
    await loadDefaults();
    if (s.demo) await scan();
  });
});

// ---- device ----

async function scan() {
  await act("/api/ports", undefined, (d) => {
    $("port-list").innerHTML = d.ports.map((p) =>
      `<option value="${escapeHtml(p.port)}"${p.tool || p.connected ? " selected" : ""}>` +
      `${escapeHtml(p.port)} ${p.connected ? "(connected)" : p.tool ? "- " + escapeHtml(p.tool)
        : "(no boretrace tool)"}</option>`).join("");
  });
}
$("scan").addEventListener("click", scan);

$("connect").addEventListener("click", () => act("/api/connect", { port: $("port-list").value },
  async (d) => {
    const i = d.info;
    $("info").textContent = `firmware ${i.firmware} (protocol ${i.protocol}), serial ${i.serial}\n` +
      `records ${i.records} of ${i.capacity} (epoch ${i.epoch})\n` +
      `clock ${d.tool_time || "NOT SET"}; ${i.armed ? "armed" : "not armed"}`;
    say(`connected to ${d.port}`);
    await refreshState();
    check();
  }));

for (let k = 1; k <= 24; k++) {
  $("times").insertAdjacentHTML("beforeend",
    `<label>T${k} <input name="T${k}" placeholder="HH:MM"></label>`);
}

function form() {
  const f = new FormData($("config"));
  const out = Object.fromEntries(f.entries());
  out.times = [];
  for (let k = 1; k <= 24; k++) out.times.push(out["T" + k] || "");
  return out;
}

let checkTimer = null;
async function check() {
  const mode = form().mode;
  $("continuous").hidden = mode !== "continuous";
  $("timed").hidden = mode !== "timed";
  const v = $("verdict");
  try {
    const d = await call("/api/check", form());
    v.textContent = d.ok ? "the tool would accept this schedule" : d.reason;
    v.className = "verdict " + (d.ok ? "good" : "bad");
    $("plan").textContent = d.ok ? d.plan.lines.join("\n") : "";
  } catch (e) {
    v.textContent = e.message;
    v.className = "verdict bad";
    $("plan").textContent = "";
  }
}
$("config").addEventListener("input", () => {
  clearTimeout(checkTimer);
  checkTimer = setTimeout(check, 250);
});

async function loadDefaults() {
  const d = await call("/api/defaults");
  const f = $("config");
  for (const k of ["latitude", "longitude", "altitude", "first_time", "interval_s", "count",
    "warmup_s", "averaging_s", "battery_wh"]) f.elements[k].value = d[k];
  f.querySelector(`input[name=mode][value=${d.mode}]`).checked = true;
  $("cal-lat").value = d.latitude;
  $("cal-height").value = d.altitude;
  await check();
}

const battery = () => ({ battery_wh: $("config").elements.battery_wh.value });
$("save").addEventListener("click", () => act("/api/save", form(), (d) => {
  $("plan").textContent = d.plan.lines.join("\n");
}));
$("arm").addEventListener("click", () => act("/api/arm", battery(), () => pollStatus()));
$("disarm").addEventListener("click", () => act("/api/disarm", {}));
$("status-btn").addEventListener("click", () => showStatus());
$("erase").addEventListener("click", () => {
  if (confirm("Erase every record on the tool? Download them first!")) {
    act("/api/erase", { confirm: "erase" });
  }
});

async function showStatus() {
  const s = await act("/api/status");
  if (!s) return null;
  $("status").textContent = `state ${s.state}; ${s.taken} stations done; next ` +
    `${s.next_due || "-"}\nbattery ${s.battery_mv} mV; module on ${s.module_on_s} s; energy ` +
    `${s.energy_j} J\nboard ${s.board_temp_c} degC; borehole ${s.borehole_temp_c ?? "-"} degC\n` +
    `faults: ${s.faults.join(", ") || "none"}`;
  return s;
}

async function pollStatus() {
  const s = await showStatus();
  if (s && (s.state === "armed" || s.state === "measuring")) setTimeout(pollStatus, 1000);
}

// ---- read data ----

$("download").addEventListener("click", () => act("/api/download", {}, () => pollDownload()));

async function pollDownload() {
  const p = await call("/api/download");
  $("progress").max = Math.max(p.total, 1);
  $("progress").value = p.done;
  $("progress-text").textContent = `${p.done} / ${p.total} ${p.message}`;
  if (p.state === "running") return setTimeout(pollDownload, 300);
  if (p.state === "failed") say(p.message, false);
  if (p.state === "done") {
    say(p.message);
    await showRecords();
  }
}

async function showRecords() {
  await act("/api/records", undefined, (d) => table($("records"), d.columns));
}

for (const fmt of ["txt", "csv"]) {
  $("export-" + fmt).addEventListener("click", () => act("/api/export", { format: fmt }, (d) => {
    $("export-link").innerHTML = `<a href="/job/${d.path}" download>${d.path}</a>`;
  }));
}

// ---- calibration ----

async function fileText(id) {
  const f = $(id).files[0];
  return f ? await f.text() : "";
}

$("calibrate").addEventListener("click", async () => {
  say("calibrating…");
  act("/api/calibrate", {
    six_position: await fileText("six-file"), rotation: await fileText("rot-file"),
    latitude: $("cal-lat").value, height: $("cal-height").value,
  }, (d) => { say(`calibration ${d.status}`, d.status !== "fail"); showCalibration(d); });
});
$("save-cal").addEventListener("click", () => act("/api/calibration/save", {}));

function showCalibration(d) {
  if (!d.ready) return;
  $("cal-status").textContent = d.status.toUpperCase();
  $("cal-status").className = d.status;
  const cols = { status: [], rule: [], value: [], unit: [], where: [], meaning: [] };
  for (const c of d.checks) for (const k of Object.keys(cols)) cols[k].push(c[k]);
  table($("cal-checks"), cols, { cls: (c, k) => (c === "status" ? cols.status[k] : ""),
    title: () => "" });
  const rows = { coefficient: [], values: [] };
  for (const [sec, items] of Object.entries(d.coefficients)) {
    for (const [k, v] of Object.entries(items)) {
      rows.coefficient.push(`${sec}.${k}`);
      rows.values.push(JSON.stringify(v, (_, x) => (typeof x === "number" ? +x.toPrecision(7) : x)));
    }
  }
  table($("cal-coefficients"), rows);
  $("cal-plots").innerHTML = d.plots.map((p) =>
    `<img src="/calibration/${p}?t=${Date.now()}" alt="${p}">`).join("");
}

// ---- job ----

async function refreshJobs() {
  const d = await call("/api/jobs");
  $("job-list").innerHTML = d.jobs.map((j) =>
    `<option${j === d.open ? " selected" : ""}>${escapeHtml(j)}</option>`).join("");
  if (d.open) await showJob();
}

async function showJob() {
  await act("/api/job", undefined, (j) => {
    $("job-info").textContent = `job ${j.name}: well ${j.well}, site ${j.site.join(", ")}\n` +
      `records: ${j.has_records ? "downloaded" : "none"}; depth log: ${j.has_depth ? "yes" : "no"}` +
      `; clock checks: ${j.clock_checks}; runs: ${j.runs.length}`;
    $("run-list").innerHTML = j.runs.map((r) => `<option>${escapeHtml(r)}</option>`).join("");
    if (j.runs.length) $("run-list").value = j.runs[j.runs.length - 1];
  });
}

$("create-job").addEventListener("click", () => {
  const f = $("config").elements;
  act("/api/job/create", { name: $("job-name").value, well: $("job-well").value,
    latitude: f.latitude.value, longitude: f.longitude.value, altitude: f.altitude.value },
  async (j) => { say(`created job ${j.name}`); await refreshState(); await refreshJobs(); });
});
$("open-job").addEventListener("click", () => act("/api/job/open", { name: $("job-list").value },
  async (j) => { say(`opened job ${j.name}`); await refreshState(); await showJob(); }));
$("add-depth").addEventListener("click", async () => act("/api/job/depth",
  { depth_log: await fileText("depth-file"), replace: $("depth-replace").checked }, showJob));
$("process").addEventListener("click", () => {
  say("processing…");
  act("/api/process", { leg: $("leg").value }, async (d) => {
    await showJob();
    await showRun(d.run);
  });
});
$("show-run").addEventListener("click", () => showRun($("run-list").value));

async function showRun(id) {
  const d = await act("/api/run?id=" + encodeURIComponent(id));
  if (!d) return;
  $("run-view").hidden = false;
  $("run-id").textContent = id;
  $("report-link").href = "/job/" + d.report;
  $("exports").innerHTML = d.exports.map((p) =>
    `<a href="/job/${p}" download>${escapeHtml(p.split("/").pop())}</a>`).join(" · ");
  for (const [name, fig] of Object.entries(d.figures)) {
    Plotly.react("fig-" + name, fig.data, fig.layout, { responsive: true });
  }
  const cols = {};
  const keys = Object.keys(d.stations[0] || {}).filter((k) => k !== "title");
  for (const k of keys) cols[k] = d.stations.map((r) => r[k]);
  table($("stations"), cols, {
    cls: (c, k) => (c === "qc" || c === "flags" ? cols.qc[k].split(":")[0] : ""),
    title: (c, k) => (c === "qc" || c === "flags" ? d.stations[k].title : ""),
  });
}

// ---- start ----

(async () => {
  await refreshState();
  await loadDefaults();
})();
