// The replay of a torsim run (the page `torsim view` writes). TORSIM holds
// the run: meta (status, plugins, config, a study run's swept values), hand
// (proportions from the run's config), frames (the samples nearest to
// k / fps) and plots (600 buckets, each its first sample and every series'
// minimum and maximum). Frames are flat
// arrays: q 6 per frame (finger-major), x 3, quat 4 (w x y z), locus 4
// (finger, Y Z), force/strain/utilization 2.
//
// URL parameters, in the hash (docs/viewer.md): #t=2.5 shows that time,
// paused; #camera=AZ,EL,DIST places the camera at azimuth AZ and elevation EL
// [deg] and DIST [m] from the point it looks at; #play=S plays S seconds;
// #bench=N renders N frames. Each logs "TORSIM_PROBE {json}" (the test hooks'
// window.torsimView.probe()). Without WebGL the 3-D scene is replaced by a
// message and everything else (time bar, gauges, plots, contact points) works.
(function () {
  'use strict';
  const errors = [];
  window.addEventListener('error', (e) => errors.push(String(e.message)));

  // The page holds one run or several of a study (TORSIM.order); #run=K picks one.
  const urlRun = new URLSearchParams(location.hash.slice(1)).get('run');
  const runKey = urlRun !== null && TORSIM.runs[urlRun] ? urlRun : String(TORSIM.order[0]);
  const missingRun = urlRun !== null && !TORSIM.runs[urlRun] ? urlRun : null;
  const D = TORSIM.runs[runKey], F = D.frames, H = D.hand, P = D.plots;
  const N = F.t.length;
  // The object as its shape plugin draws it (Shape::view): a box of half-edges,
  // an ellipsoid of semi-axes (a ball) or a cylinder ("cylinder": axis z; "cylinder-y",
  // "cylinder-x": axis y or x), its half-extents along the body's axes.
  const O = H.object, HE = O.half_extent;
  const W = HE[0], R = H.tip_radius;
  // The object-frame x of the contact point at (Y, Z) on the side s = ∓1 (the
  // locus records y and z; the shapes are symmetric about x = 0).
  const surfaceX = (s, Y, Z) => {
    if (O.primitive === 'box') return s * HE[0];
    if (O.primitive === 'cylinder') return s * Math.sqrt(Math.max(0, HE[0] * HE[0] - Y * Y));
    if (O.primitive === 'cylinder-y') return s * Math.sqrt(Math.max(0, HE[0] * HE[0] - Z * Z));
    if (O.primitive === 'cylinder-x') return s * HE[0];  // its flat caps
    return s * HE[0] * Math.sqrt(Math.max(0, 1 - (Y / HE[1]) ** 2 - (Z / HE[2]) ** 2));
  };
  const [L1, L2, L3] = H.link_lengths;
  let WIDTH = 720, HEIGHT = 540;

  // ---------------------------------------------------------------- scene
  const canvas = document.getElementById('scene');
  // WebGL first asked for on a canvas of our own, so that a browser without
  // it gets a message instead of three.js's exception and a blank page.
  let renderer = null, noGL = null;
  {
    const probeCanvas = document.createElement('canvas');
    let gl = null;
    try { gl = window.WebGLRenderingContext && (probeCanvas.getContext('webgl2') || probeCanvas.getContext('webgl')); } catch (e) { gl = null; }
    if (!gl) {
      noGL = 'this browser gives the page no WebGL context (WebGL is disabled, or there is no ' +
             'GPU and no software renderer)';
    } else {
      try {
        renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
        renderer.setPixelRatio(1);
      } catch (e) {
        noGL = 'three.js could not start WebGL: ' + (e && e.message ? e.message : e);
        renderer = null;
      }
    }
  }
  const render = () => { if (renderer) renderer.render(scene, camera); };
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
  grid.position.set(controls.target.x, controls.target.y, -HE[2] - 0.0005);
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

  // The object, its frame, the contact points and their traces (in the object frame).
  const cube = new THREE.Group();
  let objectGeometry;
  if (O.primitive === 'box') {
    objectGeometry = new THREE.BoxBufferGeometry(2 * HE[0], 2 * HE[1], 2 * HE[2]);
  } else if (O.primitive === 'cylinder') {
    objectGeometry = new THREE.CylinderBufferGeometry(HE[0], HE[0], 2 * HE[2], 48);
    objectGeometry.rotateX(Math.PI / 2);  // three.js's axis is y, the shape's z
  } else if (O.primitive === 'cylinder-y') {
    objectGeometry = new THREE.CylinderBufferGeometry(HE[0], HE[0], 2 * HE[1], 48);
  } else if (O.primitive === 'cylinder-x') {
    objectGeometry = new THREE.CylinderBufferGeometry(HE[1], HE[1], 2 * HE[0], 48);
    objectGeometry.rotateZ(Math.PI / 2);  // three.js's y onto the shape's x
  } else {
    objectGeometry = new THREE.SphereBufferGeometry(1, 48, 32);
    objectGeometry.scale(HE[0], HE[1], HE[2]);
  }
  const cubeMesh = new THREE.Mesh(objectGeometry, mat(0xff8c1a));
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
      pts.set([Y === null || Z === null ? NaN : surfaceX(side[i], Y, Z) * 1.004,
               Y === null ? NaN : Y, Z === null ? NaN : Z], 3 * k);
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
      dots[i].position.set(surfaceX(side[i], Y, Z) * 1.004, Y, Z);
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
    render();
    panel(k);
    cursor(F.t[k]);
    drawFaces(k);
  }

  // ---------------------------------------------------------------- panel
  const scrub = document.getElementById('scrub');
  const fmt = (v, d = 3) => (v === null || v === undefined || !isFinite(v) ? '–' : Number(v).toFixed(d));
  const esc = (s) => String(s).replace(/[&<>]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;' }[c]));
  const status = document.getElementById('status');
  const meta = D.meta;
  const ok = meta.status === 'ok';
  const stopAt = ok ? null : meta.status_time;
  const tEnd = stopAt !== null && isFinite(stopAt) ? Math.max(stopAt, F.t[N - 1]) : F.t[N - 1];
  status.className = ok ? 'ok' : 'bad';
  status.textContent = ok
    ? `status ok: ${fmt(F.t[N - 1], 3)} s simulated`
    : `status ${meta.status} at t = ${fmt(meta.status_time, 4)} s: ${meta.status_message}`;
  if (!ok && stopAt !== null && isFinite(stopAt) && stopAt > F.t[N - 1] + 1e-9)
    status.textContent += ` (its last sample is at ${fmt(F.t[N - 1], 4)} s, the last point of ` +
      `the output grid before it${isFinite(meta.output_dt) ? `, output.dt = ${meta.output_dt} s` : ''})`;

  // The header: the file, the run of a study and its swept values.
  const headEl = document.getElementById('head');
  headEl.innerHTML =
    `<b>${esc(meta.file)}</b>${meta.run === null ? '' : ` — run ${meta.run} of the study`}` +
    ` (${esc(meta.schema)})` +
    (TORSIM.order.length > 1
      ? ` <select id="runsel" title="the run shown (#run=K)">` +
        TORSIM.order.map((r) => `<option value="${r}"${String(r) === runKey ? ' selected' : ''}>run ${r}</option>`).join('') +
        '</select>'
      : '') +
    (missingRun !== null
      ? ` <span style="color:#b00">#run=${esc(missingRun)} is not in this page (its runs: ${TORSIM.order.join(', ')})</span>`
      : '');
  const runSel = document.getElementById('runsel');
  if (runSel) {
    runSel.onchange = () => {
      const h = new URLSearchParams(location.hash.slice(1));
      h.set('run', runSel.value);
      h.delete('t');
      location.hash = h.toString();
    };
  }
  // another run: the page starts again with it
  window.addEventListener('hashchange', () => {
    const r = new URLSearchParams(location.hash.slice(1)).get('run');
    if (r !== null && r !== runKey) location.reload();
  });
  document.getElementById('swept').innerHTML = (meta.swept || []).length
    ? 'swept: ' + meta.swept.map(([k, v]) => `<code>${esc(k)}</code> = <b>${esc(v)}</b>`).join(', ')
    : '';

  const maxOf = (a) => (a ? a.reduce((m, v) => (v !== null && v > m ? v : m), 0) : 0);
  const fMax = maxOf(F.force) || 1, kMax = maxOf(F.strain) || 1;
  const gauges = document.getElementById('gauges');
  // Fixed columns and fixed decimals: the table never re-wraps while playing.
  gauges.innerHTML = '<colgroup><col style="width:62px"><col style="width:62px"><col style="width:104px">' +
    '<col style="width:104px"><col style="width:48px"></colgroup>' +
    '<tr><th></th><th>q<sub>i3</sub> [deg]</th><th>f<sub>i</sub> [N]</th>' +
    '<th>K<sub>ωi</sub> [mJ]</th><th>util.</th></tr>' +
    [0, 1].map((i) => `<tr><td style="color:#${fingerColors[i].toString(16)}">finger ${i + 1}</td>` +
      `<td id="g_q${i}"></td><td><span class="barbox"><span class="bar" id="b_f${i}"></span></span> <span id="g_f${i}"></span></td>` +
      `<td><span class="barbox"><span class="bar" id="b_k${i}"></span></span> <span id="g_k${i}"></span></td><td id="g_u${i}"></td></tr>`).join('');
  function panel(k) {
    for (let i = 0; i < 2; ++i) {
      document.getElementById('g_q' + i).textContent = fmt(F.q[6 * k + 3 * i + 2] * 180 / Math.PI, 2);
      const fN = F.force ? F.force[2 * k + i] : null, K = F.strain ? F.strain[2 * k + i] : null;
      document.getElementById('g_f' + i).textContent = fmt(fN, 3);
      document.getElementById('b_f' + i).style.width = (40 * Math.min(1, Math.max(0, fN || 0) / fMax)) + 'px';
      document.getElementById('g_k' + i).textContent = fmt(K === null ? null : K * 1e3, 3);
      document.getElementById('b_k' + i).style.width = (40 * Math.min(1, Math.max(0, K || 0) / kMax)) + 'px';
      document.getElementById('g_u' + i).textContent = F.utilization ? fmt(F.utilization[2 * k + i], 3) : 'n/a';
    }
    document.getElementById('time').textContent = `t = ${fmt(F.t[k], 3)} s  (${k + 1}/${N})`;
    scrub.value = k;
  }

  // ---------------------------------------------------------------- plots
  // Each plot: a title with its one unit, a legend, ticks on both axes, and
  // a y range that one spike cannot squash: when the extreme lies far beyond
  // the 1st–99th percentile band the axis is clipped there, the clipped
  // samples are marked at the edge and the note under the plot says so.
  const plotsDiv = document.getElementById('plots');
  const series2 = (a, i) => (a ? P.t.map((_, k) => a[2 * k + i]) : null);
  const fingerLegend = [['finger 1', 0], ['finger 2', 1]];
  const plots = [
    { title: 'grasping force f<sub>i</sub>', unit: 'N', legend: fingerLegend,
      lines: [series2(P.normal_force, 0), series2(P.normal_force, 1)] },
    { title: 'strain potential K<sub>ωi</sub>', unit: 'mJ', scale: 1e3, legend: fingerLegend,
      lines: [series2(P.strain_potential, 0), series2(P.strain_potential, 1)] },
    { title: 'friction utilization s (slip at s = 1)', unit: '', one: true, legend: fingerLegend,
      lines: [series2(P.friction_utilization, 0), series2(P.friction_utilization, 1)] },
    { title: 'object position error |x̃ − x<sub>d</sub>|', unit: 'mm', scale: 1e3,
      legend: [['|x̃ − x_d|', 2]], lines: [null, null, P.position_error] },
    { title: 'object attitude error θ̃ − θ<sub>d</sub>', unit: 'mrad', scale: 1e3,
      legend: [['θ̃ − θ_d', 2]], lines: [null, null, P.attitude_error] },
  ];
  const lineColors = ['#' + fingerColors[0].toString(16), '#' + fingerColors[1].toString(16), '#333333'];
  const t0 = P.t[0], t1 = Math.max(tEnd, t0 + 1e-9);
  const PLOT_H = 92, ML = 44, MR = 8, MT = 6, MB = 16;
  const tickFmt = (v, step) => {
    const d = Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9)));
    return Math.abs(v) < step * 1e-6 ? '0' : v.toFixed(d);
  };
  function niceTicks(lo, hi, count) {
    const raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) out.push(v);
    return { step, ticks: out };
  }
  for (const p of plots) {
    const box = document.createElement('div');
    box.className = 'plotbox';
    const head = document.createElement('div');
    head.className = 'plothead';
    head.innerHTML = `${p.title}${p.unit ? ` [${p.unit}]` : ''}<span class="legend">` +
      p.legend.map(([name, c]) => `<span style="color:${lineColors[c]}">━ ${esc(name)}</span>`).join('') +
      '</span>';
    const c = document.createElement('canvas');
    c.height = PLOT_H; c.className = 'plot';
    const line = document.createElement('div');  // the cursor: moved, not redrawn
    line.style.cssText = `position:absolute;top:${17 + MT}px;width:1px;height:${PLOT_H - MT - MB}px;background:#000;left:0`;
    const note = document.createElement('div');
    note.className = 'plotnote';
    note.textContent = '\u00a0';
    box.append(head, c, line, note);
    plotsDiv.append(box);
    Object.assign(p, { box, canvas: c, cursor: line, note, present: p.lines.some((l) => l) });
    const vals = [];
    let maxV = -Infinity, maxT = 0, minV = Infinity, minT = 0;
    for (const l of p.lines) {
      if (!l) continue;
      l.forEach((v, k) => {
        if (v === null || !isFinite(v)) return;
        const w = v * (p.scale || 1);
        vals.push(w);
        if (w > maxV) { maxV = w; maxT = P.t[k]; }
        if (w < minV) { minV = w; minT = P.t[k]; }
      });
    }
    vals.sort((a, b) => a - b);
    const q = (f) => vals[Math.min(vals.length - 1, Math.max(0, Math.round(f * (vals.length - 1))))];
    let lo = vals.length ? Math.min(0, minV) : 0, hi = vals.length ? maxV : 1;
    p.clip = [];
    if (vals.length > 20) {
      const a = q(0.01), b = q(0.99), band = Math.max(b - a, Math.abs(b), Math.abs(a), 1e-12);
      if (maxV > b + 3 * band) {
        hi = b + 0.3 * band;
        p.clip.push(`max ${maxV.toPrecision(3)} at ${maxT.toFixed(3)} s`);
      }
      if (minV < Math.min(0, a) - 3 * band) {
        lo = Math.min(0, a) - 0.3 * band;
        p.clip.push(`min ${minV.toPrecision(3)} at ${minT.toFixed(3)} s`);
      }
    }
    if (p.one) hi = Math.max(hi, 1.1);
    if (!(hi > lo)) hi = lo + 1;
    const yt = niceTicks(lo, hi, 3);
    p.lo = Math.min(lo, yt.ticks[0]);
    p.hi = p.clip.length && maxV > hi ? hi : Math.max(hi, yt.ticks[yt.ticks.length - 1]);
    p.yticks = yt.ticks.filter((v) => v >= p.lo - 1e-12 && v <= p.hi + 1e-12);
    p.ystep = yt.step;
    if (p.clip.length) {
      note.textContent = `▲ axis clipped to [${p.lo.toPrecision(3)}, ${p.hi.toPrecision(3)}]` +
        `${p.unit ? ' ' + p.unit : ''}: ` + p.clip.join(', ');
    }
  }
  const xt = niceTicks(t0, t1, 5);
  const plotX = (w, t) => ML + (w - ML - MR) * (t - t0) / (t1 - t0);
  function drawPlot(p) {
    const g = p.canvas.getContext('2d'), w = p.canvas.width, h = p.canvas.height;
    g.clearRect(0, 0, w, h);
    g.font = '10px sans-serif';
    if (!p.present) {
      g.fillStyle = '#888';
      g.fillText('not recorded in this file', ML + 10, h / 2);
      return;
    }
    const X = (t) => plotX(w, t);
    const Y = (v) => h - MB - (h - MT - MB) * (v - p.lo) / (p.hi - p.lo);
    // axes, grid and ticks
    g.strokeStyle = '#eee'; g.fillStyle = '#555'; g.lineWidth = 1;
    g.textAlign = 'right'; g.textBaseline = 'middle';
    for (const v of p.yticks) {
      const y = Math.round(Y(v)) + 0.5;
      g.beginPath(); g.moveTo(ML, y); g.lineTo(w - MR, y); g.stroke();
      g.fillText(tickFmt(v, p.ystep), ML - 4, y);
    }
    g.textAlign = 'center'; g.textBaseline = 'top';
    for (const t of xt.ticks) {
      const x = Math.round(X(t)) + 0.5;
      g.beginPath(); g.moveTo(x, MT); g.lineTo(x, h - MB); g.stroke();
      g.fillText(tickFmt(t, xt.step), x, h - MB + 3);
    }
    g.textAlign = 'left';
    g.fillText('t [s]', 2, h - MB + 3);
    g.strokeStyle = '#999';
    g.beginPath(); g.moveTo(ML + 0.5, MT); g.lineTo(ML + 0.5, h - MB + 0.5); g.lineTo(w - MR, h - MB + 0.5); g.stroke();
    if (p.lo < 0 && p.hi > 0) { g.strokeStyle = '#bbb'; g.beginPath(); g.moveTo(ML, Y(0)); g.lineTo(w - MR, Y(0)); g.stroke(); }
    if (p.one) {
      g.setLineDash([3, 3]); g.strokeStyle = '#c33';
      g.beginPath(); g.moveTo(ML, Y(1)); g.lineTo(w - MR, Y(1)); g.stroke(); g.setLineDash([]);
    }
    g.save();
    g.beginPath(); g.rect(ML, MT - 1, w - ML - MR, h - MT - MB + 2); g.clip();
    const marks = [];
    p.lines.forEach((l, i) => {
      if (!l) return;
      g.strokeStyle = lineColors[i];
      g.beginPath();
      let pen = false;
      for (let k = 0; k < l.length; ++k) {
        const v = l[k];
        if (v === null || !isFinite(v)) { pen = false; continue; }
        let u = v * (p.scale || 1);
        if (u > p.hi) { marks.push([X(P.t[k]), MT, i, 1]); u = p.hi; }
        if (u < p.lo) { marks.push([X(P.t[k]), h - MB, i, -1]); u = p.lo; }
        const px = X(P.t[k]), py = Y(u);
        if (pen) g.lineTo(px, py); else g.moveTo(px, py);
        pen = true;
      }
      g.stroke();
    });
    g.restore();
    for (const [x, y, i, up] of marks) {
      g.fillStyle = lineColors[i];
      g.beginPath(); g.moveTo(x, y - 1 * up); g.lineTo(x - 3, y + 5 * up); g.lineTo(x + 3, y + 5 * up); g.fill();
    }
    if (stopAt !== null && isFinite(stopAt)) {
      g.strokeStyle = '#d00'; g.beginPath(); g.moveTo(X(stopAt), MT); g.lineTo(X(stopAt), h - MB); g.stroke();
    }
  }
  function cursor(t) {
    for (const p of plots) {
      p.cursor.style.transform = `translateX(${plotX(p.canvas.width, t) + 1}px)`;
      p.cursor.style.display = p.present ? '' : 'none';
    }
  }

  // The contact points on the faces (object frame), with their traces: the
  // trace is drawn on as time goes on (again from the start after a seek back),
  // the current point is a DOM dot.
  const faces = document.createElement('canvas');
  faces.width = 350; faces.height = 170; faces.className = 'plot';
  const facesTitle = document.createElement('div');
  facesTitle.className = 'plothead';
  facesTitle.textContent = 'contact points (Y, Z in the object frame)';
  const facesBox = document.createElement('div');
  facesBox.style.position = 'relative';
  facesBox.append(faces);
  plotsDiv.append(facesTitle, facesBox);
  const FS = 150, faceX = (i) => 15 + i * 175, FY = 10;
  // finger 1 looks at the -X face from outside: its Y points left
  const fpx = (i, Y) => faceX(i) + FS / 2 + (i ? 1 : -1) * Y / HE[1] * FS / 2;
  const fpy = (Z) => FY + FS / 2 - Z / HE[2] * FS / 2;
  const faceDots = [0, 1].map((i) => {
    const d = document.createElement('div');
    d.style.cssText = `position:absolute;left:0;top:0;width:7px;height:7px;border-radius:4px;` +
                      `background:#${fingerColors[i].toString(16)}`;
    const label = document.createElement('div');
    label.style.cssText = `position:absolute;left:${faceX(i) + 4}px;top:${FY + FS - 14}px;font-size:10px;color:#444;white-space:nowrap`;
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
  const marksCanvas = document.getElementById('marks');
  function drawMarks() {
    const w = marksCanvas.clientWidth || 720;
    marksCanvas.width = w;
    const m = marksCanvas.getContext('2d');
    m.clearRect(0, 0, w, 16);
    if (stopAt === null || !isFinite(stopAt)) return;
    const r = scrub.getBoundingClientRect(), r0 = marksCanvas.getBoundingClientRect();
    const x = r.left - r0.left + 8 + (r.width - 16) * (stopAt - F.t[0]) / Math.max(F.t[N - 1] - F.t[0], 1e-9);
    m.fillStyle = '#d00'; m.font = '11px sans-serif';
    const label = `▲ ${meta.status} at ${fmt(stopAt, 3)} s`;
    m.fillText(label, Math.max(0, Math.min(x - 5, w - m.measureText(label).width)), 12);
  }

  // ---------------------------------------------------------------- info
  let plugins = [];
  try { plugins = JSON.parse(meta.plugins || '[]'); } catch (e) { errors.push('plugins: ' + e); }
  document.getElementById('info').innerHTML =
    `${N} frames; written by ${esc(meta.source)}<br>` +
    'plugins: ' + plugins.map((p) => `${esc(p.kind)} <b>${esc(p.name)}</b> ${esc(p.version)}`).join(', ') +
    `<br>hand: links ${H.link_lengths.map((v) => (v * 1e3).toFixed(0)).join(', ')} mm, ` +
    `fingertip radius ${(R * 1e3).toFixed(1)} mm, object ${esc(O.primitive)} ` +
    `${HE.map((v) => (2 * v * 1e3).toFixed(0)).join(' x ')} mm` +
    `<details><summary>resolved config</summary><pre>${esc(meta.config_yaml)}</pre></details>`;

  // ---------------------------------------------------------------- layout
  // The scene fills the width of #main at 4:3, kept within the window's
  // height; the plots fill the side panel. Redrawn on a resize only.
  const stage = document.getElementById('stage'), nogl = document.getElementById('nogl');
  if (noGL) {
    canvas.style.display = 'none';
    nogl.style.display = 'block';
    nogl.innerHTML = `<b>The 3-D view needs WebGL</b>: ${esc(noGL)}.<br><br>` +
      'Everything else on this page works without it: the time bar, the gauges, the plots and ' +
      'the contact points on the faces.<br><br>To see the hand in 3-D, open the page in a browser ' +
      'with WebGL (for headless Chromium: <code>--use-angle=swiftshader --enable-unsafe-swiftshader</code>), ' +
      'or make a video of it with <code>torsim view FILE --video FILE.mp4</code>.';
  }
  function layout() {
    const w = Math.max(240, Math.floor(document.getElementById('main').clientWidth));
    const top = stage.getBoundingClientRect().top + window.scrollY;
    const h = Math.max(220, Math.min(Math.round(w * 0.75), Math.floor(window.innerHeight - top - 44)));
    WIDTH = w; HEIGHT = h;
    if (renderer) renderer.setSize(w, h, true);
    canvas.style.width = w + 'px'; canvas.style.height = h + 'px';
    nogl.style.width = w + 'px'; nogl.style.minHeight = h + 'px';
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    const pw = Math.max(200, Math.floor(plotsDiv.clientWidth) - 2);
    for (const p of plots) { p.canvas.width = pw; drawPlot(p); }
    drawMarks();
  }
  layout();
  window.addEventListener('resize', () => { layout(); show(frame); });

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
  controls.addEventListener('change', render);

  // ---------------------------------------------------------------- camera
  // The camera about the point it looks at (controls.target): azimuth from
  // +x towards +y and elevation above the x-y plane [deg], distance [m].
  function cameraView() {
    const d = camera.position.clone().sub(controls.target), r = d.length();
    return { azimuth: Math.atan2(d.y, d.x) * 180 / Math.PI,
             elevation: Math.asin(Math.max(-1, Math.min(1, d.z / r))) * 180 / Math.PI, distance: r };
  }
  function setCamera(az, el, dist) {
    const a = az * Math.PI / 180, e = el * Math.PI / 180;
    camera.position.set(controls.target.x + dist * Math.cos(e) * Math.cos(a),
                        controls.target.y + dist * Math.cos(e) * Math.sin(a),
                        controls.target.z + dist * Math.sin(e));
    controls.update();
  }

  // ---------------------------------------------------------------- test hooks
  // window.torsimView: seek(t) shows that time and returns a probe (the frame,
  // the cube's centre projected to page pixels, the scene's rectangle, the
  // camera, the errors seen); layout() the rectangles of the panel's parts;
  // plots() each plot's axis, ticks, legend and clipping; bench(n) renders n
  // frames and returns their times; play(seconds) plays in real time and
  // resolves to the frame rate achieved.
  const rectOf = (el) => { const r = el.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; };
  function probe(k) {
    const c = cube.position.clone().project(camera);
    const sr = canvas.getBoundingClientRect();
    return {
      t: F.t[k], frame: k, frames: N, webgl: renderer !== null, no_webgl_reason: noGL,
      scene_rect: rectOf(noGL ? nogl : canvas),
      cube_px: noGL ? null : [sr.left + (c.x + 1) / 2 * WIDTH, sr.top + (1 - c.y) / 2 * HEIGHT],
      object_position: [F.x[3 * k], F.x[3 * k + 1], F.x[3 * k + 2]],
      cube_px_size: 2 * W / (camera.position.distanceTo(cube.position) *
                             Math.tan(camera.fov * Math.PI / 360)) * HEIGHT / 2,
      camera: cameraView(),
      status: meta.status, status_time: meta.status_time, t_last: F.t[N - 1], t_end_shown: tEnd,
      run: meta.run, runs: TORSIM.order, missing_run: missingRun,
      status_text: status.textContent, header: document.getElementById('head').textContent,
      swept_text: document.getElementById('swept').textContent, errors: errors.slice(),
    };
  }
  window.torsimView = {
    seek(t) { setPlaying(false); frame = frameAt(t); simTime = F.t[frame]; show(frame); return probe(frame); },
    probe() { return probe(frame); },
    // torsim view --video: the span to film, and whether there is a 3-D view.
    video() { return { webgl: renderer !== null, t0: F.t[0], t1: F.t[N - 1], frames: N }; },
    camera(az, el, dist) { setCamera(az, el, dist); show(frame); return probe(frame); },
    layout() {
      const out = { window: [window.innerWidth, window.innerHeight],
                    scroll_width: document.documentElement.scrollWidth,
                    scene: rectOf(noGL ? nogl : canvas), gauges: rectOf(gauges), status: rectOf(status),
                    time: rectOf(document.getElementById('time')), faces: rectOf(faces) };
      plots.forEach((p, i) => { out['plot' + i] = rectOf(p.canvas); });
      return out;
    },
    plots() {
      return plots.map((p) => {
        const g = p.canvas.getContext('2d'), w = p.canvas.width, h = p.canvas.height;
        const px = g.getImageData(0, 0, w, h).data;
        let ink = 0;
        for (let j = 3; j < px.length; j += 4) if (px[j] > 0) ++ink;
        return { title: p.box.querySelector('.plothead').textContent, unit: p.unit,
                 lo: p.lo, hi: p.hi, yticks: p.yticks, xticks: xt.ticks, clipped: p.clip,
                 note: p.note.textContent, legend: p.legend.map(([n]) => n), present: p.present,
                 width: w, ink };
      });
    },
    bench(n) {
      const ms = [];
      for (let j = 0; j < n; ++j) {
        const a = performance.now();
        show(j % N);
        if (renderer) renderer.getContext().finish();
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
  if (hash.has('camera')) {
    const v = hash.get('camera').split(',').map(Number);
    if (v.length === 3 && v.every(isFinite) && v[2] > 0) setCamera(v[0], v[1], v[2]);
    else errors.push(`#camera=${hash.get('camera')}: give AZ,EL,DIST (degrees, degrees, metres > 0)`);
  }
  if (hash.has('t')) window.torsimView.seek(Number(hash.get('t')));
  else show(0);
  const log = (o) => console.log('TORSIM_PROBE ' + JSON.stringify(o));
  if (hash.has('bench')) log(window.torsimView.bench(Number(hash.get('bench')) || 100));
  else if (hash.has('play')) window.torsimView.play(Number(hash.get('play')) || 3).then(log);
  else log(probe(frame));
})();
