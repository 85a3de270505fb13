// The C3D viewer: a 2-D canvas drawing of points, segments and arrows through an orbit camera.
// Everything from the file (labels, units, event names) reaches the page as text only.
(function () {
  "use strict";

  const data = JSON.parse(document.getElementById("scene-data").textContent);
  const COLOURS = {
    "markers": "#e8e8e8", "model outputs": "#b084f5", "joint centres": "#ffd84d",
    "fitted joints": "#ffd84d", left: "#4d8df7", right: "#f28c28", middle: "#c8c8c8",
    plate: "#8a8f99", force: "#4ade80", grid: "#2f343c", axisX: "#b84a4a", axisY: "#4aa04a",
  };
  const RADIUS = { "markers": 3, "model outputs": 2.5, "joint centres": 4, "fitted joints": 4 };
  const CURVE_COLOURS = ["#ef6b6b", "#5fd37a", "#6ba6ff"];
  const FORCE_SCALE = 0.001; // metres of arrow per newton
  const VIEWS = { front: [0, 5], side: [90, 5], top: [0, 89.9] };
  const $ = (id) => document.getElementById(id);

  function floats(text) {
    let bytes;
    if (typeof Uint8Array.fromBase64 === "function") {
      bytes = Uint8Array.fromBase64(text);
    } else {
      const s = atob(text);
      bytes = new Uint8Array(s.length);
      for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    }
    return new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength >> 2);
  }

  const M = data.labToWorld; // row-major 3 x 3
  function toWorld(a) { // in place, every (x, y, z) of a Float32Array
    for (let i = 0; i < a.length; i += 3) {
      const x = a[i], y = a[i + 1], z = a[i + 2];
      a[i] = M[0] * x + M[1] * y + M[2] * z;
      a[i + 1] = M[3] * x + M[4] * y + M[5] * z;
      a[i + 2] = M[6] * x + M[7] * y + M[8] * z;
    }
    return a;
  }

  const frames = data.frames;
  const groups = data.groups.map((g) => ({
    name: g.name, labels: g.labels, descriptions: g.descriptions, n: g.labels.length,
    segments: g.segments,
    xyz: toWorld(floats(g.positions)), visible: true,
  }));
  const plates = data.plates.map((p) => ({
    number: p.number, type: p.type, corners: toWorld(Float32Array.from(p.corners)),
    force: toWorld(floats(p.force)), cop: toWorld(floats(p.cop)),
  }));
  const curves = data.curves.map((c) => ({
    label: c.label, unit: c.unit, group: c.group, values: floats(c.values),
  }));

  const state = {
    frame: 0, playing: false, speed: 1, loop: true, labels: false, plates: true,
    yaw: 0, pitch: 5, distance: data.bounds.radius * 2.2,
    target: data.bounds.centre.slice(), fov: 40,
  };
  // opaque: every drawing fills the whole canvas, so the compositor need not blend it
  const canvas = $("view"), ctx = canvas.getContext("2d", { alpha: false });
  const slider = $("frame");
  const stats = { draws: 0, drawMs: 0 };
  let drawn = []; // [x, y, label, group] of the points drawn last
  let pending = false;

  // ---- the camera: yaw about the world's up, pitch above the floor, a perspective -----------
  function camera() {
    const yaw = state.yaw * Math.PI / 180, pitch = state.pitch * Math.PI / 180;
    const back = [Math.sin(yaw) * Math.cos(pitch), -Math.cos(yaw) * Math.cos(pitch),
      Math.sin(pitch)];
    const eye = state.target.map((t, i) => t + state.distance * back[i]);
    const forward = back.map((v) => -v);
    const right = [Math.cos(yaw), Math.sin(yaw), 0];
    const up = [right[1] * forward[2] - right[2] * forward[1],
      right[2] * forward[0] - right[0] * forward[2],
      right[0] * forward[1] - right[1] * forward[0]];
    const width = canvas.clientWidth, height = canvas.clientHeight;
    const focal = (height / 2) / Math.tan(state.fov * Math.PI / 360);
    return { eye, target: state.target.slice(), forward, right, up, focal, width, height };
  }

  function projector(cam) {
    const [ex, ey, ez] = cam.eye, [rx, ry, rz] = cam.right, [ux, uy, uz] = cam.up;
    const [fx, fy, fz] = cam.forward, f = cam.focal, cx = cam.width / 2, cy = cam.height / 2;
    const near = state.distance * 0.01;
    return function (x, y, z, out) {
      const dx = x - ex, dy = y - ey, dz = z - ez;
      const depth = dx * fx + dy * fy + dz * fz;
      if (!(depth > near)) return false; // behind the camera, or NaN (a gap)
      out[0] = cx + f * (dx * rx + dy * ry + dz * rz) / depth;
      out[1] = cy - f * (dx * ux + dy * uy + dz * uz) / depth;
      return true;
    };
  }

  // ---- drawing ------------------------------------------------------------------------------
  function resize() {
    const ratio = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * ratio));
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    drawCurves();
    placeCursors();
    redraw();
  }

  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; draw(); });
  }

  function line(project, a, b, p, q) {
    if (project(a[0], a[1], a[2], p) && project(b[0], b[1], b[2], q)) {
      ctx.moveTo(p[0], p[1]);
      ctx.lineTo(q[0], q[1]);
    }
  }

  function draw() {
    const start = performance.now();
    const cam = camera(), project = projector(cam);
    const p = [0, 0], q = [0, 0];
    ctx.fillStyle = "#1c1f24";
    ctx.fillRect(0, 0, cam.width, cam.height);
    drawFloor(project, p, q);
    if (state.plates) drawPlates(project, p, q);
    drawn = [];
    const f = state.frame;
    for (const g of groups) {
      if (!g.visible) continue;
      const base = f * g.n * 3, xyz = g.xyz;
      if (g.segments.length) {
        ctx.lineWidth = 3;
        for (const [sideValue, colour] of [[-1, COLOURS.left], [1, COLOURS.right],
          [0, COLOURS.middle]]) {
          ctx.strokeStyle = colour;
          ctx.beginPath();
          for (const [i, j, side] of g.segments) {
            if (side !== sideValue) continue;
            const a = base + 3 * i, b = base + 3 * j;
            if (project(xyz[a], xyz[a + 1], xyz[a + 2], p) &&
                project(xyz[b], xyz[b + 1], xyz[b + 2], q)) {
              ctx.moveTo(p[0], p[1]);
              ctx.lineTo(q[0], q[1]);
            }
          }
          ctx.stroke();
        }
      }
      const r = RADIUS[g.name] || 3;
      ctx.fillStyle = COLOURS[g.name] || "#ddd";
      ctx.beginPath();
      for (let k = 0; k < g.n; k++) {
        const a = base + 3 * k;
        if (!project(xyz[a], xyz[a + 1], xyz[a + 2], p)) continue; // a gap is not drawn
        ctx.moveTo(p[0] + r, p[1]);
        ctx.arc(p[0], p[1], r, 0, 2 * Math.PI);
        drawn.push([p[0], p[1], g.labels[k], g.name, g.descriptions[k] || ""]);
      }
      ctx.fill();
    }
    if (state.labels) {
      ctx.fillStyle = "#dfe3ea";
      ctx.font = "11px system-ui, sans-serif";
      for (const [x, y, label] of drawn) ctx.fillText(label, x + 5, y - 4);
    }
    stats.draws += 1;
    stats.drawMs += performance.now() - start;
  }

  function drawFloor(project, p, q) {
    const c = data.bounds.centre, half = Math.max(1, Math.ceil(data.bounds.radius * 1.5));
    const x0 = Math.round(c[0]), y0 = Math.round(c[1]);
    ctx.lineWidth = 1;
    ctx.strokeStyle = COLOURS.grid;
    ctx.beginPath();
    for (let k = -half; k <= half; k++) {
      line(project, [x0 + k, y0 - half, 0], [x0 + k, y0 + half, 0], p, q);
      line(project, [x0 - half, y0 + k, 0], [x0 + half, y0 + k, 0], p, q);
    }
    ctx.stroke();
  }

  function drawPlates(project, p, q) {
    const f = state.frame;
    for (const plate of plates) {
      const c = plate.corners;
      ctx.lineWidth = 1.5;
      ctx.strokeStyle = COLOURS.plate;
      ctx.beginPath();
      for (let k = 0; k < 4; k++) {
        const a = 3 * k, b = 3 * ((k + 1) % 4);
        line(project, [c[a], c[a + 1], c[a + 2]], [c[b], c[b + 1], c[b + 2]], p, q);
      }
      ctx.stroke();
      const o = [plate.cop[3 * f], plate.cop[3 * f + 1], plate.cop[3 * f + 2]];
      const v = [plate.force[3 * f], plate.force[3 * f + 1], plate.force[3 * f + 2]];
      if (!Number.isFinite(o[0] + v[0] + v[1] + v[2])) continue; // no load: no arrow
      const tip = o.map((x, i) => x + FORCE_SCALE * v[i]);
      if (!project(o[0], o[1], o[2], p) || !project(tip[0], tip[1], tip[2], q)) continue;
      ctx.strokeStyle = ctx.fillStyle = COLOURS.force;
      ctx.lineWidth = 2.5;
      ctx.beginPath();
      ctx.moveTo(p[0], p[1]);
      ctx.lineTo(q[0], q[1]);
      ctx.stroke();
      const angle = Math.atan2(q[1] - p[1], q[0] - p[0]), head = 9;
      ctx.beginPath();
      ctx.moveTo(q[0], q[1]);
      ctx.lineTo(q[0] - head * Math.cos(angle - 0.4), q[1] - head * Math.sin(angle - 0.4));
      ctx.lineTo(q[0] - head * Math.cos(angle + 0.4), q[1] - head * Math.sin(angle + 0.4));
      ctx.closePath();
      ctx.fill();
    }
  }

  // ---- curves: drawn once per size; the cursor is one CSS variable per frame ------------------
  const charts = [];
  let cursor = null, cursorLeft = 0, cursorWidth = 0;
  function buildCurves() {
    const panel = $("curves");
    if (curves.length) {
      const key = document.createElement("div");
      key.className = "curve-key";
      ["x", "y", "z"].forEach((axis, k) => {
        const part = document.createElement("span");
        part.style.color = CURVE_COLOURS[k];
        part.textContent = axis + " ";
        key.appendChild(part);
      });
      key.appendChild(document.createTextNode("components; events: left blue, right orange, " +
        "strike solid, off dashed"));
      panel.appendChild(key);
    }
    let heading = null;
    for (const c of curves) {
      if (c.group !== heading) {
        heading = c.group;
        const h = document.createElement("h3");
        h.textContent = heading === "fit" ? "Angles of the fit" : "Angles in the file";
        panel.appendChild(h);
      }
      const box = document.createElement("div");
      box.className = "chart";
      const name = document.createElement("div");
      name.className = "name";
      name.textContent = c.label + (c.unit ? " (" + c.unit + ")" : "");
      const chart = document.createElement("canvas");
      box.append(name, chart);
      panel.appendChild(box);
      charts.push({ curve: c, box, canvas: chart });
    }
    if (charts.length) {
      cursor = document.createElement("div"); // one line down every chart: they share x
      cursor.className = "cursor";
      panel.appendChild(cursor);
    }
  }

  function drawCurves() {
    if (cursor) {
      cursor.style.height = $("curves").scrollHeight + "px";
      cursorLeft = charts[0].box.offsetLeft + charts[0].canvas.offsetLeft;
      cursorWidth = charts[0].canvas.clientWidth;
    }
    for (const { curve, canvas: chart } of charts) {
      const ratio = window.devicePixelRatio || 1;
      const w = chart.clientWidth, h = chart.clientHeight;
      if (!w || !h) continue;
      chart.width = Math.round(w * ratio);
      chart.height = Math.round(h * ratio);
      const g = chart.getContext("2d");
      g.setTransform(ratio, 0, 0, ratio, 0, 0);
      const v = curve.values;
      let lo = Infinity, hi = -Infinity;
      for (let i = 0; i < v.length; i++) {
        if (v[i] < lo) lo = v[i];
        if (v[i] > hi) hi = v[i];
      }
      if (!(hi >= lo)) { lo = -1; hi = 1; }
      if (hi - lo < 1e-6) { lo -= 1; hi += 1; }
      const x = (i) => (frames > 1 ? i / (frames - 1) : 0.5) * w;
      const y = (value) => h - 4 - (value - lo) / (hi - lo) * (h - 8);
      for (const e of data.events) { // events as ticks: left blue, right orange
        g.strokeStyle = /^l/i.test(e.context) ? COLOURS.left :
          /^r/i.test(e.context) ? COLOURS.right : "#888";
        g.setLineDash(/off/i.test(e.label) ? [3, 3] : []);
        g.beginPath();
        g.moveTo(x(e.frame), 0);
        g.lineTo(x(e.frame), h);
        g.stroke();
      }
      g.setLineDash([]);
      const step = Math.max(1, Math.floor(frames / (w * 2)));
      for (let axis = 0; axis < 3; axis++) {
        g.strokeStyle = CURVE_COLOURS[axis];
        g.lineWidth = 1.2;
        g.beginPath();
        let open = false;
        for (let i = 0; i < frames; i += step) {
          const value = v[3 * i + axis];
          if (!Number.isFinite(value)) { open = false; continue; } // a gap stays a gap
          if (open) g.lineTo(x(i), y(value)); else g.moveTo(x(i), y(value));
          open = true;
        }
        g.stroke();
      }
    }
  }

  // ---- the frame and playback -----------------------------------------------------------------
  let readAt = 0;
  function setFrame(f) {
    f = Math.max(0, Math.min(frames - 1, Math.round(f)));
    state.frame = f;
    placeCursors();
    redraw();
    // While playing, the slider and the numbers follow at 15 Hz: each change relays out
    // and repaints the bars, the costliest part of a frame; a chosen frame shows at once.
    const now = performance.now();
    if (state.playing && now - readAt < 66) return;
    readAt = now;
    showFrame();
  }

  function showFrame() {
    const f = state.frame;
    if (Number(slider.value) !== f) slider.value = String(f);
    $("frame-number").textContent = "frame " + (data.firstFrame + f) + " / " +
      (data.firstFrame + frames - 1);
    $("frame-time").textContent = (f / data.rate).toFixed(3) + " s";
  }

  function placeCursors() { // one moved layer, no new layout: cheap at every frame
    if (!cursor) return;
    const t = frames > 1 ? state.frame / (frames - 1) : 0;
    const x = cursorLeft + t * Math.max(cursorWidth - 1, 0);
    cursor.style.transform = "translateX(" + x + "px)";
  }

  let clock = null, carried = 0;
  function tick(now) {
    if (!state.playing) { clock = null; return; }
    if (clock !== null) {
      carried += (now - clock) / 1000 * state.speed * data.rate;
      const step = Math.floor(carried);
      if (step > 0) {
        carried -= step;
        let f = state.frame + step;
        if (f >= frames) {
          if (state.loop) f %= frames; else { f = frames - 1; setPlaying(false); }
        }
        setFrame(f);
      }
    }
    clock = now;
    requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    if (on && !state.loop && state.frame >= frames - 1) setFrame(0);
    state.playing = on && frames > 1;
    $("play").textContent = state.playing ? "Pause" : "Play";
    if (!state.playing) showFrame();
    if (state.playing) { clock = null; carried = 0; requestAnimationFrame(tick); }
  }

  function setView(name) {
    [state.yaw, state.pitch] = VIEWS[name];
    state.target = data.bounds.centre.slice();
    state.distance = data.bounds.radius * 2.2;
    redraw();
  }

  // ---- controls -------------------------------------------------------------------------------
  function buildControls() {
    slider.max = String(Math.max(0, frames - 1));
    slider.addEventListener("input", () => setFrame(Number(slider.value)));
    $("play").addEventListener("click", () => setPlaying(!state.playing));
    $("speed").addEventListener("change", (e) => { state.speed = Number(e.target.value); });
    $("loop").addEventListener("change", (e) => { state.loop = e.target.checked; });
    $("labels").addEventListener("change", (e) => { state.labels = e.target.checked; redraw(); });
    for (const button of document.querySelectorAll("[data-view]")) {
      button.addEventListener("click", () => setView(button.dataset.view));
    }
    const layers = $("layers");
    const swatch = (colour) => {
      const dot = document.createElement("i");
      dot.className = "swatch";
      dot.style.background = colour;
      return dot;
    };
    const layer = (text, colour, onChange) => {
      const label = document.createElement("label");
      const box = document.createElement("input");
      box.type = "checkbox";
      box.checked = true;
      box.addEventListener("change", () => { onChange(box.checked); redraw(); });
      label.append(box, swatch(colour), document.createTextNode(text));
      layers.appendChild(label);
    };
    for (const g of groups) {
      layer(g.name + " (" + g.n + ")", COLOURS[g.name] || "#ddd", (on) => { g.visible = on; });
    }
    if (plates.length) {
      layer("force plates (" + plates.length + ")", COLOURS.force,
        (on) => { state.plates = on; });
    }
    if (groups.some((g) => g.segments.length)) {
      const key = document.createElement("span");
      key.className = "key";
      key.append(swatch(COLOURS.left), document.createTextNode("left "),
        swatch(COLOURS.right), document.createTextNode("right"));
      layers.appendChild(key);
    }
    const marks = $("marks");
    for (const e of data.events) {
      const mark = document.createElement("div");
      mark.className = "mark" + (/^l/i.test(e.context) ? " left" : "") +
        (/^r/i.test(e.context) ? " right" : "") + (/off/i.test(e.label) ? " off" : "");
      mark.style.left = (frames > 1 ? 100 * e.frame / (frames - 1) : 0) + "%";
      mark.title = e.context + " " + e.label + ", frame " + (data.firstFrame + e.frame);
      marks.appendChild(mark);
    }
    for (const w of data.warnings) {
      const item = document.createElement("li");
      item.textContent = w;
      $("warnings").appendChild(item);
    }
    $("title").textContent = data.title;
    document.title = data.title + " — C3D viewer";
    document.addEventListener("keydown", onKey);
    pointerControls();
  }

  function onKey(e) {
    const onSlider = e.target === slider;
    if (e.target.tagName === "SELECT" && e.key !== " ") return;
    const step = e.shiftKey ? 10 : 1;
    switch (e.key) {
      case " ": setPlaying(!state.playing); break;
      case "ArrowRight": if (onSlider) return; setFrame(state.frame + step); break;
      case "ArrowLeft": if (onSlider) return; setFrame(state.frame - step); break;
      case "Home": if (onSlider) return; setFrame(0); break;
      case "End": if (onSlider) return; setFrame(frames - 1); break;
      case "1": setView("front"); break;
      case "2": setView("side"); break;
      case "3": setView("top"); break;
      case "l": case "L": $("labels").checked = state.labels = !state.labels; redraw(); break;
      default: return;
    }
    e.preventDefault();
  }

  function pointerControls() {
    let drag = null;
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointerdown", (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointermove", (e) => {
      if (drag) {
        const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
        drag.x = e.clientX;
        drag.y = e.clientY;
        if (drag.pan) {
          const cam = camera(), scale = state.distance / cam.focal;
          state.target = state.target.map((t, i) =>
            t - scale * (dx * cam.right[i] - dy * cam.up[i]));
        } else {
          state.yaw -= dx * 0.4;
          state.pitch = Math.max(-89.9, Math.min(89.9, state.pitch + dy * 0.4));
        }
        redraw();
        return;
      }
      hover(e);
    });
    canvas.addEventListener("pointerleave", () => { $("tip").hidden = true; });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      state.distance *= Math.exp(e.deltaY * 0.001);
      redraw();
    }, { passive: false });
  }

  function hover(e) {
    const rect = canvas.getBoundingClientRect();
    const x = e.clientX - rect.left, y = e.clientY - rect.top;
    let best = null, bestDistance = 64;
    for (const point of drawn) {
      const d = (point[0] - x) ** 2 + (point[1] - y) ** 2;
      if (d < bestDistance) { best = point; bestDistance = d; }
    }
    const tip = $("tip");
    if (!best) { tip.hidden = true; return; }
    tip.textContent = best[2] + " — " + best[3] + (best[4] ? "\n" + best[4] : "");
    tip.style.left = (best[0] + 8) + "px";
    tip.style.top = (best[1] - 24) + "px";
    tip.hidden = false;
  }

  // ---- what tests and scripts may read --------------------------------------------------------
  window.armsViewer = {
    get frame() { return state.frame; },
    get playing() { return state.playing; },
    frames, rate: data.rate, stats,
    camera,
    labToWorld: M.slice(),
    setFrame, setView, setPlaying,
    setSpeed(value) { state.speed = value; },
    drawNow() { draw(); },
    ready: false,
  };

  buildCurves();
  buildControls();
  setFrame(0);
  new ResizeObserver(resize).observe(canvas);
  resize();
  window.armsViewer.ready = true;
  document.documentElement.dataset.ready = "true";
})();
