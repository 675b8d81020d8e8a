// barhinge serve's page client: the fold-percent slider folds the sheet live through a websocket
// (binary float32 frames, barhinge.live.protocol), drop a .fold/.svg file to load it, the preset,
// damping and contact controls, node grab (pull a node with the mouse, let go), export.
"use strict";
(function () {
  const viewer = window.barhingeViewer, $ = id => document.getElementById(id);
  const token = new URLSearchParams(location.search).get("token") || "";
  const q = "token=" + encodeURIComponent(token);
  const stats = window.barhingeLive = { frames: 0, drawnAt: [], errors: [], pattern: 0, certificates: 0,
                                       droppedAt: null, firstFrameAt: null };
  const FIELDS = ["bar_strain", "fold_angle_error_deg"];
  viewer.live = true;
  let percent = 0, needFit = true, n = 0;

  // ----- the panel: preset parameters, damping, contact, exports, messages
  const panel = $("live");
  panel.style.display = "block";
  const num = (id, label, value, step) => "<label>" + label + " <input id='" + id + "' type='number' step='" + step +
    "' value='" + value + "' style='width:6em'></label>";
  // status and messages first: the panel is anchored at the bottom, so their changes move no control
  panel.innerHTML = "<b>live fold</b> <span id='live-status'>connecting</span>" +
    "<div class='error' id='live-error'></div>" +
    num("p-crease", "crease stiffness", 0.7, 0.1) + num("p-facet", "facet stiffness", 0.7, 0.1) +
    num("p-axial", "axial stiffness", 20, 1) + num("p-face", "face stiffness", 0.2, 0.05) +
    num("p-damping", "damping ratio", 0.45, 0.05) +
    "<label><input id='p-contact' type='checkbox'> contact, thickness " +
    "<input id='p-thickness' type='number' step='any' value='0.01' style='width:5em'></label>" +
    "<div>export: " + ["fold", "obj", "stl", "html"].map(f =>
      "<a href='/export?format=" + f + "&" + q + "' download>" + f.toUpperCase() + "</a>").join(" ") +
    " <a href='#' id='png'>PNG</a></div><div>drop a .fold or .svg file to fold it</div>";
  const status = t => { $("live-status").textContent = t; };
  function showError(text) { $("live-error").textContent = text; stats.errors.push(text); }

  // ----- the socket
  const ws = new WebSocket("ws://" + location.host + "/ws?" + q);
  ws.binaryType = "arraybuffer";
  const send = msg => {
    if (ws.readyState !== 1) return;
    ws.send(JSON.stringify(msg));
    // a command moves the sheet: the certificate shown no longer applies until it settles again
    if (msg.type !== "drawn") { viewer.show(viewer.V.X, null, null, undefined); status("folding"); }
  };
  ws.onopen = () => status("connected");
  ws.onclose = () => status("disconnected (the server stopped?)");
  ws.onmessage = ev => {
    if (typeof ev.data !== "string") { frame(ev.data); return; }
    const msg = JSON.parse(ev.data);
    if (msg.type === "pattern") pattern(msg.data);
    else if (msg.type === "certificate") {
      stats.certificates++;
      viewer.show(viewer.V.X, null, msg.certificate, undefined);
      status("settled: Newton-polished, certified");
    } else if (msg.type === "error") showError(msg.message);
  };

  function pattern(data) {
    viewer.load(data);
    n = data.n_vertices; needFit = true; stats.pattern++; stats.firstFrameAt = null;
    $("live-error").textContent = "";
    $("play").disabled = true;
    slider.value = String(Math.round(100 * percent));
    send({ type: "percent", value: percent });
  }

  // a binary frame: header (magic, seq, n, n_fields, percent), positions, per-vertex fields
  function frame(buf) {
    const h = new DataView(buf), seq = h.getUint32(4, true), m = h.getUint32(8, true), k = h.getUint32(12, true);
    if (m !== n) { send({ type: "drawn", seq: seq }); return; }  // a frame of the pattern before a drop
    const p = h.getFloat32(16, true), X = new Float32Array(buf, 20, 3 * m), values = {};
    for (let i = 0; i < k; i++) values[FIELDS[i]] = new Float32Array(buf, 20 + 4 * m * (3 + i), m);
    viewer.show(X, values, undefined, "fold percent " + (100 * p).toFixed(1) + " % (live)");
    if (needFit) {  // the first frame of a pattern: fit it, and a contact distance of 1/1000 of its size
      viewer.fit(); needFit = false;
      $("p-thickness").value = (2e-3 * viewer.state.radius).toPrecision(2);
    }
    stats.frames++;
    stats.drawnAt.push(performance.now());
    if (stats.firstFrameAt === null) stats.firstFrameAt = performance.now();
    if (stats.drawnAt.length > 600) stats.drawnAt.shift();
    send({ type: "drawn", seq: seq });
  }

  // ----- the slider: the fold percent, sent as it moves (the server retargets the running solve)
  const old = $("frame"), slider = old.cloneNode(true);
  old.replaceWith(slider);
  Object.assign(slider, { min: "0", max: "100", step: "1" });
  slider.value = "0";
  slider.setAttribute("aria-label", "fold percent");
  slider.addEventListener("input", () => {
    percent = Number(slider.value) / 100;
    send({ type: "percent", value: percent });
  });
  const preset = () => send({ type: "preset", params: { crease: +$("p-crease").value, facet: +$("p-facet").value,
                                                       axial: +$("p-axial").value, face: +$("p-face").value,
                                                       damping: +$("p-damping").value } });
  for (const id of ["p-crease", "p-facet", "p-axial", "p-face", "p-damping"]) $(id).addEventListener("change", preset);
  const contact = () => send({ type: "contact", on: $("p-contact").checked, thickness: +$("p-thickness").value });
  $("p-contact").addEventListener("change", contact);
  $("p-thickness").addEventListener("change", () => { if ($("p-contact").checked) contact(); });
  $("png").addEventListener("click", ev => {
    ev.preventDefault();
    viewer.draw();  // the drawing buffer is read in the same task as it is drawn
    const c = viewer.V.renderer.kind === "webgl" ? $("gl") : $("c2d");
    const a = document.createElement("a");
    a.href = c.toDataURL("image/png"); a.download = "fold.png"; a.click();
  });

  // ----- drop a pattern file
  const drop = $("drop");
  document.addEventListener("dragover", ev => { ev.preventDefault(); drop.style.display = "block"; });
  document.addEventListener("dragleave", () => { drop.style.display = "none"; });
  document.addEventListener("drop", ev => {
    ev.preventDefault(); drop.style.display = "none";
    const file = ev.dataTransfer.files[0];
    if (file) upload(file);
  });
  function upload(file) {
    status("loading " + file.name);
    stats.droppedAt = performance.now();
    return fetch("/load?" + q + "&name=" + encodeURIComponent(file.name), { method: "POST", body: file })
      .then(r => r.json()).then(r => { if (r.error) { showError(r.error); status("kept the pattern before"); } })
      .catch(e => showError(String(e)));
  }
  window.barhingeLive.upload = upload;

  // ----- grab: pull the node nearest the cursor (within 12 px) with the mouse, let go to release
  viewer.grab = { down: ev => {
    const V = viewer.V, c = V.renderer.kind === "webgl" ? $("gl") : $("c2d");
    const dpr = window.devicePixelRatio || 1, rect = c.getBoundingClientRect();
    const v = viewer.viewOf(c.width, c.height), R = v.R, ctr = v.center;
    const mx = (ev.clientX - rect.left) * dpr, my = (ev.clientY - rect.top) * dpr;
    let best = -1, bestD = 12 * dpr, bestDepth = Infinity;
    for (let i = 0; i < V.n; i++) {
      const d = [0, 1, 2].map(a => V.X[3 * i + a] - ctr[a]);
      const sx = v.ox + v.s * (R[0] * d[0] + R[1] * d[1] + R[2] * d[2]);
      const sy = v.oy - v.s * (R[6] * d[0] + R[7] * d[1] + R[8] * d[2]);
      const depth = R[3] * d[0] + R[4] * d[1] + R[5] * d[2], dist = Math.hypot(sx - mx, sy - my);
      if (dist < bestD || (dist < 12 * dpr && Math.abs(dist - bestD) < 2 && depth < bestDepth)) {
        best = i; bestD = dist; bestDepth = depth;
      }
    }
    if (best < 0) return false;
    const start = [0, 1, 2].map(a => V.X[3 * best + a]), x0 = ev.clientX, y0 = ev.clientY;
    const move = e => {
      const dx = (e.clientX - x0) * dpr / v.s, dy = -(e.clientY - y0) * dpr / v.s;  // view right, view up
      send({ type: "grab", node: best, target: [0, 1, 2].map(a => start[a] + dx * R[a] + dy * R[6 + a]) });
    };
    const up = () => {
      window.removeEventListener("pointermove", move); window.removeEventListener("pointerup", up);
      send({ type: "release" });
    };
    window.addEventListener("pointermove", move); window.addEventListener("pointerup", up);
    return true;
  } };
})();
