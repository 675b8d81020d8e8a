// barhinge viewer: draws the frames of a fold written by barhinge.io.html on a 2D canvas
// (orthographic projection, faces and creases sorted back to front), with a frame slider,
// a colour-map switch and its legend, and the certificate of the frame shown.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("barhinge-data").textContent);

  function bytes(b64) {
    const s = atob(b64), out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  const tri = new Uint32Array(bytes(D.triangles).buffer);
  const edges = new Uint32Array(bytes(D.edges).buffer);
  const edgeFaces = new Int32Array(bytes(D.edge_faces).buffer);  // the triangles on each side, -1: none
  const nTri = tri.length / 3, nEdge = edges.length / 2, n = D.n_vertices;
  const frames = D.positions.map(b => new Uint16Array(bytes(b).buffer));
  const lo = D.box[0], hi = D.box[1];
  const center = [0, 1, 2].map(a => 0.5 * (lo[a] + hi[a]));
  const radius = 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;

  // crease lines: the assignments drawn and their colours (Origami Simulator's)
  const drawn = [];
  for (let e = 0; e < nEdge; e++) if (D.colours[D.assignments[e]]) drawn.push(e);

  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("frame");
  const select = document.getElementById("colour");
  const state = { frame: D.positions.length - 1, map: "none", yaw: -0.6, pitch: 0.95, zoom: 1, panX: 0, panY: 0,
                  playing: null, draws: 0 };

  const X = new Float64Array(3 * n), V = new Float64Array(3 * n);
  const palette = new Array(64 + 256 * 32);  // fill colours by (paper side or map value, shade)
  function decode(k) {
    const q = frames[k];
    for (let i = 0; i < n; i++)
      for (let a = 0; a < 3; a++) X[3 * i + a] = lo[a] + (hi[a] - lo[a]) * q[3 * i + a] / 65535;
  }

  // colour maps: blue (low) to red (high) in hue, as Origami Simulator's strain view
  function ramp(t) {
    t = Math.min(1, Math.max(0, t));
    return "hsl(" + (240 * (1 - t)).toFixed(1) + ",100%,50%)";
  }
  function rampRGB(t, shade) {
    t = Math.min(1, Math.max(0, t));
    const h = 240 * (1 - t) / 60, c = 1, x = c * (1 - Math.abs(h % 2 - 1));
    let r = 0, g = 0, b = 0;
    if (h < 1) { r = c; g = x; } else if (h < 2) { r = x; g = c; } else if (h < 3) { g = c; b = x; }
    else if (h < 4) { g = x; b = c; } else { r = x; b = c; }
    return [r * shade, g * shade, b * shade];
  }
  const maps = {};
  for (const [name, m] of Object.entries(D.maps)) maps[name] = Object.assign({}, m, { q: m.data.map(bytes) });

  function fmt(v) {
    if (v === null || v === undefined || !isFinite(v)) return "-";
    const a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e4) ? v.toExponential(2) : v.toPrecision(3);
  }

  function resize() {
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * dpr));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * dpr));
    draw();
  }

  function draw() {
    decode(state.frame);
    const W = canvas.width, H = canvas.height;
    const cy = Math.cos(state.yaw), sy = Math.sin(state.yaw), cp = Math.cos(state.pitch), sp = Math.sin(state.pitch);
    const s = state.zoom * 0.48 * Math.min(W, H) / radius;
    for (let i = 0; i < n; i++) {
      const x = X[3 * i] - center[0], y = X[3 * i + 1] - center[1], z = X[3 * i + 2] - center[2];
      const x1 = cy * x - sy * y, y1 = sy * x + cy * y;           // yaw about z
      V[3 * i] = x1; V[3 * i + 1] = cp * y1 - sp * z; V[3 * i + 2] = sp * y1 + cp * z; // tilt about x
    }
    // items: triangles then drawn edges; depth toward the viewer is -V.y (camera looks along +y)
    const nItems = nTri + drawn.length;
    const depth = new Float64Array(nItems), order = new Uint32Array(nItems);
    for (let t = 0; t < nTri; t++) {
      const a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
      depth[t] = -(V[3 * a + 1] + V[3 * b + 1] + V[3 * c + 1]) / 3;
    }
    // a crease line lies on the boundary of its triangles: drawn just after the nearer of them
    const lift = 1e-9 * radius;
    for (let j = 0; j < drawn.length; j++) {
      const e = drawn[j], f0 = edgeFaces[2 * e], f1 = edgeFaces[2 * e + 1];
      depth[nTri + j] = Math.max(f0 >= 0 ? depth[f0] : -Infinity, f1 >= 0 ? depth[f1] : -Infinity) + lift;
    }
    for (let i = 0; i < nItems; i++) order[i] = i;
    order.sort((i, j) => depth[i] - depth[j]);
    ctx.fillStyle = "#f4f4f2";
    ctx.fillRect(0, 0, W, H);
    const ox = W / 2 + state.panX, oy = H / 2 + state.panY;
    const px = i => ox + s * V[3 * i], py = i => oy - s * V[3 * i + 2];
    const m = maps[state.map];
    const q = m ? m.q[state.frame] : null;
    const lw = Math.max(1, (window.devicePixelRatio || 1) * 1.6);
    ctx.lineJoin = "round";
    for (let k = 0; k < nItems; k++) {
      const it = order[k];
      if (it < nTri) {
        const a = tri[3 * it], b = tri[3 * it + 1], c = tri[3 * it + 2];
        // normal in view coordinates (x right, z up, y away from the viewer)
        const ux = V[3 * b] - V[3 * a], uy = V[3 * b + 1] - V[3 * a + 1], uz = V[3 * b + 2] - V[3 * a + 2];
        const vx = V[3 * c] - V[3 * a], vy = V[3 * c + 1] - V[3 * a + 1], vz = V[3 * c + 2] - V[3 * a + 2];
        const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        const len = Math.hypot(nx, ny, nz) || 1;
        const facing = -ny / len;            // > 0: the front (counterclockwise) side faces the viewer
        const level = Math.round(31 * Math.abs(facing));  // 32 shades: the colour strings are cached
        const key = q ? 64 + 32 * q[it] + level : (facing >= 0 ? 0 : 32) + level;
        let col = palette[key];
        if (col === undefined) {
          const shade = 0.45 + 0.55 * level / 31;
          const rgb = q ? rampRGB(q[it] / 255, shade) : (facing >= 0 ? D.front : D.back).map(v => v / 255 * shade);
          col = palette[key] = "rgb(" + rgb.map(v => Math.round(255 * v)).join(",") + ")";
        }
        ctx.fillStyle = col; ctx.strokeStyle = col; ctx.lineWidth = 0.6;
        ctx.beginPath();
        ctx.moveTo(px(a), py(a)); ctx.lineTo(px(b), py(b)); ctx.lineTo(px(c), py(c)); ctx.closePath();
        ctx.fill(); ctx.stroke();
      } else {
        const e = drawn[it - nTri], a = edges[2 * e], b = edges[2 * e + 1];
        ctx.strokeStyle = D.colours[D.assignments[e]]; ctx.lineWidth = lw;
        ctx.beginPath(); ctx.moveTo(px(a), py(a)); ctx.lineTo(px(b), py(b)); ctx.stroke();
      }
    }
    state.draws++;
    canvas.dataset.draws = String(state.draws);
  }

  function showFrame() {
    slider.value = String(state.frame);
    document.getElementById("frame-label").textContent = D.labels[state.frame] +
      "  (" + (state.frame + 1) + "/" + D.labels.length + ")";
    const c = D.certificates[state.frame];
    const box = document.getElementById("certificate");
    if (!c) {
      box.innerHTML = "<div class='status'>frame not certified</div><div>the final frame carries the certificate</div>";
    } else {
      const cls = c.status.replace(/\s/g, "");
      box.innerHTML = "<div class='status " + cls + "'>" + c.status + "</div><table>" +
        "<tr><td>residual</td><td>" + fmt(c.residual) + " (tol " + fmt(c.tol) + ")</td></tr>" +
        "<tr><td>reaction</td><td>" + fmt(c.reaction) + "</td></tr>" +
        "<tr><td>stability</td><td>" + c.stability + "</td></tr>" +
        "<tr><td>max |strain|</td><td>" + fmt(c.max_bar_strain) + "</td></tr>" +
        (c.self_intersections === null || c.self_intersections === undefined ? "" :
          "<tr><td>crossing pairs</td><td class='crossings'>" + c.self_intersections +
          Object.entries(c.intersection_kinds || {}).map(([k, v]) => "<br>" + v + " " + k).join("") +
          "</td></tr>") + "</table>" +
        (c.reason ? "<div>" + c.reason.replace(/</g, "&lt;") + "</div>" : "");
    }
    draw();
  }

  function showLegend() {
    const el = document.getElementById("legend");
    const m = maps[state.map];
    if (!m) {
      el.innerHTML = "<div><b>creases</b> (Origami Simulator's colours)</div>" +
        Object.entries(D.colours).filter(([k]) => D.assignments.includes(k)).map(([k, c]) => "<div class='key'><span style='background:" + c + "'></span>" +
          D.assignment_names[k] + "</div>").join("");
      return;
    }
    const stops = [0, 0.25, 0.5, 0.75, 1].map(t => ramp(t) + " " + (100 * t) + "%").join(",");
    el.innerHTML = "<div><b>" + m.label + "</b></div><div class='bar' style='background:linear-gradient(to right," +
      stops + ")'></div><div class='ends'><span>" + fmt(m.lo * m.scale) + "</span><span>" +
      fmt(m.hi * m.scale) + " " + m.unit + "</span></div>";
  }

  // ----- controls
  const title = document.getElementById("title");
  title.textContent = D.title;
  const sub = document.createElement("small");
  sub.textContent = D.subtitle;
  title.appendChild(sub);
  slider.max = String(D.positions.length - 1);
  slider.addEventListener("input", () => { state.frame = Number(slider.value); showFrame(); });
  const none = document.createElement("option");
  none.value = "none"; none.textContent = "none (creases)";
  select.appendChild(none);
  for (const [name, m] of Object.entries(maps)) {
    const o = document.createElement("option");
    o.value = name; o.textContent = m.label;
    select.appendChild(o);
  }
  select.addEventListener("change", () => { state.map = select.value; showLegend(); draw(); });
  const play = document.getElementById("play");
  play.disabled = D.positions.length < 2;
  play.addEventListener("click", () => {
    if (state.playing) { clearInterval(state.playing); state.playing = null; play.textContent = "play"; return; }
    if (state.frame === D.positions.length - 1) state.frame = 0;
    play.textContent = "pause";
    state.playing = setInterval(() => {
      if (state.frame >= D.positions.length - 1) { clearInterval(state.playing); state.playing = null;
        play.textContent = "play"; return; }
      state.frame++; showFrame();
    }, 1000 / 12);
  });

  let drag = null;
  canvas.addEventListener("pointerdown", ev => {
    drag = { x: ev.clientX, y: ev.clientY, pan: ev.shiftKey }; canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener("pointermove", ev => {
    if (!drag) return;
    const dx = ev.clientX - drag.x, dy = ev.clientY - drag.y, dpr = window.devicePixelRatio || 1;
    drag.x = ev.clientX; drag.y = ev.clientY;
    if (drag.pan) { state.panX += dx * dpr; state.panY += dy * dpr; }
    else { state.yaw += 0.01 * dx; state.pitch = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, state.pitch + 0.01 * dy)); }
    draw();
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("wheel", ev => {
    ev.preventDefault();
    state.zoom = Math.max(0.05, Math.min(50, state.zoom * Math.exp(-0.0015 * ev.deltaY)));
    draw();
  }, { passive: false });
  canvas.addEventListener("dblclick", () => {
    Object.assign(state, { yaw: -0.6, pitch: 0.95, zoom: 1, panX: 0, panY: 0 }); draw();
  });
  window.addEventListener("resize", resize);

  showLegend();
  resize();
  showFrame();
  window.barhingeViewer = { state: state, draw: draw, ready: true };
})();
