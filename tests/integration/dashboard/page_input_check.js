// Runs the page's scripts (dashboard.js, then input.js, as the page loads them) under node with a
// stub DOM, Chart and WebSocket, and plays a person: the server offers input, the leader's tip
// arrives in a frame, "take control", a heartbeat, press in the x-y projection, drag, release.
// Prints what the page sent on its Foxglove socket, as JSON:
//   node page_input_check.js dashboard.js input.js
// It checks the page's control logic; the pointer events' delivery is the browser's (not exercised).
"use strict";
const fs = require("fs");
const elements = {};
const element = (id) => {
  if (!elements[id]) {
    const el = { id, innerHTML: "", textContent: "", style: {}, handlers: {} };
    el.addEventListener = (type, fn) => { el.handlers[type] = fn; };
    el.getBoundingClientRect = () => ({ left: 0, top: 0 });
    el.setPointerCapture = () => {};
    elements[id] = el;
  }
  return elements[id];
};
global.document = { getElementById: element, hidden: false, addEventListener: () => {} };
global.location = { protocol: "http:", host: "127.0.0.1" };
// A projection's axes: 1 pixel = 1 mm, pixel 0 at 0 m (y grows upward as on screen: down in pixels).
global.Chart = class {
  constructor(el, config) {
    this.canvas = el;
    this.data = config.data;
    this.options = config.options;
    this.scales = { x: { min: -1, max: 1, getValueForPixel: (p) => p * 1e-3 },
                    y: { min: -1, max: 1, getValueForPixel: (p) => -p * 1e-3 } };
  }
  update() {}
};
const sockets = [];
global.WebSocket = class {
  constructor(url, protocol) { this.url = url; this.protocol = protocol; this.readyState = 1; this.sent = []; sockets.push(this); }
  send(data) { this.sent.push(typeof data === "string" ? { text: data } : { binary: Array.from(data) }); }
};
global.WebSocket.OPEN = 1;
let interval = null;
global.setTimeout = () => {};
global.setInterval = (fn) => { interval = fn; return 1; };
global.clearInterval = () => { interval = null; };
// Both scripts in one scope, as two classic scripts of one page share their top-level names.
new Function(fs.readFileSync(process.argv[2], "utf8") + "\n" + fs.readFileSync(process.argv[3], "utf8"))();
const live = sockets[0];
live.onopen();
live.onmessage({ data: JSON.stringify({ op: "input", allowed: true, topic: "rt/teleop/operator/command" }) });
live.onmessage({ data: JSON.stringify({ op: "frames", last: 1, frames: [{ i: 1, t: 0.1, xl: [0.1, 0.2, 0.3] }] }) });
const fox = sockets[1];
fox.onmessage({ data: JSON.stringify({ op: "serverInfo", capabilities: ["clientPublish"], supportedEncodings: ["json"] }) });
element("control").handlers.click();
interval();  // a heartbeat, released
const xy = element("xy");
xy.handlers.pointerdown({ button: 0, pointerId: 1, clientX: 100, clientY: -200 });
xy.handlers.pointermove({ clientX: 150, clientY: -200 });
interval();  // a heartbeat while held and still
xy.handlers.pointerup({});
interval();
element("control").handlers.click();  // give control back
const timerStopped = interval === null;  // not in control: no more heartbeats
const decode = (m) => m.text ? { text: JSON.parse(m.text) }
  : { opcode: m.binary[0], channel: Buffer.from(m.binary.slice(1, 5)).readUInt32LE(0),
      payload: JSON.parse(Buffer.from(m.binary.slice(5)).toString("utf8")) };
console.log(JSON.stringify({ live: live.url, fox: fox.url, protocol: fox.protocol, shown: element("input").style.display,
                             state: element("input_state").textContent, timerStopped, sent: fox.sent.map(decode) }));
