// Runs the dashboard page's script under node with a stub DOM, Chart and WebSocket, feeds it one
// /live message and prints what each chart would draw, as JSON:
//   node page_check.js dashboard.js message.json
// It checks the page's logic on real server output; rendering is Chart.js's (not exercised).
"use strict";
const fs = require("fs");
const elements = {};
global.document = { getElementById: (id) => (elements[id] = elements[id] || { id, innerHTML: "" }) };
global.location = { protocol: "http:", host: "127.0.0.1" };
const charts = [];
global.Chart = class {
  constructor(el, config) {
    this.id = el.id;
    this.data = config.data;
    this.options = config.options;
    this.updates = 0;
    charts.push(this);
  }
  update() { this.updates++; }
};
let socket = null;
global.WebSocket = class { constructor(url) { this.url = url; socket = this; } };
global.setTimeout = () => {};
// The script is the page's, loaded as a classic script would be.
new Function(fs.readFileSync(process.argv[2], "utf8"))();
socket.onopen();
socket.onmessage({ data: fs.readFileSync(process.argv[3], "utf8") });
const out = { url: socket.url, charts: {}, status: elements.status.innerHTML, now: elements.now.innerHTML };
for (const c of charts) {
  out.charts[c.id] = { updates: c.updates, points: c.data.datasets.map((d) => d.data.filter((p) => p.y != null).length) };
}
console.log(JSON.stringify(out));
