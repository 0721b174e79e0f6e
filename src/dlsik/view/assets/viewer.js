// dlsik viewer: the 3D scene (MeshCat's three.js viewer) and the playback controls.
// Reads window.DLSIK = {robot, runs: [{name, scene} | {name, url}]}; defines window.dlsikViewer.
(function () {
  "use strict";
  const THREE = MeshCat.THREE;
  const DATA = window.DLSIK;
  const robot = DATA.robot;
  const R = robot.reach;
  const viewer = new MeshCat.Viewer(document.getElementById("dlsik-scene"));
  const state = { scene: null, k: 0, playing: false, time: 0, last: null, panels: null, ellipsoidScale: 1 };
  const $ = function (id) { return document.getElementById(id); };

  // the camera looks at the robot from the front right, above (three.js y-up: robot (x, y, z) is (x, z, -y))
  const VIEW_DIRECTION = new THREE.Vector3(1.2, 0.7, -0.8).normalize();
  viewer.set_property(["Cameras", "default", "rotated", "<object>"], "position", [1.2 * R, 0.7 * R, -0.8 * R]);

  // frame the robot (not a reach map or the targets): the sphere around its joint origins over
  // the run, seen whole; returns the centre and radius (robot frame)
  function frameRobot(sc) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    sc.frames.forEach(function (fk) {
      fk.forEach(function (f) {
        for (let j = 0; j < 3; j++) { lo[j] = Math.min(lo[j], f[12 + j]); hi[j] = Math.max(hi[j], f[12 + j]); }
      });
    });
    const c = [0, 1, 2].map(function (j) { return 0.5 * (lo[j] + hi[j]); });
    let r = 0;
    sc.frames.forEach(function (fk) {
      fk.forEach(function (f) { r = Math.max(r, Math.hypot(f[12] - c[0], f[13] - c[1], f[14] - c[2])); });
    });
    r = Math.max(r + 0.05 * R, 0.1 * R);  // the joint balls and links around the origins
    const cam = viewer.camera, half = Math.PI / 360 * cam.fov;
    const narrow = Math.min(half, Math.atan(Math.tan(half) * (cam.aspect || 1)));
    const target = new THREE.Vector3(c[0], c[2], -c[1]);
    cam.position.copy(target).addScaledVector(VIEW_DIRECTION, 1.35 * r / Math.sin(narrow));  // a margin: the pane clips the canvas a little
    if (viewer.controls) { viewer.controls.target.copy(target); viewer.controls.update(); }
    viewer.set_dirty();
    return { centre: c, radius: r };
  }

  function lambert(rgb, opacity) {
    const m = new THREE.MeshLambertMaterial({ color: new THREE.Color(rgb[0], rgb[1], rgb[2]) });
    if (opacity !== undefined) { m.transparent = true; m.opacity = opacity; m.depthWrite = false; }
    return m;
  }

  // simple link geometry: a cylinder between consecutive frame origins, a sphere at each joint
  const armMaterial = lambert([0.27, 0.51, 0.71]);
  const jointMaterial = lambert([0.2, 0.2, 0.2]);
  const arm = new THREE.Group();
  const links = [], joints = [];
  // frame f (1 ..) hangs from frame parents[f - 1]: f - 1 along a chain, a branch point in a tree
  const parents = robot.parents || Array.from({ length: robot.dof + 1 }, function (_, i) { return i; });
  const tipFrames = robot.tip_frames || [robot.dof + 1];
  const nFrames = parents.length + 1;
  for (let i = 0; i < nFrames - 1; i++) {
    const link = new THREE.Mesh(new THREE.CylinderGeometry(0.035 * R, 0.035 * R, 1, 24), armMaterial);
    links.push(link);
    arm.add(link);
    const joint = new THREE.Mesh(new THREE.SphereGeometry(0.05 * R, 20, 12), jointMaterial);
    joints.push(joint);
    arm.add(joint);
  }
  const tipAxes = tipFrames.map(function () { const a = new THREE.AxesHelper(0.15 * R); arm.add(a); return a; });

  // the robot's own meshes (URDF visuals), each hung on its frame
  const visualPaths = [];
  function decode64(text) {
    const raw = atob(text), out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out;
  }
  function addVisual(v, i) {
    const path = ["dlsik", "robot", "visual_" + i];
    const m = new THREE.Matrix4().fromArray(v.offset);
    let geometry;
    if (v.shape === "mesh") {
      geometry = { uuid: "g" + i, type: "_meshfile_geometry", format: v.format,
                   data: v.format === "stl" ? decode64(v.data) : v.data };
      m.multiply(new THREE.Matrix4().makeScale(v.scale[0], v.scale[1], v.scale[2]));
    } else if (v.shape === "box") {
      geometry = { uuid: "g" + i, type: "BoxGeometry", width: v.size[0], height: v.size[1], depth: v.size[2] };
    } else if (v.shape === "sphere") {
      geometry = { uuid: "g" + i, type: "SphereGeometry", radius: v.radius, widthSegments: 20, heightSegments: 12 };
    } else {  // URDF cylinders lie along z, three.js ones along y
      geometry = { uuid: "g" + i, type: "CylinderGeometry", radiusTop: v.radius, radiusBottom: v.radius,
                   height: v.length, radialSegments: 24 };
      m.multiply(new THREE.Matrix4().makeRotationX(Math.PI / 2));
    }
    viewer.set_object_from_json(path, {
      metadata: { version: 4.5, type: "Object" }, geometries: [geometry],
      materials: [{ uuid: "m" + i, type: "MeshLambertMaterial", color: 0xb0b0b0 }],
      object: { uuid: "o" + i, type: "Mesh", geometry: "g" + i, material: "m" + i, matrix: m.toArray() },
    });
    visualPaths.push({ path: path, frame: v.frame });
  }
  robot.visuals.forEach(addVisual);
  const useMeshes = robot.visuals.length > 0 && robot.missing.length === 0;
  links.concat(joints).forEach(function (o) { o.visible = !useMeshes; });
  viewer.set_object(["dlsik", "arm"], arm);

  // the tip ellipsoid, shown on demand
  const ellipsoid = new THREE.Mesh(new THREE.SphereGeometry(1, 32, 16), lambert([0.58, 0.4, 0.74], 0.35));
  ellipsoid.matrixAutoUpdate = false;
  viewer.set_object(["dlsik", "ellipsoid"], ellipsoid);

  function line(points, color, dashed) {
    const pts = points.filter(function (p) { return p !== null && p[0] !== null; })
      .map(function (p) { return new THREE.Vector3(p[0], p[1], p[2]); });
    const g = new THREE.BufferGeometry().setFromPoints(pts);
    const l = new THREE.Line(g, dashed ? new THREE.LineDashedMaterial({ color: color, dashSize: 0.02 * R, gapSize: 0.015 * R })
                                       : new THREE.LineBasicMaterial({ color: color }));
    if (dashed) l.computeLineDistances();
    return l;
  }

  function targetFrames(targets) {
    const group = new THREE.Group();
    targets.forEach(function (tg) {
      const color = tg.success === null ? [0.5, 0.5, 0.5] : tg.success ? [0.1, 0.7, 0.2] : [0.85, 0.1, 0.1];
      const ball = new THREE.Mesh(new THREE.SphereGeometry(0.025 * R, 12, 8), lambert(color));
      const axes = new THREE.AxesHelper(0.08 * R);
      const m = new THREE.Matrix4().fromArray(tg.pose);
      [ball, axes].forEach(function (o) { o.applyMatrix4(m); group.add(o); });
    });
    return group;
  }

  function frameAt(k, i) { return state.scene.frames[k][i]; }

  function placeLink(mesh, a, b) {
    const pa = new THREE.Vector3(a[12], a[13], a[14]), pb = new THREE.Vector3(b[12], b[13], b[14]);
    const d = new THREE.Vector3().subVectors(pb, pa), len = d.length();
    mesh.visible = !useMeshes && len > 1e-6;
    if (len <= 1e-6) return;
    mesh.position.copy(pa).addScaledVector(d, 0.5);
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.divideScalar(len));
    mesh.scale.set(1, len, 1);
  }

  function show(k) {
    const sc = state.scene;
    k = Math.max(0, Math.min(sc.frames.length - 1, k | 0));
    state.k = k;
    for (let i = 0; i < nFrames - 1; i++) {
      placeLink(links[i], frameAt(k, parents[i]), frameAt(k, i + 1));
      const f = frameAt(k, i + 1);
      joints[i].position.set(f[12], f[13], f[14]);
    }
    tipAxes.forEach(function (axes, t) {
      axes.matrix.fromArray(frameAt(k, tipFrames[t]));
      axes.matrix.decompose(axes.position, axes.quaternion, axes.scale);
    });
    visualPaths.forEach(function (v) { viewer.set_transform(v.path, frameAt(k, v.frame)); });
    const s = sc.signals, sigma = s.sigma_min[k];
    const rgb = DlsikPanels.bandColor(sigma, sc.eps_band);
    armMaterial.color.setRGB(rgb[0], rgb[1], rgb[2]);
    if (useMeshes) viewer.set_property(["dlsik", "robot"], "color", [rgb[0], rgb[1], rgb[2], 1.0]);
    const e = sc.ellipsoid[k], tip = frameAt(k, tipFrames[0]), c = state.ellipsoidScale;
    ellipsoid.matrix.set(c * e[0], c * e[3], c * e[6], tip[12], c * e[1], c * e[4], c * e[7], tip[13],
                         c * e[2], c * e[5], c * e[8], tip[14], 0, 0, 0, 1);
    ellipsoid.visible = $("dlsik-ellipsoid").checked;
    DlsikPanels.gauge($("dlsik-gauge"), sigma, sc.eps_band, s.lam2 ? s.lam2[k] : undefined);
    if (state.panels) state.panels.draw(k);
    $("dlsik-time").value = String(k);
    $("dlsik-clock").textContent = sc.kind === "recording" ? "t = " + s.t[k].toFixed(3) + " s"
                                                         : "solution " + (k + 1) + " / " + sc.frames.length;
    showCollision(k);
    viewer.set_dirty();
  }

  // collision: the robot's shapes (moved with their frames), the obstacles, and per sample the
  // closest-point segments of the pairs (red: the pair's constraint was held; green: the closest pair)
  const shapeMaterial = lambert([0.95, 0.6, 0.1], 0.3);
  const obstacleMaterial = lambert([0.6, 0.15, 0.15], 0.45);
  function canonical(s, material) {
    const group = new THREE.Group();
    if (s.shape === "sphere") {
      group.add(new THREE.Mesh(new THREE.SphereGeometry(s.radius, 20, 12), material));
    } else if (s.shape === "capsule") {
      const body = new THREE.Mesh(new THREE.CylinderGeometry(s.radius, s.radius, s.length, 20, 1, true), material);
      group.add(body);
      [-0.5, 0.5].forEach(function (end) {
        const cap = new THREE.Mesh(new THREE.SphereGeometry(s.radius, 20, 12), material);
        cap.position.set(0, end * s.length, 0);
        group.add(cap);
      });
    } else if (s.shape === "box") {
      group.add(new THREE.Mesh(new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]), material));
    } else {  // a plane: a square of the half-space's face, 3 reaches wide
      group.add(new THREE.Mesh(new THREE.PlaneGeometry(3 * R, 3 * R), material));
      const edge = new THREE.Mesh(new THREE.PlaneGeometry(3 * R, 3 * R), material);
      edge.rotation.x = Math.PI;  // seen from below too
      group.add(edge);
    }
    return group;
  }
  const collision = { shapes: [], obstacles: [], run: [], segments: null, drawn: 0, held: 0 };
  const shapeGroup = new THREE.Group();
  (robot.collision || []).forEach(function (s) {
    const o = canonical(s, shapeMaterial);
    o.matrixAutoUpdate = false;
    o.userData = { frame: s.frame, offset: new THREE.Matrix4().fromArray(s.offset), link: s.link };
    collision.shapes.push(o);
    shapeGroup.add(o);
  });
  viewer.set_object(["dlsik", "collision", "shapes"], shapeGroup);
  const obstacleGroup = new THREE.Group();
  (robot.obstacles || []).forEach(function (s) {
    const o = canonical(s, obstacleMaterial);
    o.matrixAutoUpdate = false;
    o.matrix.fromArray(s.offset);
    o.userData = { name: s.name };
    collision.obstacles.push(o);
    obstacleGroup.add(o);
  });
  viewer.set_object(["dlsik", "collision", "obstacles"], obstacleGroup);
  // a recording's own obstacles, as they stood at each sample (they may move): rebuilt when a
  // shape's kind or size changes, moved otherwise; they replace the page's obstacles for that run
  let runObstacleGroup = new THREE.Group();
  viewer.set_object(["dlsik", "collision", "run_obstacles"], runObstacleGroup);
  function sizes(s) { return JSON.stringify([s.shape, s.radius, s.length, s.size]); }
  function placeRunObstacles(c, k) {
    const all = c && c.obstacles ? c.obstacles : null;
    const drawn = all ? (all.length === 1 ? all[0] : all[k]) : [];
    drawn.forEach(function (s, i) {
      let o = collision.run[i];
      if (!o || o.userData.sizes !== sizes(s)) {
        if (o) runObstacleGroup.remove(o);
        o = canonical(s, obstacleMaterial);
        o.matrixAutoUpdate = false;
        o.userData = { name: s.name, sizes: sizes(s) };
        collision.run[i] = o;
        runObstacleGroup.add(o);
      }
      o.matrix.fromArray(s.offset);
      o.matrixWorldNeedsUpdate = true;
    });
    while (collision.run.length > drawn.length) runObstacleGroup.remove(collision.run.pop());
    if (drawn.length) $("dlsik-collision-label").hidden = false;
  }
  const MAX_SEGMENTS = 64;
  const segGeometry = new THREE.BufferGeometry();
  segGeometry.setAttribute("position", new THREE.Float32BufferAttribute(new Float32Array(6 * MAX_SEGMENTS), 3));
  segGeometry.setAttribute("color", new THREE.Float32BufferAttribute(new Float32Array(6 * MAX_SEGMENTS), 3));
  segGeometry.setDrawRange(0, 0);
  collision.segments = new THREE.LineSegments(segGeometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  collision.segments.frustumCulled = false;
  viewer.set_object(["dlsik", "collision", "segments"], collision.segments);
  if (collision.shapes.length || collision.obstacles.length) $("dlsik-collision-label").hidden = false;
  const HELD = [0.9, 0.05, 0.05], CLOSEST = [0.1, 0.65, 0.2];

  function showCollision(k) {
    const sc = state.scene, on = $("dlsik-collision").checked;
    const m = new THREE.Matrix4();
    collision.shapes.forEach(function (o) {
      m.fromArray(frameAt(k, o.userData.frame));
      o.matrix.multiplyMatrices(m, o.userData.offset);
      o.matrixWorldNeedsUpdate = true;
      o.visible = on;
    });
    const c = sc.collision, rows = c ? c.segments[k] : [];
    placeRunObstacles(c, k);
    const own = collision.run.length > 0;
    collision.obstacles.forEach(function (o) { o.visible = on && !own; });
    collision.run.forEach(function (o) { o.visible = on; });
    const pos = segGeometry.attributes.position, col = segGeometry.attributes.color;
    const count = Math.min(rows.length, MAX_SEGMENTS);
    let held = 0;
    for (let i = 0; i < count; i++) {
      const r = rows[i], rgb = r[6] ? HELD : CLOSEST;
      if (r[6]) held++;
      pos.setXYZ(2 * i, r[0], r[1], r[2]);
      pos.setXYZ(2 * i + 1, r[3], r[4], r[5]);
      col.setXYZ(2 * i, rgb[0], rgb[1], rgb[2]);
      col.setXYZ(2 * i + 1, rgb[0], rgb[1], rgb[2]);
    }
    pos.needsUpdate = true;
    col.needsUpdate = true;
    segGeometry.setDrawRange(0, 2 * count);
    collision.segments.visible = on;
    collision.drawn = count;
    collision.held = held;
    let note = "";
    if (c) {
      const d = c.min_distance ? c.min_distance[k] : c.closest[k];
      if (d !== null && d !== undefined) note = "min distance " + (1000 * d).toFixed(1) + " mm";
      if (held) note += "; " + held + " pair" + (held > 1 ? "s" : "") + " held";
      if (c.missing.length) note += "; obstacles not given: " + c.missing.join(", ");
    }
    $("dlsik-collision-note").textContent = note;
  }

  function useScene(sc) {
    state.scene = sc;
    const paths = new THREE.Group();
    (sc.signals.tips || [sc.signals.tip]).forEach(function (p) { paths.add(line(p, 0x1f77b4, false)); });
    if (sc.signals.target) paths.add(line(sc.signals.target, 0xff7f0e, true));
    state.targets = targetFrames(sc.targets);
    paths.add(state.targets);
    viewer.set_object(["dlsik", "paths"], paths);
    let big = 1e-9;
    sc.ellipsoid.forEach(function (e) {
      for (let j = 0; j < 3; j++) big = Math.max(big, Math.hypot(e[3 * j], e[3 * j + 1], e[3 * j + 2]));
    });
    state.ellipsoidScale = 0.3 * R / big;  // the largest axis of the run drawn 0.3 reach long
    state.panels = DlsikPanels.build($("dlsik-panels"), sc, robot.joint_names, function (k) {
      state.time = sc.signals.t[k];
      show(k);
    });
    $("dlsik-time").max = String(sc.frames.length - 1);
    state.time = sc.signals.t[0];
    if (!state.framed) state.framed = frameRobot(sc);  // the first run only: a chosen view is kept
    show(0);
  }

  function loadRun(i) {
    const run = DATA.runs[i];
    if (run.scene) return Promise.resolve(run.scene);
    return fetch(run.url).then(function (r) {
      if (!r.ok) throw new Error("cannot load run " + run.name + ": HTTP " + r.status);
      return r.json();
    }).then(function (sc) { run.scene = sc; return sc; });
  }

  function selectRun(i) {
    return loadRun(i).then(useScene).catch(function (err) { console.error(String(err)); });
  }

  // playback: run time advances at the chosen speed; the sample shown is the last at or before it
  function tick(now) {
    const sc = state.scene;
    if (state.playing && sc && state.last !== null) {
      const t = sc.signals.t, speed = parseFloat($("dlsik-speed").value);
      const step = sc.kind === "recording" ? (now - state.last) / 1000 * speed : (now - state.last) / 1000 * speed * 2;
      state.time += step;
      if (state.time > t[t.length - 1]) state.time = t[0];
      let k = state.k;
      if (t[k] > state.time) k = 0;
      while (k + 1 < t.length && t[k + 1] <= state.time) k++;
      if (k !== state.k) show(k);
    }
    state.last = now;
    requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    state.playing = on;
    $("dlsik-play").textContent = on ? "pause" : "play";
  }

  const select = $("dlsik-run");
  DATA.runs.forEach(function (run, i) {
    const o = document.createElement("option");
    o.value = String(i);
    o.textContent = run.name;
    select.appendChild(o);
  });
  select.addEventListener("change", function () { setPlaying(false); selectRun(parseInt(select.value, 10)); });
  $("dlsik-play").addEventListener("click", function () { setPlaying(!state.playing); });
  $("dlsik-time").addEventListener("input", function () {
    const k = parseInt($("dlsik-time").value, 10);
    state.time = state.scene.signals.t[k];
    show(k);
  });
  $("dlsik-ellipsoid").addEventListener("change", function () { show(state.k); });
  $("dlsik-collision").addEventListener("change", function () { show(state.k); });
  let note = "";
  if (robot.missing.indexOf("*") >= 0) note = "; the URDF's chain has other joints, simple links drawn";
  else if (robot.missing.length > 0) note = "; meshes missing for " + robot.missing.join(", ") + ", simple links drawn";
  const tree = tipFrames.length > 1 ? ", tips " + robot.tips.join(", ") : "";
  $("dlsik-title").textContent = "dlsik: " + robot.name + " (" + robot.dof + " joints" + tree + ")" + note;

  // the reach map: its reached voxels as points at their centres, coloured as computed in Python
  const map = DATA.reach ? { points: null, colours: {} } : null;
  if (map) {
    const rm = DATA.reach;
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(rm.positions, 3));
    map.colours.reachability = new THREE.Float32BufferAttribute(rm.colour_reach, 3);
    map.colours.sigma_min = new THREE.Float32BufferAttribute(rm.colour_sigma, 3);
    g.setAttribute("color", map.colours.reachability);
    // translucent, so that the arm inside the cloud stays in sight
    map.points = new THREE.Points(g, new THREE.PointsMaterial({ size: 0.6 * rm.size, vertexColors: true,
                                                                sizeAttenuation: true, transparent: true,
                                                                opacity: 0.35, depthWrite: false }));
    viewer.set_object(["dlsik", "reach"], map.points);
    $("dlsik-map-label").hidden = false;
    $("dlsik-map-note").textContent = rm.shown + " of " + rm.reached + " reached voxels" +
      (rm.shown < rm.reached ? " (cap " + rm.cap + ")" : "") + (rm.complete ? "" : ", partial map") +
      "; sigma_min 0 to " + rm.sigma_max.toPrecision(3) + ", grey: no sigma_min";
  }
  function colourMap(by) {
    if (!map) return;
    map.points.visible = by !== "off";
    if (by !== "off") map.points.geometry.setAttribute("color", map.colours[by]);
    viewer.set_dirty();
  }
  if (map) $("dlsik-map").addEventListener("change", function () { colourMap($("dlsik-map").value); });

  window.dlsikViewer = {
    colourMap: colourMap, collision: collision,
    viewer: viewer, state: state, show: show, arm: arm, links: links, parents: parents, tipFrames: tipFrames, selectRun: selectRun, setPlaying: setPlaying,
    ready: selectRun(0).then(function () { requestAnimationFrame(tick); return true; }),
  };
})();
