// The Anteumbler 3-D view: draws the page's JSON (element view-data, reports::view::ViewData)
// with three.js and writes what it drew into the view-status element for the browser tests.
// World frame as in the bench: metres, z up.
(function () {
  'use strict';
  var status = { ok: false, errors: window.__viewErrors, drawn_triangles: 0, toggles: [] };
  function writeStatus() {
    status.resources_fetched = performance.getEntriesByType('resource').length;
    document.getElementById('view-status').textContent = JSON.stringify(status);
  }
  try {
    main();
  } catch (e) {
    window.__viewErrors.push('view: ' + (e && e.stack ? e.stack : String(e)));
    writeStatus();
  }

  function main() {
    var T = THREE;
    var data = JSON.parse(document.getElementById('view-data').textContent);
    var lo = new T.Vector3().fromArray(data.bounds_m[0]);
    var hi = new T.Vector3().fromArray(data.bounds_m[1]);
    var centre = lo.clone().add(hi).multiplyScalar(0.5);
    var size = hi.clone().sub(lo);
    var span = Math.max(size.x, size.y, size.z, 1);

    var renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setSize(window.innerWidth, window.innerHeight);
    document.body.insertBefore(renderer.domElement, document.body.firstChild);
    var scene = new T.Scene();
    scene.background = new T.Color('#1d2026');
    var camera = new T.PerspectiveCamera(45, window.innerWidth / window.innerHeight, span / 500, span * 20);
    camera.up.set(0, 0, 1);
    // Far enough that the bounding sphere fits the view, from the south-west and above.
    var fit = 0.5 * size.length() / Math.sin((camera.fov / 2) * Math.PI / 180);
    var dir = new T.Vector3(-0.35, -0.75, 0.75).normalize();
    camera.position.copy(centre).addScaledVector(dir, 0.85 * fit);
    var controls = new T.OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.update();
    scene.add(new T.AmbientLight(0xffffff, 1.2));
    var sun = new T.DirectionalLight(0xffffff, 1.6);
    sun.position.set(centre.x + span, centre.y - 0.5 * span, centre.z + 2 * span);
    scene.add(sun);

    var pending = false;
    function render() {
      pending = false;
      renderer.render(scene, camera);
      status.drawn_triangles = renderer.info.render.triangles;
    }
    function requestRender() {
      if (!pending) { pending = true; requestAnimationFrame(render); }
    }
    controls.addEventListener('change', requestRender);
    // The scene is centred in the part of the window the panel leaves free.
    function fitWindow() {
      var w = window.innerWidth, h = window.innerHeight;
      var panel = document.getElementById('view-panel').getBoundingClientRect();
      var shift = w > 2 * panel.width ? panel.right / 2 : 0;
      camera.aspect = w / h;
      camera.setViewOffset(w, h, -shift, 0, w, h);
      camera.updateProjectionMatrix();
      renderer.setSize(w, h);
    }
    window.addEventListener('resize', function () { fitWindow(); requestRender(); });

    // Numbers the JSON could not hold (a path of zero gain: -inf dB) arrive as null.
    function fmt(x, digits) { return typeof x === 'number' ? x.toFixed(digits) : '-inf'; }
    var controlsDiv = document.getElementById('view-controls');
    // The title folds the panel away, for more room on a small screen.
    var titleEl = document.querySelector('#view-panel h1');
    titleEl.title = 'click to fold or unfold the panel';
    titleEl.style.cursor = 'pointer';
    titleEl.addEventListener('click', function () { controlsDiv.hidden = !controlsDiv.hidden; });
    function el(tag, attrs, text) {
      var e = document.createElement(tag);
      for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
      if (text !== undefined) e.textContent = text;
      return e;
    }
    function heading(text) { controlsDiv.appendChild(el('h2', {}, text)); }
    function note(text) { controlsDiv.appendChild(el('div', { 'class': 'note' }, text)); }
    // A checkbox that shows or hides `object`; returns the input.
    function toggle(label, color, count, object, id) {
      var row = el('label');
      var box = el('input', { type: 'checkbox', id: id });
      box.checked = object.visible;
      box.addEventListener('change', function () { object.visible = box.checked; requestRender(); });
      row.appendChild(box);
      if (color) { var sw = el('span', { 'class': 'swatch' }); sw.style.background = color; row.appendChild(sw); }
      row.appendChild(el('span', {}, label));
      if (count !== null) row.appendChild(el('span', { 'class': 'count' }, count));
      controlsDiv.appendChild(row);
      return box;
    }
    function colorbar(lo, hi, unit) {
      var bar = el('div', { 'class': 'colorbar' });
      bar.style.background = 'linear-gradient(to right, ' + data.colormap.join(', ') + ')';
      controlsDiv.appendChild(bar);
      var labels = el('div', { 'class': 'colorbar-labels' });
      labels.appendChild(el('span', {}, fmt(lo, 1) + ' ' + unit));
      labels.appendChild(el('span', {}, fmt(hi, 1) + ' ' + unit));
      controlsDiv.appendChild(labels);
    }
    // `dashed`: the dash length, m (none: a solid line).
    function line(points, color, dashed) {
      var g = new T.BufferGeometry().setFromPoints(points.map(function (p) { return new T.Vector3().fromArray(p); }));
      var m = dashed
        ? new T.LineDashedMaterial({ color: color, dashSize: dashed, gapSize: 0.7 * dashed })
        : new T.LineBasicMaterial({ color: color });
      var l = new T.Line(g, m);
      if (dashed) l.computeLineDistances();
      return l;
    }
    function sphere(p, r, color) {
      var s = new T.Mesh(new T.SphereGeometry(r, 16, 12), new T.MeshLambertMaterial({ color: color }));
      s.position.fromArray(p);
      return s;
    }
    // A text label that always faces the camera.
    function label(text, p, color) {
      var c = document.createElement('canvas');
      var ctx = c.getContext('2d');
      ctx.font = 'bold 40px sans-serif';
      c.width = Math.ceil(ctx.measureText(text).width) + 16;
      c.height = 52;
      ctx.font = 'bold 40px sans-serif';
      ctx.fillStyle = 'rgba(0,0,0,0.55)';
      ctx.fillRect(0, 0, c.width, c.height);
      ctx.fillStyle = color || '#ffffff';
      ctx.fillText(text, 8, 40);
      var tex = new T.CanvasTexture(c);
      tex.colorSpace = T.SRGBColorSpace;
      // Constant size on screen, whether the whole hall or one AP fills the view.
      var s = new T.Sprite(new T.SpriteMaterial({ map: tex, depthTest: false, sizeAttenuation: false }));
      var h = 0.03;
      s.scale.set(h * c.width / c.height, h, 1);
      s.position.fromArray(p);
      s.renderOrder = 10;
      return s;
    }

    // --- Scene meshes by material ---------------------------------------------------------
    heading('Materials');
    status.materials = [];
    var groupBoxes = [];
    data.groups.forEach(function (g, i) {
      var geom = new T.BufferGeometry();
      geom.setAttribute('position', new T.Float32BufferAttribute(g.positions_m, 3));
      geom.computeVertexNormals();
      var see = g.opacity < 1;
      var mat = new T.MeshLambertMaterial({ color: g.color, side: T.DoubleSide, transparent: see,
        opacity: g.opacity, depthWrite: !see, forceSinglePass: true, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
      // One pass per see-through face (three.js draws double-sided transparency twice
      // otherwise): each triangle is drawn once, which the browser tests count.
      var mesh = new T.Mesh(geom, mat);
      if (see) mesh.renderOrder = 1;
      var group = new T.Group();
      group.add(mesh);
      group.add(new T.LineSegments(new T.EdgesGeometry(geom, 20), new T.LineBasicMaterial({ color: 0x222222, transparent: true, opacity: 0.6 })));
      group.visible = g.visible;
      scene.add(group);
      groupBoxes.push({ label: g.label, box: toggle(g.label + (see ? ' (see-through)' : ''), g.color, g.triangles + ' tri', group, 'group-' + i), triangles: g.triangles });
      status.materials.push({ label: g.label, kind: g.kind, triangles: g.triangles, visible: g.visible });
    });
    note('Toggle a material to look behind it; the ceiling starts hidden.');

    // --- APs, antennas, robot positions, obstacles, walkers -------------------------------
    var apGroup = new T.Group(), robotGroup = new T.Group(), obstacleGroup = new T.Group(), walkerGroup = new T.Group();
    var nRobots = 0, nAntennas = 0, nEstimated = 0;
    var estimateNotes = [];
    data.aps.forEach(function (ap) {
      // Smaller than the antennas' spacing (a few cm), so it hides none of their pivots.
      apGroup.add(sphere(ap.position_m, 0.01, 0xe41a1c));
      apGroup.add(label(ap.id, [ap.position_m[0], ap.position_m[1], ap.position_m[2] + 1.2 * data.axis_length_m], '#ff8080'));
      ap.antennas.forEach(function (a) {
        nAntennas++;
        var end = function (axis) { return [0, 1, 2].map(function (k) { return a.pivot_m[k] + data.axis_length_m * axis[k]; }); };
        apGroup.add(line([a.pivot_m, end(a.true_axis)], 0xff3030));
        if (a.estimated_axis) {
          nEstimated++;
          apGroup.add(line([a.pivot_m, end(a.estimated_axis)], 0xffb000, data.axis_length_m / 10));
          estimateNotes.push(ap.id + ' antenna ' + a.number + ': ' + fmt(a.axis_error_deg, 1) + '\u00b0 axis error');
        }
      });
      ap.robots.forEach(function (r) {
        nRobots++;
        robotGroup.add(sphere(r.position_m, span / 400, 0x4daf4a));
        var plane = new T.Mesh(new T.PlaneGeometry(data.plane_side_m, data.plane_side_m),
          new T.MeshBasicMaterial({ color: 0x4daf4a, transparent: true, opacity: 0.18, side: T.DoubleSide, depthWrite: false }));
        plane.quaternion.setFromUnitVectors(new T.Vector3(0, 0, 1), new T.Vector3().fromArray(r.plane_normal));
        plane.position.fromArray(r.position_m);
        robotGroup.add(plane);
      });
    });
    data.obstacles.forEach(function (o) {
      var bl = new T.Vector3().fromArray(o.min_m), tr = new T.Vector3().fromArray(o.max_m);
      var box = new T.LineSegments(new T.EdgesGeometry(new T.BoxGeometry(tr.x - bl.x, tr.y - bl.y, tr.z - bl.z)),
        new T.LineBasicMaterial({ color: o.role === 'obstacle' ? 0xff00ff : 0x00e5ff }));
      box.position.copy(bl.clone().add(tr).multiplyScalar(0.5));
      obstacleGroup.add(box);
      obstacleGroup.add(label(o.name + ' (' + o.role + ', ' + o.ap + ')', [box.position.x, box.position.y, tr.z + span / 60], '#ff9cff'));
    });
    data.walkers.forEach(function (w) {
      walkerGroup.add(line(w.waypoints_m.map(function (p) { return [p[0], p[1], p[2] + 0.02]; }), 0xffff33));
      var body = new T.Mesh(new T.CylinderGeometry(w.radius_m, w.radius_m, w.height_m, 20),
        new T.MeshLambertMaterial({ color: 0xffff33, transparent: true, opacity: 0.6 }));
      body.rotation.x = Math.PI / 2;
      var p = w.waypoints_m[0];
      body.position.set(p[0], p[1], p[2] + w.height_m / 2);
      walkerGroup.add(body);
      walkerGroup.add(label(w.id + ' (walks across ' + w.crosses_ap + ')', [p[0], p[1], p[2] + w.height_m + span / 60], '#ffff99'));
    });
    var home = { position: camera.position.clone(), target: controls.target.clone() };
    function focusOn(id) {
      var ap = data.aps.filter(function (a) { return a.id === id; })[0];
      if (ap) {
        // Aimed at the middle of the antennas, which stand up from the AP.
        var p = new T.Vector3().fromArray(ap.position_m).add(new T.Vector3(0, 0, 0.5 * data.axis_length_m));
        controls.target.copy(p);
        camera.position.copy(p).add(new T.Vector3(-0.6, -1.2, 0.5).multiplyScalar(2.2 * data.axis_length_m));
      } else {
        controls.target.copy(home.target);
        camera.position.copy(home.position);
      }
      controls.update();
      requestRender();
    }
    [apGroup, robotGroup, obstacleGroup, walkerGroup].forEach(function (g) { scene.add(g); });
    if (data.aps.length) {
      heading('Scenario');
      toggle('APs and antenna axes (true: red' + (nEstimated ? ', estimated: dashed orange' : '') + ')', '#ff3030', nAntennas + ' ant.', apGroup, 'layer-aps');
      toggle('robot positions and their vertical planes', '#4daf4a', String(nRobots), robotGroup, 'layer-robots');
      if (data.obstacles.length) toggle('obstacles (magenta) and reflectors (cyan)', '#ff00ff', String(data.obstacles.length), obstacleGroup, 'layer-obstacles');
      if (data.walkers.length) toggle('walkers and their paths', '#ffff33', String(data.walkers.length), walkerGroup, 'layer-walkers');
      // Focus: orbit around one AP from close by, where its antennas' tilt reads.
      var focus = el('select', { id: 'focus' });
      focus.appendChild(el('option', { value: '' }, 'view: whole scene'));
      data.aps.forEach(function (ap) { focus.appendChild(el('option', { value: ap.id }, 'view: close to ' + ap.id)); });
      focus.addEventListener('change', function () { focusOn(focus.value); });
      controlsDiv.appendChild(focus);
      var m = /focus=([^&]+)/.exec(location.hash);
      if (m) { focus.value = decodeURIComponent(m[1]); focusOn(focus.value); }
      note('Antenna axes drawn ' + data.axis_length_m + ' m long from each pivot; planes ' + data.plane_side_m + ' m wide.');
      estimateNotes.forEach(note);
    }

    // --- Paths ---------------------------------------------------------------------------
    // At first the strongest few: a few hundred weak paths hide the strong ones.
    var DEFAULT_STRONGEST = 50;
    var pathGroup = new T.Group();
    var pathLines = [];
    var info = document.getElementById('view-info');
    var tooltip = document.getElementById('view-tooltip');
    function describe(p, i) {
      var chain = p.los ? 'line of sight' : p.interactions.map(function (k, j) { return k + ' (' + p.materials[j] + ')'; }).join(', ');
      var lines = ['path ' + i + ' (rank ' + (p.rank + 1) + ' by gain)', chain,
        'delay ' + fmt(p.delay_s * 1e9, 3) + ' ns, gain ' + fmt(p.gain_db, 2) + ' dB',
        'vertices (m):'];
      p.vertices.forEach(function (v) { lines.push('  ' + v.map(function (x) { return x.toFixed(3); }).join(', ')); });
      return lines.join('\n');
    }
    if (data.link) {
      var link = data.link;
      scene.add(sphere(link.tx_m, span / 300, 0xff7f00));
      scene.add(label('tx', [link.tx_m[0], link.tx_m[1], link.tx_m[2] + span / 70], '#ffbf80'));
      scene.add(sphere(link.rx_m, span / 300, 0x377eb8));
      scene.add(label('rx', [link.rx_m[0], link.rx_m[1], link.rx_m[2] + span / 70], '#9fc8ff'));
      link.paths.forEach(function (p, i) {
        var pts = [link.tx_m].concat(p.vertices, [link.rx_m]);
        var l = line(pts, p.color);
        l.userData = { index: i, rank: p.rank };
        pathGroup.add(l);
        pathLines.push(l);
        if (p.los) {
          // The LoS marked: a white dashed twin and a label at its middle.
          var los = line(pts, 0xffffff, span / 150);
          los.userData = { losMark: true, rank: p.rank };
          scene.add(los);
          var mid = [0, 1, 2].map(function (k) { return (link.tx_m[k] + link.rx_m[k]) / 2; });
          var lab = label('LoS', [mid[0], mid[1], mid[2] + span / 80], '#ffffff');
          lab.userData = { losMark: true, rank: p.rank };
          scene.add(lab);
          pathLines.push(los, lab);
        }
      });
      scene.add(pathGroup);
      heading('Paths');
      note(link.label + ': ' + link.num_paths + ' paths at ' + (link.freq_hz / 1e9).toFixed(3) + ' GHz, total path gain ' + fmt(link.path_gain_db, 1) + ' dB');
      toggle('traced paths (colour: gain)', null, String(link.num_paths), pathGroup, 'layer-paths');
      colorbar(link.gain_range_db[0], link.gain_range_db[1], 'dB');
      var sliderLabel = el('div', { 'class': 'note' });
      var slider = el('input', { type: 'range', min: String(Math.min(1, link.num_paths)), max: String(link.num_paths), value: String(Math.min(link.num_paths, DEFAULT_STRONGEST)), id: 'strongest' });
      function applySlider() {
        var n = Number(slider.value);
        pathLines.forEach(function (l) { l.visible = l.userData.rank < n; });
        sliderLabel.textContent = 'showing the strongest ' + n + ' of ' + link.num_paths + ' (LoS dashed white; hover or click a path)';
        status.paths_visible = pathGroup.children.filter(function (l) { return l.visible; }).length;
        requestRender();
      }
      slider.addEventListener('input', applySlider);
      controlsDiv.appendChild(slider);
      controlsDiv.appendChild(sliderLabel);
      applySlider();

      var raycaster = new T.Raycaster();
      raycaster.params.Line.threshold = span / 200;
      var mouse = new T.Vector2();
      var highlighted = null;
      function pick(ev) {
        var r = renderer.domElement.getBoundingClientRect();
        mouse.set(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
        raycaster.setFromCamera(mouse, camera);
        if (!pathGroup.visible) return null;
        var hits = raycaster.intersectObjects(pathGroup.children.filter(function (l) { return l.visible; }), false);
        return hits.length ? hits[0].object : null;
      }
      function highlight(l) {
        if (highlighted === l) return;
        if (highlighted) highlighted.material.color.set(link.paths[highlighted.userData.index].color);
        highlighted = l;
        if (l) l.material.color.set(0xffffff);
        requestRender();
      }
      renderer.domElement.addEventListener('pointermove', function (ev) {
        var l = pick(ev);
        highlight(l);
        if (l) {
          tooltip.hidden = false;
          tooltip.textContent = describe(link.paths[l.userData.index], l.userData.index);
          tooltip.style.left = (ev.clientX + 14) + 'px';
          tooltip.style.top = (ev.clientY + 14) + 'px';
        } else {
          tooltip.hidden = true;
        }
      });
      renderer.domElement.addEventListener('click', function (ev) {
        var l = pick(ev);
        info.hidden = !l;
        if (l) info.textContent = describe(link.paths[l.userData.index], l.userData.index);
      });
    }
    status.path_objects = pathGroup.children.length;

    // --- Radio map -----------------------------------------------------------------------
    if (data.radio_map) {
      var rm = data.radio_map;
      var bytes = Uint8Array.from(atob(rm.rgba_base64), function (c) { return c.charCodeAt(0); });
      var tex = new T.DataTexture(bytes, rm.nx, rm.ny, T.RGBAFormat);
      tex.colorSpace = T.SRGBColorSpace;
      tex.magFilter = T.NearestFilter;
      tex.minFilter = T.NearestFilter;
      tex.needsUpdate = true;
      var w = rm.max_m[0] - rm.min_m[0], h = rm.max_m[1] - rm.min_m[1];
      // PlaneGeometry's v runs from min y up, as the texture's rows do.
      var plane = new T.Mesh(new T.PlaneGeometry(w, h),
        new T.MeshBasicMaterial({ map: tex, transparent: true, opacity: 0.85, side: T.DoubleSide, depthWrite: false }));
      plane.position.set(rm.min_m[0] + w / 2, rm.min_m[1] + h / 2, rm.height_m);
      plane.renderOrder = 2;
      scene.add(plane);
      heading('Radio map');
      toggle(rm.label, null, rm.nx + '\u00d7' + rm.ny, plane, 'layer-radiomap');
      colorbar(rm.range_dbm[0], rm.range_dbm[1], 'dBm');
      status.radio_map = { nx: rm.nx, ny: rm.ny };
    }
    // --- Route ---------------------------------------------------------------------------
    if (data.route) {
      var route = data.route, routeGroup = new T.Group();
      var lift = function (p) { return [p[0], p[1], p[2] + route.lift_m]; };
      if (route.points_m.length > 1) routeGroup.add(line(route.points_m.map(lift), 0x00c08b));
      route.stops_m.forEach(function (p) { routeGroup.add(sphere(lift(p), span / 300, 0xffffff)); });
      if (route.points_m.length) {
        var s0 = lift(route.points_m[0]);
        routeGroup.add(label('start', [s0[0], s0[1], s0[2] + span / 60], '#80ffd8'));
      }
      scene.add(routeGroup);
      heading('Route');
      toggle('robot route (' + route.length_m.toFixed(1) + ' m) and stops (white)', '#00c08b', String(route.stops_m.length), routeGroup, 'layer-route');
      status.route = { points: route.points_m.length, stops: route.stops_m.length };
    }
    note('Metres, z up. Drag to orbit, right-drag or shift-drag to pan, wheel to zoom.');

    status.aps = data.aps.length;
    status.robots = nRobots;
    status.antennas = nAntennas;
    status.estimated_axes = nEstimated;
    fitWindow();
    status.canvas = { width: renderer.domElement.width, height: renderer.domElement.height };
    var t0 = performance.now();
    render();
    status.first_frame_ms = performance.now() - t0;
    // A redraw as orbiting makes one (shaders compiled): how responsive the page is.
    t0 = performance.now();
    render();
    renderer.getContext().finish();
    status.redraw_ms = performance.now() - t0;

    // The browser tests (#selftest): each material toggle, clicked as a user would, must
    // change the drawn triangles by that material's count.
    if (location.hash === '#selftest') {
      groupBoxes.forEach(function (g) {
        var before = status.drawn_triangles;
        g.box.click();
        render();
        var after = status.drawn_triangles;
        g.box.click();
        render();
        status.toggles.push({ label: g.label, triangles: g.triangles, drawn_before: before, drawn_after: after, drawn_restored: status.drawn_triangles });
      });
    }
    if (location.hash === '#selftest' && data.link && pathLines.length) {
      // Hover and click the strongest path half-way along its first segment, as a mouse would.
      var best = pathGroup.children.filter(function (l) { return l.userData.rank === 0; })[0];
      var pos = best.geometry.attributes.position;
      var q = new T.Vector3().fromBufferAttribute(pos, 0).lerp(new T.Vector3().fromBufferAttribute(pos, 1), 0.5).project(camera);
      var r = renderer.domElement.getBoundingClientRect();
      var at = { clientX: r.left + (q.x + 1) / 2 * r.width, clientY: r.top + (1 - q.y) / 2 * r.height, bubbles: true };
      renderer.domElement.dispatchEvent(new PointerEvent('pointermove', at));
      status.hover = tooltip.hidden ? null : tooltip.textContent;
      renderer.domElement.dispatchEvent(new MouseEvent('click', at));
      status.click = info.hidden ? null : info.textContent;
      renderer.domElement.dispatchEvent(new PointerEvent('pointermove', { clientX: r.left + 1, clientY: r.bottom - 1, bubbles: true }));
      // The slider at 1: only the strongest path is drawn.
      var slider1 = document.getElementById('strongest');
      var was = slider1.value;
      slider1.value = '1';
      slider1.dispatchEvent(new Event('input'));
      status.paths_visible_at_1 = status.paths_visible;
      slider1.value = was;
      slider1.dispatchEvent(new Event('input'));
    }
    status.ok = status.errors.length === 0;
    writeStatus();
    // Errors after the first frame still reach the status.
    window.addEventListener('error', function () { status.ok = false; writeStatus(); });
  }
})();
