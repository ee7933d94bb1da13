// The replay page of `counterpoise view`: the robot drawn as its URDF's primitives or its links'
// inertia boxes, posed from
// the trace frame by frame (the poses are computed by the command from the robot model), with the
// true and model CoM, the measured ZMP, the support polygon and the payload, and two plots below
// that follow the time scrubber. The data is a JSON block in the page; nothing is fetched.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

// What went wrong on the page, for the page's self-test (#selftest) that the test suite reads.
const problems = [];
window.addEventListener("error", (e) => problems.push(`error: ${e.message}`));
window.addEventListener("securitypolicyviolation", (e) => problems.push(`blocked: ${e.blockedURI}`));
const consoleError = console.error;
console.error = (...args) => { problems.push(`console.error: ${args.join(" ")}`); consoleError(...args); };

const data = JSON.parse(document.getElementById("replay-data").textContent);
const app = document.getElementById("app");

function element(tag, attributes = {}, text = "") {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

if (data.sweep) {
  showSweep(data.sweep);
} else {
  showRun(data);
}

// A sweep: its runs in a table, each opening its replay (embedded in this page).
function showSweep(sweep) {
  const box = element("div", { id: "runs" });
  box.appendChild(element("h3", {}, `sweep ${sweep.folder}: ${sweep.runs.length} runs`));
  const table = element("table");
  const head = element("tr");
  for (const c of sweep.columns) head.appendChild(element("th", {}, c));
  table.appendChild(head);
  sweep.runs.forEach((run, i) => {
    const row = element("tr");
    for (const c of sweep.columns) {
      const cell = element("td", {}, String(run.summary[c] ?? ""));
      row.appendChild(cell);
    }
    const open = element("button", { "data-run": String(i) }, run.replay ? "open" : run.reason);
    open.disabled = !run.replay;
    open.onclick = () => { box.remove(); showRun(run.replay); };
    row.appendChild(element("td")).appendChild(open);
    table.appendChild(row);
  });
  box.appendChild(table);
  app.appendChild(box);
  window.counterpoiseReplay = { ready: true, runs: sweep.runs.length };
}

function showRun(run) {
  const canvas = element("canvas", { id: "scene" });
  const bar = element("div", { id: "bar" });
  const play = element("button", { id: "play" }, "play");
  const speed = element("select", { id: "speed" });
  for (const s of [0.1, 0.25, 0.5, 1, 2, 4]) {
    const o = element("option", { value: String(s) }, `${s}×`);
    if (s === 1) o.selected = true;
    speed.appendChild(o);
  }
  const frames = run.frames;
  const n = frames.t.length;
  const scrubber = element("input", { id: "time", type: "range", min: "0", max: String(n - 1), step: "1", value: "0" });
  const clock = element("span", { id: "clock" });
  const legend = element("div", { id: "legend" });
  legend.innerHTML = '<span style="color:#d62728">● true CoM</span><span style="color:#1f77b4">● model CoM</span>' +
    '<span style="color:#2ca02c">● ZMP</span><span style="color:#555">▭ support polygon</span>' +
    '<span style="color:#ff7f0e">● payload</span>';
  bar.append(play, speed, scrubber, clock, legend);
  const plots = element("div", { id: "plots" });
  const comPlot = element("canvas", { id: "plot-com" });
  const massPlot = element("canvas", { id: "plot-mass" });
  plots.append(comPlot, massPlot);
  app.append(element("div", {}, `${run.model} — ${run.run}`), canvas, bar, plots);

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe3e8);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(2, -3, 4);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  const centre = new THREE.Vector3(frames.links[0][0], frames.links[0][1], 0.6 * run.height);
  camera.position.set(centre.x + 2.2 * run.height, centre.y - 1.6 * run.height, centre.z + 0.5 * run.height);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  const floor = new THREE.GridHelper(4, 40, 0x8899aa, 0xbbc4cc);
  floor.rotation.x = Math.PI / 2;
  scene.add(floor);

  const links = run.links.map((link, i) => {
    const hue = (i * 0.137) % 1;
    const [a, b, c] = link.size;
    let geometry;
    if (link.kind === "sphere") {
      geometry = new THREE.SphereGeometry(a, 24, 16);
    } else if (link.kind === "cylinder") {
      geometry = new THREE.CylinderGeometry(a, a, c, 24).rotateX(Math.PI / 2);  // URDF's along z, three's along y
    } else {
      geometry = new THREE.BoxGeometry(a, b, c);
    }
    const mesh = new THREE.Mesh(geometry,
      new THREE.MeshStandardMaterial({ color: new THREE.Color().setHSL(0.58 + 0.1 * hue, 0.25, 0.55), roughness: 0.7 }));
    scene.add(mesh);
    return mesh;
  });
  const marker = (color, radius) => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12),
      new THREE.MeshStandardMaterial({ color, depthTest: false, transparent: true, opacity: 0.9 }));
    m.renderOrder = 2;
    scene.add(m);
    return m;
  };
  const trueCom = marker(0xd62728, 0.025);
  const modelCom = marker(0x1f77b4, 0.02);
  const zmp = marker(0x2ca02c, 0.018);
  const payload = marker(0xff7f0e, 0.03);
  const support = new THREE.LineLoop(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x333333 }));
  scene.add(support);
  const payloadLabel = element("div", { id: "payload-label" });
  payloadLabel.style.cssText = "position:absolute;pointer-events:none;color:#b35900;font-weight:bold";
  app.appendChild(payloadLabel);

  let frame = 0;
  function pose(i) {
    frame = Math.max(0, Math.min(n - 1, i));
    const row = frames.links[frame];
    links.forEach((mesh, k) => {
      const o = 7 * k;
      mesh.position.set(row[o], row[o + 1], row[o + 2]);
      mesh.quaternion.set(row[o + 4], row[o + 5], row[o + 6], row[o + 3]);
    });
    trueCom.position.set(...frames.true_com[frame]);
    modelCom.position.set(...frames.model_com[frame]);
    zmp.position.set(frames.zmp[frame][0], frames.zmp[frame][1], 0.002);
    zmp.visible = frames.zmp_valid[frame] === 1;
    const polygon = frames.support[frame];
    support.geometry.setFromPoints(polygon.map(([x, y]) => new THREE.Vector3(x, y, 0.001)));
    payload.position.set(...frames.payload[frame]);
    const mass = frames.true_mass[frame];
    payload.visible = mass > 0;
    payload.scale.setScalar(Math.cbrt(Math.max(mass, 0.1)));
    scrubber.value = String(frame);
    clock.textContent = `t = ${frames.t[frame].toFixed(2)} s`;
    render();
  }

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    for (const c of [comPlot, massPlot]) { c.width = c.clientWidth; c.height = c.clientHeight; }
  }

  function render() {
    renderer.render(scene, camera);
    const p = payload.position.clone().project(camera);
    const rect = canvas.getBoundingClientRect();
    payloadLabel.style.left = `${rect.left + (p.x + 1) / 2 * rect.width + 10}px`;
    payloadLabel.style.top = `${rect.top + window.scrollY + (1 - p.y) / 2 * rect.height - 10}px`;
    const m = frames.true_mass[frame], e = frames.est_mass[frame];
    payloadLabel.textContent = m > 0 ? `${m.toFixed(2)} kg (est. ${Number.isFinite(e) ? e.toFixed(2) : "–"})` : "";
    drawPlot(comPlot, [[frames.true_com.map((c) => c[0]), "#d62728", "true CoM x"],
      [frames.zmp.map((z) => z[0]), "#2ca02c", "ZMP x"], [frames.model_com.map((c) => c[0]), "#1f77b4", "model CoM x"]], "[m]");
    drawPlot(massPlot, [[frames.true_mass, "#ff7f0e", "true payload"], [frames.est_mass, "#9467bd", "estimated"]], "[kg]");
  }

  const cursors = {};
  function drawPlot(c, series, unit) {
    const g = c.getContext("2d");
    const w = c.width, h = c.height, pad = 28;
    g.clearRect(0, 0, w, h);
    let lo = Infinity, hi = -Infinity;
    for (const [values] of series) for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
    const t0 = frames.t[0], t1 = frames.t[n - 1] > t0 ? frames.t[n - 1] : t0 + 1;
    const x = (t) => pad + (t - t0) / (t1 - t0) * (w - 2 * pad);
    const y = (v) => h - pad - (v - lo) / (hi - lo) * (h - 2 * pad);
    g.strokeStyle = "#999"; g.strokeRect(pad, pad, w - 2 * pad, h - 2 * pad);
    g.fillStyle = "#444"; g.fillText(`${hi.toPrecision(3)} ${unit}`, 2, pad - 4); g.fillText(lo.toPrecision(3), 2, h - pad + 12);
    series.forEach(([values, color, label], k) => {
      g.strokeStyle = color; g.beginPath();
      let pen = false;
      values.forEach((v, i) => {
        if (!Number.isFinite(v)) { pen = false; return; }
        if (pen) g.lineTo(x(frames.t[i]), y(v)); else g.moveTo(x(frames.t[i]), y(v));
        pen = true;
      });
      g.stroke();
      g.fillStyle = color; g.fillText(label, pad + 6 + 110 * k, pad + 12);
    });
    const cx = x(frames.t[frame]);
    g.strokeStyle = "#000"; g.beginPath(); g.moveTo(cx, pad); g.lineTo(cx, h - pad); g.stroke();
    cursors[c.id] = cx;
  }

  let playing = false, last = 0, simTime = 0;
  function tick(now) {
    if (!playing) return;
    simTime += (now - last) / 1000 * Number(speed.value);
    last = now;
    let i = frame;
    while (i < n - 1 && frames.t[i + 1] <= simTime) ++i;
    if (i >= n - 1) playing = false, play.textContent = "play";
    pose(i);
    if (playing) requestAnimationFrame(tick);
  }
  play.onclick = () => {
    playing = !playing;
    play.textContent = playing ? "pause" : "play";
    if (frame >= n - 1) frame = 0;
    simTime = frames.t[frame];
    last = performance.now();
    if (playing) requestAnimationFrame(tick);
  };
  scrubber.oninput = () => pose(Number(scrubber.value));
  controls.addEventListener("change", render);
  window.addEventListener("resize", () => { resize(); render(); });
  resize();

  // For the tests and for links into a moment: #t=SECONDS opens the replay there.
  const frameAt = (t) => { let i = 0; while (i < n - 1 && frames.t[i + 1] <= t) ++i; return i; };
  const asked = /t=([0-9.]+)/.exec(location.hash);
  pose(asked ? frameAt(Number(asked[1])) : 0);
  window.counterpoiseReplay = {
    ready: true, frames: n, duration: frames.t[n - 1],
    seek: (t) => { pose(frameAt(t)); return frame; },
    scrub: (i) => { scrubber.value = String(i); scrubber.dispatchEvent(new Event("input")); return frame; },
    cursor: (id) => cursors[id],
  };
}

// #selftest: scrub to the start and to the end, and write what the plots' cursors did, the errors
// and every resource the page requested into the page, where `chromium --dump-dom` shows it.
if (/selftest/.test(location.hash)) {
  const replay = window.counterpoiseReplay;
  const result = { problems, ready: Boolean(replay && replay.ready) };
  if (replay && replay.frames) {
    replay.scrub(0);
    result.cursor_start = [replay.cursor("plot-com"), replay.cursor("plot-mass")];
    replay.scrub(replay.frames - 1);
    result.cursor_end = [replay.cursor("plot-com"), replay.cursor("plot-mass")];
    result.frames = replay.frames;
  }
  result.resources = performance.getEntriesByType("resource").map((r) => r.name);
  const out = document.createElement("pre");
  out.id = "selftest";
  out.textContent = JSON.stringify(result);
  document.body.appendChild(out);
}
