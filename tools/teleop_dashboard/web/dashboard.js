// The dashboard page: takes the server's decimated frames from the WebSocket /live (reconnecting
// every second when it drops) and redraws the charts once per batch of frames.
"use strict";

const WINDOW_S = 30;          // seconds shown in the time charts
const TRACE_S = 10;           // seconds of tip trace in the projections
const MODES = ["sync", "run", "degraded", "hold", "fault"];
const frames = [];
let lastIndex = 0;
let received = {};
let sources = [];
let connected = false;

const colours = { l: "#1f77b4", f: "#d62728", rl: "#6baed6", rf: "#fc9272" };

function series(label, colour, extra) {
  return Object.assign({ label, data: [], borderColor: colour, backgroundColor: colour, borderWidth: 1.5,
                         pointRadius: 0, tension: 0, spanGaps: false }, extra || {});
}

function timeChart(id, datasets, yOptions) {
  return new Chart(document.getElementById(id), {
    type: "line",
    data: { datasets },
    options: {
      animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
      scales: { x: { type: "linear", title: { display: true, text: "t (s)" } }, y: Object.assign({}, yOptions || {}) },
      plugins: { legend: { labels: { boxWidth: 12, font: { size: 10 } } } },
    },
  });
}

function projectionChart(id) {
  return new Chart(document.getElementById(id), {
    type: "scatter",
    data: { datasets: [
      series("leader", colours.l, { showLine: true }),
      series("follower", colours.f, { showLine: true }),
      series("leader's reference (follower as received)", colours.rl, { showLine: true, borderDash: [4, 3] }),
      series("follower's reference (leader as received)", colours.rf, { showLine: true, borderDash: [4, 3] }),
      series("this page's target (--input browser)", "#2ca02c", { pointRadius: 5 }),
    ] },
    options: { animation: false, parsing: false, responsive: true, maintainAspectRatio: false,
               plugins: { legend: { labels: { boxWidth: 12, font: { size: 10 } } } } },
  });
}

const charts = {
  xy: projectionChart("xy"),
  xz: projectionChart("xz"),
  sync: timeChart("sync", [series("sync error", "#333"), series("tracking error, follower", colours.f),
                           series("tracking error, leader", colours.l)]),
  storage: timeChart("storage", [series("V_1 leader", colours.l), series("V_2 leader", colours.rl, { borderDash: [4, 3] }),
                                 series("V_1 follower", colours.f), series("V_2 follower", colours.rf, { borderDash: [4, 3] })]),
  bound: timeChart("bound", [series("|z| leader", colours.l), series("|z| follower", colours.f),
                             series("bound radius", "#2ca02c", { borderDash: [6, 3] }),
                             series("dissipation ratio leader", colours.rl, { yAxisID: "y2" }),
                             series("dissipation ratio follower", colours.rf, { yAxisID: "y2" })]),
  mode: timeChart("mode", [series("leader", colours.l, { stepped: true }), series("follower", colours.f, { stepped: true })],
                  { min: -0.5, max: 4.5, ticks: { stepSize: 1, callback: (v) => MODES[v] || "" } }),
  delay: timeChart("delay", [series("leader -> follower", colours.l), series("follower -> leader", colours.f)]),
  loss: timeChart("loss", [series("leader -> follower", colours.l), series("follower -> leader", colours.f)], { min: 0 }),
  jitter: timeChart("jitter", [series("jitter leader", colours.l), series("jitter follower", colours.f),
                               series("missed ticks leader", colours.rl, { yAxisID: "y2", stepped: true }),
                               series("missed ticks follower", colours.rf, { yAxisID: "y2", stepped: true })]),
};
charts.bound.options.scales.y2 = { position: "right", grid: { drawOnChartArea: false } };
charts.jitter.options.scales.y2 = { position: "right", min: 0, grid: { drawOnChartArea: false } };

const pick = (o, k) => (o == null || o[k] == null ? null : o[k]);

function point(t, v) { return { x: t, y: v == null ? null : v }; }

function redraw() {
  if (frames.length === 0) return;
  const tEnd = frames[frames.length - 1].t;
  while (frames.length > 0 && frames[0].t < tEnd - WINDOW_S) frames.shift();
  const recent = frames.filter((f) => f.t >= tEnd - TRACE_S);
  const proj = (key, a, b) => recent.filter((f) => f[key] != null && f[key].length > b).map((f) => ({ x: f[key][a], y: f[key][b] }));
  for (const [chart, b] of [[charts.xy, 1], [charts.xz, 2]]) {
    ["xl", "xf", "rl", "rf"].forEach((key, i) => { chart.data.datasets[i].data = proj(key, 0, b); });
  }
  const fill = (chart, getters) => getters.forEach((g, i) => { chart.data.datasets[i].data = frames.map((f) => point(f.t, g(f))); });
  fill(charts.sync, [(f) => f.sync_error, (f) => f.tracking_error_f, (f) => f.tracking_error_l]);
  fill(charts.storage, [(f) => pick(f.monitor_l, "v1"), (f) => pick(f.monitor_l, "v2"),
                        (f) => pick(f.monitor_f, "v1"), (f) => pick(f.monitor_f, "v2")]);
  fill(charts.bound, [(f) => pick(f.monitor_l, "z"), (f) => pick(f.monitor_f, "z"),
                      (f) => pick(f.monitor_f, "radius") ?? pick(f.monitor_l, "radius"),
                      (f) => pick(f.monitor_l, "dissipation"), (f) => pick(f.monitor_f, "dissipation")]);
  fill(charts.mode, [(f) => pick(f.monitor_l, "mode"), (f) => pick(f.monitor_f, "mode")]);
  fill(charts.delay, [(f) => pick(f.link_lf, "delay_ms"), (f) => pick(f.link_fl, "delay_ms")]);
  const pct = (v) => (v == null ? null : 100 * v);
  fill(charts.loss, [(f) => pct(pick(f.link_lf, "loss")), (f) => pct(pick(f.link_fl, "loss"))]);
  fill(charts.jitter, [(f) => pick(f.loop_l, "jitter_us"), (f) => pick(f.loop_f, "jitter_us"),
                       (f) => pick(f.loop_l, "missed_ticks"), (f) => pick(f.loop_f, "missed_ticks")]);
  for (const c of Object.values(charts)) c.update("none");
  showNow(frames[frames.length - 1]);
}

function fmt(v, digits) { return v == null ? "-" : Number(v).toFixed(digits); }

function lostOfSent(l) {
  return l == null || l.sent_total == null ? "-" : l.lost_total + " / " + l.sent_total;
}

function showNow(f) {
  const ml = f.monitor_l, mf = f.monitor_f;
  const rows = [
    ["", "leader", "follower"],
    ["seq", fmt(f.seq_l, 0), fmt(f.seq_f, 0)],
    ["mode", ml ? MODES[ml.mode] : "-", mf ? MODES[mf.mode] : "-"],
    ["V_1", fmt(pick(ml, "v1"), 4), fmt(pick(mf, "v1"), 4)],
    ["V_2", fmt(pick(ml, "v2"), 4), fmt(pick(mf, "v2"), 4)],
    ["violations", fmt(pick(ml, "violations"), 0), fmt(pick(mf, "violations"), 0)],
    ["outbound delay (ms)", fmt(pick(f.link_lf, "delay_ms"), 1), fmt(pick(f.link_fl, "delay_ms"), 1)],
    ["outbound lost / sent", lostOfSent(f.link_lf), lostOfSent(f.link_fl)],
    ["missed ticks, total", fmt(pick(f.loop_l, "missed_total"), 0), fmt(pick(f.loop_f, "missed_total"), 0)],
    ["lateness at own domain (us, mean)", fmt(pick(f.loop_l, "lateness_us_mean"), 0), fmt(pick(f.loop_f, "lateness_us_mean"), 0)],
    ["sync error (mm)", fmt(f.sync_error == null ? null : 1e3 * f.sync_error, 2), ""],
  ];
  document.getElementById("now").innerHTML = rows.map((r, i) =>
    "<tr>" + r.map((c) => (i === 0 ? "<th>" : "<td>") + c + (i === 0 ? "</th>" : "</td>")).join("") + "</tr>").join("");
}

function showStatus() {
  const total = Object.values(received).reduce((a, b) => a + b, 0);
  const el = document.getElementById("status");
  el.innerHTML = (connected ? "live" : "<span class=\"bad\">disconnected, retrying</span>") +
    " | sources: " + (sources.join(", ") || "-") + " | samples received: " + total + " | frame " + lastIndex;
}

function take(msg) {
  // input.js drives the leader when the server allows it (teleop_dashboard --allow-input).
  if (msg.op === "input" && typeof enableInput === "function") enableInput(msg);
  if (msg.op !== "frames") return;
  if (msg.last != null && msg.last < lastIndex) { frames.length = 0; lastIndex = 0; }  // a restarted server
  received = msg.received || {};
  sources = msg.sources || [];
  for (const f of msg.frames) if (f.i > lastIndex) frames.push(f);
  if (msg.last != null) lastIndex = Math.max(lastIndex, msg.last);
  redraw();
  showStatus();
}

function connect() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/live");
  ws.onopen = () => { connected = true; showStatus(); };
  ws.onmessage = (ev) => take(JSON.parse(ev.data));
  ws.onclose = () => { connected = false; showStatus(); setTimeout(connect, 1000); };
}

connect();
