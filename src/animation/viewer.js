// clamp's motion viewer: draws the stage embedded in #clamp-data on a 2D canvas with an
// orthographic camera and the painter's algorithm. Drag to orbit, wheel to zoom, slider and
// play/pause to scrub. The page reports itself for tests: body[data-frames], body[data-frame],
// #status "ready" once drawn, and #frame=K in the URL shows frame K on load.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("clamp-data").textContent);
  var canvas = document.getElementById("view");
  var ctx = canvas.getContext("2d");
  var slider = document.getElementById("slider");
  var play = document.getElementById("play");
  var readout = document.getElementById("readout");
  var status = document.getElementById("status");
  var n = D.times.length;
  var nLinks = n > 0 ? D.poses[0].length / 12 : 0;
  var az = D.azimuth * Math.PI / 180;
  var el = D.elevation * Math.PI / 180;
  var zoom = 1;
  var frame = 0;
  var playing = false;
  var clock = null;
  var lo = D.bounds[0], hi = D.bounds[1];
  var centre = [0, 1, 2].map(function (i) { return 0.5 * (lo[i] + hi[i]); });
  var radius = Math.max(1e-3, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));

  document.body.dataset.frames = String(n);
  slider.max = String(Math.max(0, n - 1));

  function rgb(c, f) {
    f = f === undefined ? 1 : f;
    return "rgb(" + c.map(function (v) { return Math.round(Math.min(255, v * f)); }).join(",") + ")";
  }
  function lighten(c, s) {
    return "rgb(" + c.map(function (v) { return Math.round(v + s * (255 - v)); }).join(",") + ")";
  }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }

  function camera() {
    var eye = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
    var right = [-Math.sin(az), Math.cos(az), 0];
    var up = cross(eye, right);
    var w = canvas.width, h = canvas.height;
    var s = zoom * 0.92 * Math.min(w, h) / (2 * radius);
    var light = [0, 1, 2].map(function (i) { return 0.8 * eye[i] + 0.5 * up[i] - 0.3 * right[i]; });
    var ln = Math.hypot(light[0], light[1], light[2]);
    light = light.map(function (v) { return v / ln; });
    var c = [dot(centre, right), dot(centre, up)];
    return {
      eye: eye, light: light, s: s,
      project: function (p) {
        return [w / 2 + s * (dot(p, right) - c[0]), h / 2 - s * (dot(p, up) - c[1]), dot(p, eye)];
      }
    };
  }

  function pose(k, link) {
    var P = D.poses[k], o = 12 * link;
    return function (p) {
      return [
        P[o] * p[0] + P[o + 1] * p[1] + P[o + 2] * p[2] + P[o + 9],
        P[o + 3] * p[0] + P[o + 4] * p[1] + P[o + 5] * p[2] + P[o + 10],
        P[o + 6] * p[0] + P[o + 7] * p[1] + P[o + 8] * p[2] + P[o + 11]
      ];
    };
  }
  function identity(p) { return p; }

  function draw() {
    var cam = camera();
    var items = [];
    var poses = [];
    for (var l = 0; l < nLinks; l++) poses.push(pose(frame, l));
    D.parts.forEach(function (part) {
      var T = part.link === null ? identity : poses[part.link];
      var colour = part.role === "link" ? D.colours.link : D.colours.obstacle;
      var layer = D.planar && part.role === "link" ? 1 : 0;
      // Obstacles of a 3D stage are translucent, so that the robot shows through them.
      var alpha = !D.planar && part.role === "obstacle" ? D.obstacleOpacity : 1;
      if (part.sphere) {
        var q = cam.project(T(part.sphere.slice(0, 3)));
        items.push({ d: q[2], layer: layer, ball: [q[0], q[1], Math.max(1, part.sphere[3] * cam.s)], colour: colour, alpha: alpha });
        return;
      }
      var v = [];
      for (var i = 0; i < part.v.length; i += 3) v.push(T([part.v[i], part.v[i + 1], part.v[i + 2]]));
      part.f.forEach(function (f) {
        if (f.length < 3) return;
        var a = v[f[0]], b = v[f[1]], c = v[f[2]];
        var nrm = cross([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [c[0] - a[0], c[1] - a[1], c[2] - a[2]]);
        var len = Math.hypot(nrm[0], nrm[1], nrm[2]);
        if (len === 0) return;
        nrm = nrm.map(function (x) { return x / len; });
        if (part.closed && dot(nrm, cam.eye) < 0) return;
        var lit = dot(nrm, cam.light);
        lit = part.closed ? Math.max(0, lit) : Math.abs(lit);
        var pts = f.map(function (i) { return cam.project(v[i]); });
        var d = pts.reduce(function (acc, p) { return acc + p[2]; }, 0) / pts.length;
        items.push({ d: d, layer: layer, poly: pts, fill: rgb(colour, 0.5 + 0.5 * (0.3 + 0.7 * lit)), alpha: alpha });
      });
    });
    if (D.skeleton) {
      // The base, every link frame's origin, the end effector.
      var chain = [D.base];
      var P = D.poses[frame];
      for (var l = 0; l < nLinks; l++) chain.push([P[12 * l + 9], P[12 * l + 10], P[12 * l + 11]]);
      chain.push(D.path.slice(3 * frame, 3 * frame + 3));
      chain = chain.map(cam.project);
      for (var s = 0; s + 1 < chain.length; s++) {
        // Under every solid: it shows thin links and hides in thick ones.
        items.push({ d: -1e300, layer: D.planar ? 1 : 0, seg: [chain[s], chain[s + 1]] });
      }
    }
    items.sort(function (a, b) { return a.layer - b.layer || a.d - b.d; });

    ctx.fillStyle = rgb(D.colours.background);
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    items.forEach(function (it) {
      ctx.globalAlpha = it.alpha === undefined ? 1 : it.alpha;
      if (it.seg) {
        ctx.beginPath();
        ctx.moveTo(it.seg[0][0], it.seg[0][1]);
        ctx.lineTo(it.seg[1][0], it.seg[1][1]);
        ctx.strokeStyle = rgb(D.colours.link, 0.64);
        ctx.lineWidth = 3;
        ctx.lineCap = "round";
        ctx.stroke();
      } else if (it.poly) {
        ctx.beginPath();
        ctx.moveTo(it.poly[0][0], it.poly[0][1]);
        for (var i = 1; i < it.poly.length; i++) ctx.lineTo(it.poly[i][0], it.poly[i][1]);
        ctx.closePath();
        ctx.fillStyle = it.fill;
        ctx.strokeStyle = it.fill;
        ctx.lineWidth = 0.7;
        ctx.fill();
        ctx.stroke();
      } else {
        var x = it.ball[0], y = it.ball[1], r = it.ball[2];
        var g = ctx.createRadialGradient(x - 0.3 * r, y - 0.3 * r, 0.05 * r, x, y, r);
        g.addColorStop(0, lighten(it.colour, 0.45));
        g.addColorStop(0.45, rgb(it.colour));
        g.addColorStop(1, rgb(it.colour, 0.55));
        ctx.fillStyle = g;
        ctx.beginPath();
        ctx.arc(x, y, r, 0, 2 * Math.PI);
        ctx.fill();
      }
    });

    ctx.globalAlpha = 1;

    // The end effector's path: all of it thin and grey, the part travelled thick and green.
    var path = [];
    for (var i = 0; i < D.path.length; i += 3) path.push(cam.project([D.path[i], D.path[i + 1], D.path[i + 2]]));
    function line(from, to, colour, width) {
      if (to - from < 1) return;
      ctx.beginPath();
      ctx.moveTo(path[from][0], path[from][1]);
      for (var k = from + 1; k <= to; k++) ctx.lineTo(path[k][0], path[k][1]);
      ctx.strokeStyle = rgb(colour);
      ctx.lineWidth = width;
      ctx.lineJoin = "round";
      ctx.stroke();
    }
    line(0, path.length - 1, D.colours.ahead, 1.5);
    line(0, frame, D.colours.path, 3);
    if (path.length) {
      ctx.beginPath();
      ctx.arc(path[frame][0], path[frame][1], 5, 0, 2 * Math.PI);
      ctx.fillStyle = rgb(D.colours.path);
      ctx.strokeStyle = rgb(D.colours.base);
      ctx.lineWidth = 2;
      ctx.fill();
      ctx.stroke();
    }
    var b = cam.project(D.base);
    ctx.fillStyle = rgb(D.colours.base);
    ctx.fillRect(b[0] - 6, b[1] - 6, 12, 12);

    slider.value = String(frame);
    readout.textContent = "t = " + D.times[frame].toFixed(2) + " s \u00b7 frame " + (frame + 1) + " / " + n;
    document.body.dataset.frame = String(frame);
  }

  function show(k) {
    frame = Math.max(0, Math.min(n - 1, k | 0));
    draw();
  }

  function resize() {
    var bar = document.getElementById("bar");
    canvas.width = Math.max(100, window.innerWidth);
    canvas.height = Math.max(100, window.innerHeight - bar.offsetHeight);
    draw();
  }

  function tick(now) {
    if (!playing) return;
    if (clock === null) clock = { wall: now, t: D.times[frame] };
    var t = clock.t + (now - clock.wall) / 1000;
    var k = frame;
    while (k + 1 < n && D.times[k + 1] <= t) k++;
    if (k !== frame) show(k);
    if (k >= n - 1) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on && n > 1;
    clock = null;
    play.textContent = playing ? "pause" : "play";
    if (playing) {
      if (frame >= n - 1) show(0);
      requestAnimationFrame(tick);
    }
  }

  play.addEventListener("click", function () { setPlaying(!playing); });
  slider.addEventListener("input", function () { setPlaying(false); show(Number(slider.value)); });
  var drag = null;
  canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    az -= 0.01 * (e.clientX - drag[0]);
    el = Math.max(-1.55, Math.min(1.5708, el + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    zoom = Math.max(0.1, Math.min(50, zoom * Math.exp(-0.0015 * e.deltaY)));
    draw();
  }, { passive: false });
  window.addEventListener("keydown", function (e) {
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === "ArrowRight") show(frame + 1);
    else if (e.key === "ArrowLeft") show(frame - 1);
  });
  window.addEventListener("resize", resize);
  window.addEventListener("hashchange", function () { fromHash(); draw(); });

  function fromHash() {
    var m = /frame=(\d+)/.exec(window.location.hash);
    if (m) frame = Math.max(0, Math.min(n - 1, parseInt(m[1], 10)));
  }

  fromHash();
  resize();
  status.textContent = "ready";
  document.body.dataset.status = "ready";
})();
