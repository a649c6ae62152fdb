// The page as the leader's pointing device (teleop_dashboard --allow-input, teleop_leader --input
// browser). Control goes over the Foxglove protocol's clientPublish, as a Foxglove publish panel
// would: advertise rt/teleop/operator/command (json), then client message data frames. While the
// page has control it sends every COMMAND_PERIOD_MS, pressed or not, so the leader's 0.1 s silence
// timeout means "this page went away" (a hidden tab's throttled timers count as gone: it holds).
// Holding the left button in a projection is the dead-man; dragging moves the target with it.
"use strict";

const COMMAND_PERIOD_MS = 30;  // about 33 Hz, > 20 Hz
const CHANNEL_ID = 1;          // our id for the command channel on the Foxglove socket
const input = { topic: null, ws: null, publish: false, control: false, engaged: false, target: null,
                timer: null, drag: null, sent: 0, note: "" };

function inputEl(id) { return document.getElementById(id); }

function showInput() {
  const state = !input.publish ? "server does not accept input" : !input.control ? "not in control"
    : input.engaged ? "engaged: dragging the leader's target" : "in control, released (the leader holds)";
  inputEl("input_state").textContent = state + " | commands sent: " + input.sent + (input.note ? " | " + input.note : "");
  inputEl("control").textContent = input.control ? "release control" : "take control";
}

function leaderTip() {
  const f = frames.length > 0 ? frames[frames.length - 1] : null;
  return f && Array.isArray(f.xl) ? f.xl.slice() : null;
}

function sendCommand() {
  if (!input.control || !input.ws || input.ws.readyState !== WebSocket.OPEN) return;
  if (input.target == null) input.target = leaderTip();  // the page's target starts at the leader's tip
  if (input.target == null) return;  // no leader state yet: nothing to say (the leader stays held)
  const body = new TextEncoder().encode(JSON.stringify({ target: input.target, engaged: input.engaged }));
  const frame = new Uint8Array(5 + body.length);
  frame[0] = 0x01;
  new DataView(frame.buffer).setUint32(1, CHANNEL_ID, true);
  frame.set(body, 5);
  input.ws.send(frame);
  input.sent++;
}

function openFoxglove() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/",
                           "foxglove.websocket.v1");
  ws.binaryType = "arraybuffer";
  ws.onmessage = (ev) => {
    if (typeof ev.data !== "string") return;
    const m = JSON.parse(ev.data);
    if (m.op === "serverInfo") input.publish = (m.capabilities || []).includes("clientPublish");
    if (m.op === "status") {
      input.note = m.message;
      if (/advertise refused/.test(m.message)) setControl(false);
    }
    showInput();
  };
  ws.onclose = () => { input.ws = null; setControl(false); input.note = "input connection closed"; showInput(); };
  input.ws = ws;
}

function setControl(on) {
  if (on === input.control) return;
  input.engaged = false;
  if (!on) sendCommand();  // the last command says released
  input.control = on;
  if (on) {
    input.target = leaderTip();
    input.ws.send(JSON.stringify({ op: "advertise", channels: [{ id: CHANNEL_ID, topic: input.topic, encoding: "json",
                                                                  schemaName: "teleop::msg::dds_::OperatorCommand_" }] }));
    input.timer = setInterval(sendCommand, COMMAND_PERIOD_MS);
  } else {
    clearInterval(input.timer);
    input.timer = null;
    if (input.ws && input.ws.readyState === WebSocket.OPEN)
      input.ws.send(JSON.stringify({ op: "unadvertise", channelIds: [CHANNEL_ID] }));
  }
  showInput();
}

// The pointer in a projection, in the task frame: axes a and b of the page's target.
function pointerAt(chart, ev, a, b) {
  const r = chart.canvas.getBoundingClientRect();
  input.target[a] = chart.scales.x.getValueForPixel(ev.clientX - r.left);
  input.target[b] = chart.scales.y.getValueForPixel(ev.clientY - r.top);
  chart.data.datasets[4].data = [{ x: input.target[a], y: input.target[b] }];
}

function attachDrag(chart, a, b) {
  const canvas = chart.canvas;
  canvas.style.touchAction = "none";
  canvas.addEventListener("pointerdown", (ev) => {
    if (!input.control || ev.button !== 0 || input.target == null || input.target.length <= b) return;
    canvas.setPointerCapture(ev.pointerId);
    // Frozen axes while dragging: an autoscaled chart would move the target under a still pointer.
    const frozen = (k) => ({ type: "linear", min: chart.scales[k].min, max: chart.scales[k].max });
    chart.options.scales = { x: frozen("x"), y: frozen("y") };
    input.drag = { chart, a, b };
    pointerAt(chart, ev, a, b);
    input.engaged = true;  // the leader engages from where it holds: only the drag's displacement counts
    sendCommand();
    showInput();
  });
  canvas.addEventListener("pointermove", (ev) => {
    if (!input.drag || input.drag.chart !== chart) return;
    pointerAt(chart, ev, a, b);
    sendCommand();
  });
  const release = () => {
    if (!input.drag || input.drag.chart !== chart) return;
    input.drag = null;
    input.engaged = false;
    chart.options.scales = { x: { type: "linear" }, y: { type: "linear" } };
    sendCommand();
    showInput();
  };
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", release);
  canvas.addEventListener("lostpointercapture", release);
}

// Called by dashboard.js when the server says input is allowed ({"op":"input"} on /live).
function enableInput(msg) {
  if (input.topic != null) return;  // a reconnecting /live says it again
  input.topic = msg.topic;
  inputEl("input").style.display = "";
  inputEl("control").addEventListener("click", () => setControl(!input.control && input.ws != null && input.publish));
  attachDrag(charts.xy, 0, 1);
  attachDrag(charts.xz, 0, 2);
  document.addEventListener("visibilitychange", () => { if (document.hidden) setControl(false); });
  openFoxglove();
  showInput();
}
