// The replay of a torsim run (the page `torsim view` writes). TORSIM holds
// the run: meta (status, plugins, config), hand (proportions from the run's
// config), frames (the samples nearest to k / fps) and plots (at most 2000
// points per series). Frames are flat arrays: q 6 per frame (finger-major),
// x 3, quat 4 (w x y z), locus 4 (finger, Y Z), force/strain/utilization 2.
//
// Test hooks in the URL's hash: #t=2.5 shows that time, paused, and logs
// "TORSIM_PROBE {json}" (the frame, the cube's centre projected to canvas
// pixels, the errors seen); #bench=N renders N frames and logs their times;
// #play=S plays S seconds of wall time and logs the frame rate achieved.
(function () {
  'use strict';
  const errors = [];
  window.addEventListener('error', (e) => errors.push(String(e.message)));

  const D = TORSIM, F = D.frames, H = D.hand, P = D.plots;
  const N = F.t.length;
  const W = H.object_size / 2, R = H.tip_radius;
  const [L1, L2, L3] = H.link_lengths;
  const WIDTH = 720, HEIGHT = 540;

  // ---------------------------------------------------------------- scene
  const canvas = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(WIDTH, HEIGHT, false);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(0.3, -0.5, 1.0);
  scene.add(sun);

  const x0 = new THREE.Vector3(F.x[0], F.x[1], F.x[2]);
  const camera = new THREE.PerspectiveCamera(40, WIDTH / HEIGHT, 0.002, 5);
  camera.up.set(0, 0, 1);  // z up: the hand moves in the x-y plane
  const reach = Math.max(L1 + L2 + L3, Math.abs(H.bases[1][0] - H.bases[0][0]));
  camera.position.set(x0.x - 0.35 * reach, x0.y - 1.5 * reach, x0.z + 1.9 * reach);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.copy(new THREE.Vector3(0.5 * (H.bases[0][0] + H.bases[1][0]),
                                         0.5 * (x0.y + 0.5 * (H.bases[0][1] + H.bases[1][1])),
                                         x0.z));
  controls.update();

  const grid = new THREE.GridHelper(0.4, 40, 0xbbbbbb, 0xdddddd);
  grid.rotation.x = Math.PI / 2;  // the x-y plane
  grid.position.set(controls.target.x, controls.target.y, -W - 0.0005);
  scene.add(grid);

  const mat = (color) => new THREE.MeshLambertMaterial({ color });
  const linkMat = mat(0x6d7f99), jointMat = mat(0x2f3b4f);
  const fingerColors = [0x2f6fd6, 0xd23c77];

  // A box from the origin along +x, of length len (its group is placed and turned).
  function rod(len, thick, material) {
    const m = new THREE.Mesh(new THREE.BoxBufferGeometry(len, thick, thick), material);
    m.position.x = len / 2;
    const g = new THREE.Group();
    g.add(m);
    return g;
  }
  function joint(radius, height) {
    const m = new THREE.Mesh(new THREE.CylinderBufferGeometry(radius, radius, height, 20), jointMat);
    m.rotation.x = Math.PI / 2;  // axis along z
    return m;
  }

  const fingers = [0, 1].map((i) => {
    const f = {};
    f.base = joint(0.006, 0.014);
    f.base.position.set(...H.bases[i]);
    f.link1 = rod(L1, 0.008, linkMat);
    f.elbow = joint(0.005, 0.012);
    f.link23 = rod(L2 + L3, 0.007, linkMat);
    f.wrist = new THREE.Mesh(new THREE.TorusBufferGeometry(0.0045, 0.0012, 8, 20), jointMat);
    // The hemispherical fingertip: its pole along the distal axis e(a) (local +y),
    // four coloured quarters that turn with the torsion angle q_i3.
    f.tip = new THREE.Group();
    f.twist = new THREE.Group();
    for (let k = 0; k < 4; ++k) {
      const g = new THREE.SphereBufferGeometry(R, 12, 8, k * Math.PI / 2, Math.PI / 2, 0, Math.PI / 2);
      const color = k % 2 ? 0xf2f2f2 : fingerColors[i];
      const m = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color, side: THREE.DoubleSide }));
      f.twist.add(m);
    }
    // the dome's open side closed by a disc (facing the link)
    const cap = new THREE.Mesh(new THREE.CircleBufferGeometry(R, 24), mat(0xb0b6c0));
    cap.rotation.x = Math.PI / 2;
    f.twist.add(cap);
    f.tip.add(f.twist);
    for (const o of [f.base, f.link1, f.elbow, f.link23, f.wrist, f.tip]) scene.add(o);
    return f;
  });

  // The cube, its frame, the contact points and their traces (in the object frame).
  const cube = new THREE.Group();
  const cubeMesh = new THREE.Mesh(new THREE.BoxBufferGeometry(2 * W, 2 * W, 2 * W), mat(0xff8c1a));
  cube.add(cubeMesh);
  const axes = new THREE.AxesHelper(1.35 * W);
  cube.add(axes);
  scene.add(cube);
  const side = [-1, 1];  // finger 1 touches the -X face, finger 2 the +X face
  const traces = [], dots = [], arrows = [];
  for (let i = 0; i < 2; ++i) {
    const pts = new Float32Array(3 * N);
    for (let k = 0; k < N; ++k) {
      const Y = F.locus ? F.locus[4 * k + 2 * i] : 0, Z = F.locus ? F.locus[4 * k + 2 * i + 1] : 0;
      pts.set([side[i] * W * 1.004, Y === null ? NaN : Y, Z === null ? NaN : Z], 3 * k);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
    const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: fingerColors[i] }));
    traces.push(line);
    cube.add(line);
    const dot = new THREE.Mesh(new THREE.SphereBufferGeometry(0.0012, 10, 8),
                               new THREE.MeshBasicMaterial({ color: fingerColors[i] }));
    dots.push(dot);
    cube.add(dot);
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.01, 0xcc2222);
    for (const part of [arrow.line, arrow.cone]) {  // drawn over the fingertip that hides it
      part.material.depthTest = false;
      part.renderOrder = 10;
    }
    arrows.push(arrow);
    scene.add(arrow);
  }
  if (!F.locus) for (const o of [...traces, ...dots]) o.visible = false;

  // Force arrows: 0.04 m per N, drawn from outside the face onto the contact point.
  const ARROW_PER_N = 0.04;
  const tmp = new THREE.Vector3();

  function show(k) {
    for (let i = 0; i < 2; ++i) {
      const f = fingers[i];
      const q1 = F.q[6 * k + 3 * i], q2 = F.q[6 * k + 3 * i + 1], q3 = F.q[6 * k + 3 * i + 2];
      const a = q1 + q2, b = H.bases[i];
      const elbow = [b[0] + L1 * Math.cos(q1), b[1] + L1 * Math.sin(q1), b[2]];
      const e = [Math.cos(a), Math.sin(a), 0];
      f.link1.position.set(...b);
      f.link1.rotation.set(0, 0, q1);
      f.elbow.position.set(...elbow);
      f.link23.position.set(...elbow);
      f.link23.rotation.set(0, 0, a);
      f.wrist.position.set(elbow[0] + L2 * e[0], elbow[1] + L2 * e[1], elbow[2]);
      f.wrist.rotation.set(0, Math.PI / 2, a, 'ZYX');
      // x_0i = b_i + l1 e(q_i1) + (l2 + l3) e(a)  (docs/model.md §1)
      f.tip.position.set(elbow[0] + (L2 + L3) * e[0], elbow[1] + (L2 + L3) * e[1], elbow[2]);
      f.tip.rotation.set(0, 0, a - Math.PI / 2);  // local +y along e(a)
      f.twist.rotation.set(0, q3, 0);             // the torsional joint
    }
    cube.position.set(F.x[3 * k], F.x[3 * k + 1], F.x[3 * k + 2]);
    cube.quaternion.set(F.quat[4 * k + 1], F.quat[4 * k + 2], F.quat[4 * k + 3], F.quat[4 * k]);
    cube.updateMatrixWorld();
    for (let i = 0; i < 2; ++i) {
      traces[i].geometry.setDrawRange(0, k + 1);
      const Y = F.locus ? F.locus[4 * k + 2 * i] : 0, Z = F.locus ? F.locus[4 * k + 2 * i + 1] : 0;
      dots[i].position.set(side[i] * W * 1.004, Y, Z);
      const fN = F.force ? F.force[2 * k + i] : null;
      if (fN === null || !(fN > 0)) {
        arrows[i].visible = false;
        continue;
      }
      arrows[i].visible = true;
      const dir = new THREE.Vector3(-side[i], 0, 0).applyQuaternion(cube.quaternion);
      const len = Math.max(fN * ARROW_PER_N, 0.002);
      const at = dots[i].getWorldPosition(tmp).clone().addScaledVector(dir, -len);
      arrows[i].position.copy(at);
      arrows[i].setDirection(dir);
      arrows[i].setLength(len, Math.min(0.006, 0.4 * len), Math.min(0.004, 0.3 * len));
    }
    renderer.render(scene, camera);
    panel(k);
    cursor(F.t[k]);
    drawFaces(k);
  }

  // ---------------------------------------------------------------- panel
  const scrub = document.getElementById('scrub');
  const fmt = (v, d = 3) => (v === null || v === undefined || !isFinite(v) ? '–' : Number(v).toFixed(d));
  const status = document.getElementById('status');
  const meta = D.meta;
  const ok = meta.status === 'ok';
  status.className = ok ? 'ok' : 'bad';
  status.textContent = ok
    ? `status ok: ${fmt(F.t[N - 1], 3)} s simulated`
    : `status ${meta.status} at t = ${fmt(meta.status_time, 4)} s: ${meta.status_message}`;

  const maxOf = (a) => (a ? a.reduce((m, v) => (v !== null && v > m ? v : m), 0) : 0);
  const fMax = maxOf(F.force) || 1, kMax = maxOf(F.strain) || 1;
  const gauges = document.getElementById('gauges');
  gauges.innerHTML = '<tr><th></th><th>q<sub>i3</sub> [deg]</th><th>f<sub>i</sub> [N]</th>' +
    '<th>K<sub>ωi</sub> [mJ]</th><th>util.</th></tr>' +
    [0, 1].map((i) => `<tr><td style="color:#${fingerColors[i].toString(16)}">finger ${i + 1}</td>` +
      `<td id="g_q${i}"></td><td><span class="bar" id="b_f${i}"></span> <span id="g_f${i}"></span></td>` +
      `<td><span class="bar" id="b_k${i}"></span> <span id="g_k${i}"></span></td><td id="g_u${i}"></td></tr>`).join('');
  function panel(k) {
    for (let i = 0; i < 2; ++i) {
      document.getElementById('g_q' + i).textContent = fmt(F.q[6 * k + 3 * i + 2] * 180 / Math.PI, 2);
      const fN = F.force ? F.force[2 * k + i] : null, K = F.strain ? F.strain[2 * k + i] : null;
      document.getElementById('g_f' + i).textContent = fmt(fN, 3);
      document.getElementById('b_f' + i).style.width = (60 * Math.max(0, fN || 0) / fMax) + 'px';
      document.getElementById('g_k' + i).textContent = fmt(K === null ? null : K * 1e3, 3);
      document.getElementById('b_k' + i).style.width = (60 * Math.max(0, K || 0) / kMax) + 'px';
      document.getElementById('g_u' + i).textContent = F.utilization ? fmt(F.utilization[2 * k + i], 3) : 'n/a';
    }
    document.getElementById('time').textContent = `t = ${fmt(F.t[k], 3)} s  (${k + 1}/${N})`;
    scrub.value = k;
  }

  // ---------------------------------------------------------------- plots
  const plotsDiv = document.getElementById('plots');
  const stopAt = ok ? null : meta.status_time;
  const series2 = (a, i) => (a ? P.t.map((_, k) => a[2 * k + i]) : null);
  const plots = [
    { title: 'grasping force f_i [N]', lines: [series2(P.normal_force, 0), series2(P.normal_force, 1)] },
    { title: 'strain potential K_ωi [mJ]', scale: 1e3,
      lines: [series2(P.strain_potential, 0), series2(P.strain_potential, 1)] },
    { title: 'friction utilization (slip at 1)', one: true,
      lines: [series2(P.friction_utilization, 0), series2(P.friction_utilization, 1)] },
    { title: 'object error |x̃ − x_d| [mm], θ̃ − θ_d [mrad]',
      lines: [P.position_error && P.position_error.map((v) => v * 1e3),
              P.attitude_error && P.attitude_error.map((v) => v * 1e3)] },
  ];
  const t0 = P.t[0], t1 = Math.max(P.t[P.t.length - 1], t0 + 1e-9);
  for (const p of plots) {
    const title = document.createElement('div');
    title.textContent = p.title;
    const c = document.createElement('canvas');
    c.width = 350; c.height = 84; c.className = 'plot';
    const box = document.createElement('div');
    box.style.position = 'relative';
    const line = document.createElement('div');  // the cursor: moved, not redrawn
    line.style.cssText = 'position:absolute;top:3px;width:1px;height:70px;background:#000;left:0';
    box.append(c, line);
    plotsDiv.append(title, box);
    p.canvas = c;
    p.cursor = line;
    p.present = p.lines.some((l) => l);
    const vals = [];
    for (const l of p.lines) if (l) for (const v of l) if (v !== null && isFinite(v)) vals.push(v * (p.scale || 1));
    p.lo = vals.length ? Math.min(0, vals.reduce((m, v) => Math.min(m, v), Infinity)) : 0;
    p.hi = vals.length ? vals.reduce((m, v) => Math.max(m, v), -Infinity) : 1;
    if (p.one) p.hi = Math.max(p.hi, 1.05);
    if (!(p.hi > p.lo)) p.hi = p.lo + 1;
  }
  function drawPlot(p) {
    const g = p.canvas.getContext('2d'), w = p.canvas.width, h = p.canvas.height;
    g.clearRect(0, 0, w, h);
    if (!p.present) {
      g.fillStyle = '#888';
      g.fillText('not recorded in this file', 10, h / 2);
      return;
    }
    const X = (t) => 34 + (w - 40) * (t - t0) / (t1 - t0);
    const Y = (v) => h - 12 - (h - 20) * (v - p.lo) / (p.hi - p.lo);
    g.strokeStyle = '#ccc'; g.beginPath(); g.moveTo(34, Y(0)); g.lineTo(w - 6, Y(0)); g.stroke();
    g.fillStyle = '#666'; g.font = '10px sans-serif';
    g.fillText(p.hi.toPrecision(3), 2, 12); g.fillText(p.lo.toPrecision(3), 2, h - 12);
    g.fillText(`${t0.toFixed(1)} s`, 34, h - 1); g.fillText(`${t1.toFixed(1)} s`, w - 40, h - 1);
    if (p.one) { g.setLineDash([3, 3]); g.strokeStyle = '#c33'; g.beginPath(); g.moveTo(34, Y(1)); g.lineTo(w - 6, Y(1)); g.stroke(); g.setLineDash([]); }
    p.lines.forEach((l, i) => {
      if (!l) return;
      g.strokeStyle = '#' + fingerColors[i].toString(16);
      g.beginPath();
      let pen = false;
      for (let k = 0; k < l.length; ++k) {
        const v = l[k];
        if (v === null || !isFinite(v)) { pen = false; continue; }
        const px = X(P.t[k]), py = Y(v * (p.scale || 1));
        if (pen) g.lineTo(px, py); else g.moveTo(px, py);
        pen = true;
      }
      g.stroke();
    });
    if (stopAt !== null && isFinite(stopAt)) {
      g.strokeStyle = '#d00'; g.beginPath(); g.moveTo(X(stopAt), 4); g.lineTo(X(stopAt), h - 10); g.stroke();
    }
  }
  plots.forEach(drawPlot);
  function cursor(t) {
    for (const p of plots) {
      const x = 34 + (p.canvas.width - 40) * (t - t0) / (t1 - t0);
      p.cursor.style.transform = `translateX(${x + 1}px)`;
      p.cursor.style.display = p.present ? '' : 'none';
    }
  }

  // The contact points on the faces (object frame), with their traces: the
  // trace is drawn on as time goes on (again from the start after a seek back),
  // the current point is a DOM dot.
  const faces = document.createElement('canvas');
  faces.width = 350; faces.height = 170; faces.className = 'plot';
  const facesTitle = document.createElement('div');
  facesTitle.textContent = 'contact points on the faces (Y, Z in the object frame)';
  const facesBox = document.createElement('div');
  facesBox.style.position = 'relative';
  facesBox.append(faces);
  plotsDiv.append(facesTitle, facesBox);
  const FS = 150, faceX = (i) => 15 + i * 175, FY = 10;
  // finger 1 looks at the -X face from outside: its Y points left
  const fpx = (i, Y) => faceX(i) + FS / 2 + (i ? 1 : -1) * Y / W * FS / 2;
  const fpy = (Z) => FY + FS / 2 - Z / W * FS / 2;
  const faceDots = [0, 1].map((i) => {
    const d = document.createElement('div');
    d.style.cssText = `position:absolute;left:0;top:0;width:7px;height:7px;border-radius:4px;` +
                      `background:#${fingerColors[i].toString(16)}`;
    const label = document.createElement('div');
    label.style.cssText = `position:absolute;left:${faceX(i) + 4}px;top:${FY + FS - 14}px;font-size:10px;color:#444`;
    facesBox.append(d, label);
    return { d, label };
  });
  let tracedTo = -1;
  function faceFrame(g) {
    g.clearRect(0, 0, faces.width, faces.height);
    for (let i = 0; i < 2; ++i) {
      g.strokeStyle = '#999'; g.strokeRect(faceX(i), FY, FS, FS);
      g.fillStyle = '#666'; g.font = '10px sans-serif';
      g.fillText(`finger ${i + 1}: ${i ? '+' : '−'}X face`, faceX(i) + 3, FY + 11);
      if (!F.locus) g.fillText('contact_locus not recorded', faceX(i) + 10, FY + FS / 2);
    }
  }
  function drawFaces(k) {
    const g = faces.getContext('2d');
    if (k < tracedTo || tracedTo < 0) { faceFrame(g); tracedTo = 0; }
    if (!F.locus) return;
    for (let i = 0; i < 2; ++i) {
      g.strokeStyle = '#' + fingerColors[i].toString(16);
      g.beginPath();
      let pen = false;
      for (let j = Math.max(tracedTo - 1, 0); j <= k; ++j) {
        const Y = F.locus[4 * j + 2 * i], Z = F.locus[4 * j + 2 * i + 1];
        if (Y === null || Z === null) { pen = false; continue; }
        if (pen) g.lineTo(fpx(i, Y), fpy(Z)); else g.moveTo(fpx(i, Y), fpy(Z));
        pen = true;
      }
      g.stroke();
      const Y = F.locus[4 * k + 2 * i], Z = F.locus[4 * k + 2 * i + 1];
      const { d, label } = faceDots[i];
      d.style.display = Y === null || Z === null ? 'none' : '';
      if (Y !== null && Z !== null) {
        d.style.transform = `translate(${fpx(i, Y) - 3.5}px, ${fpy(Z) - 3.5}px)`;
        label.textContent = `Y ${(Y * 1e3).toFixed(2)}, Z ${(Z * 1e3).toFixed(2)} mm`;
      }
    }
    tracedTo = k;
  }

  // The scrubber's marks: where the run stopped.
  const marks = document.getElementById('marks').getContext('2d');
  if (stopAt !== null && isFinite(stopAt)) {
    const x = 240 + (720 - 410) * (stopAt - F.t[0]) / Math.max(F.t[N - 1] - F.t[0], 1e-9);
    marks.fillStyle = '#d00'; marks.font = '11px sans-serif';
    marks.fillText(`▲ ${meta.status} at ${fmt(stopAt, 3)} s`, Math.min(x, 560), 12);
  }

  // ---------------------------------------------------------------- info
  let plugins = [];
  try { plugins = JSON.parse(meta.plugins || '[]'); } catch (e) { errors.push('plugins: ' + e); }
  const esc = (s) => String(s).replace(/[&<>]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;' }[c]));
  document.getElementById('info').innerHTML =
    `<b>${esc(meta.file)}</b>${meta.run === null ? '' : ` run ${meta.run}`} (${esc(meta.schema)}), ` +
    `${N} frames; written by ${esc(meta.source)}<br>` +
    'plugins: ' + plugins.map((p) => `${esc(p.kind)} <b>${esc(p.name)}</b> ${esc(p.version)}`).join(', ') +
    `<br>hand: links ${H.link_lengths.map((v) => (v * 1e3).toFixed(0)).join(', ')} mm, ` +
    `fingertip radius ${(R * 1e3).toFixed(1)} mm, cube ${(2 * W * 1e3).toFixed(0)} mm` +
    `<details><summary>resolved config</summary><pre>${esc(meta.config_yaml)}</pre></details>`;

  // ---------------------------------------------------------------- playback
  scrub.max = String(N - 1);
  let frame = 0, playing = false, simTime = F.t[0], last = null, shown = 0;
  const speedSel = document.getElementById('speed'), playBtn = document.getElementById('play');
  function frameAt(t) {  // the last frame at or before t
    let lo = 0, hi = N - 1;
    while (lo < hi) { const m = (lo + hi + 1) >> 1; if (F.t[m] <= t + 1e-12) lo = m; else hi = m - 1; }
    return lo;
  }
  function setPlaying(p) { playing = p; playBtn.textContent = p ? 'pause' : 'play'; last = null; }
  let ticks = 0, firstTick = null, lastTick = null;  // (the test hook's)
  function tick(now) {
    if (!playing) return;
    ++ticks;
    if (firstTick === null) firstTick = now;
    lastTick = now;
    if (last !== null) simTime += (now - last) / 1000 * Number(speedSel.value);
    last = now;
    if (simTime >= F.t[N - 1]) { simTime = F.t[N - 1]; setPlaying(false); }
    const k = frameAt(simTime);
    if (k !== frame) { frame = k; show(k); shown++; }
    if (playing) requestAnimationFrame(tick);
  }
  playBtn.onclick = () => {
    if (!playing && frame === N - 1) { frame = 0; simTime = F.t[0]; show(0); }
    setPlaying(!playing);
    if (playing) requestAnimationFrame(tick);
  };
  scrub.oninput = () => { frame = Number(scrub.value); simTime = F.t[frame]; show(frame); };
  window.addEventListener('keydown', (e) => { if (e.code === 'Space') { e.preventDefault(); playBtn.onclick(); } });
  controls.addEventListener('change', () => renderer.render(scene, camera));

  // ---------------------------------------------------------------- test hooks
  // window.torsimView: seek(t) shows that time and returns a probe (the frame,
  // the cube's centre projected to canvas pixels, the errors seen); bench(n)
  // renders n frames and returns their times; play(seconds) plays in real time
  // and resolves to the frame rate achieved. #t=2.5 in the URL shows 2.5 s.
  function probe(k) {
    const c = cube.position.clone().project(camera);
    return {
      t: F.t[k], frame: k, frames: N,
      cube_px: [(c.x + 1) / 2 * WIDTH, (1 - c.y) / 2 * HEIGHT],
      object_position: [F.x[3 * k], F.x[3 * k + 1], F.x[3 * k + 2]],
      cube_px_size: 2 * W / (camera.position.distanceTo(cube.position) *
                             Math.tan(camera.fov * Math.PI / 360)) * HEIGHT / 2,
      status: meta.status, status_time: meta.status_time, t_last: F.t[N - 1],
      status_text: status.textContent, errors: errors.slice(),
    };
  }
  window.torsimView = {
    seek(t) { setPlaying(false); frame = frameAt(t); simTime = F.t[frame]; show(frame); return probe(frame); },
    bench(n) {
      const ms = [];
      for (let j = 0; j < n; ++j) {
        const a = performance.now();
        show(j % N);
        renderer.getContext().finish();
        ms.push(performance.now() - a);
      }
      ms.sort((a, b) => a - b);
      return { frames: n, mean_ms: ms.reduce((s, v) => s + v, 0) / n, median_ms: ms[n >> 1],
               max_ms: ms[n - 1] };
    },
    play(seconds) {
      frame = 0; simTime = F.t[0]; show(0); shown = 0; ticks = 0;
      firstTick = lastTick = null;
      const start = performance.now();
      setPlaying(true);
      requestAnimationFrame(tick);
      return new Promise((done) => setTimeout(() => {
        const wall = (performance.now() - start) / 1000;
        setPlaying(false);
        // shown: frames drawn; ticks: the browser's animation callbacks (its
        // display rate); first_tick, last_tick: when the first and the last
        // came [s from the start; a frame's time, which may precede it], the
        // span the player's clock ran over
        done({ wall, shown, ticks, fps: shown / wall, display_fps: ticks / wall,
               simulated: simTime - F.t[0],
               first_tick: firstTick === null ? null : (firstTick - start) / 1000,
               last_tick: lastTick === null ? null : (lastTick - start) / 1000 });
      }, seconds * 1000));
    },
  };
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.has('t')) window.torsimView.seek(Number(hash.get('t')));
  else show(0);
})();
