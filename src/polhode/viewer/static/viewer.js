/* polhode viewer: draws an embedded attitude trajectory on two 2-D canvases with its own
 * orthographic 3-D projection (no WebGL, no libraries, no network).
 *
 * Data: the JSON block script#polhode-data (schema "polhode-viewer" version 1, docs/viewer.md).
 * Conventions (docs/conventions.md): q = q_NB scalar first (body -> inertial), omega = omega_BN_B
 * in rad/s, H in N m s; C_BP columns are the principal axes in body components.
 * State for tests and users: window.__polhode.
 */
(function () {
  "use strict";

  var state = {
    ready: false, error: null, t: 0, t0: 0, t1: 0, playing: false, speed: 1, frames: 0,
    spinAxis: 0,
    show: { box: true, axes: true, vectors: true, trace: true, triad: true, labels: true,
            ellipsoid: true, polhode: true },
    current: null, scene3d: null
  };
  window.__polhode = state;

  function byId(id) { return document.getElementById(id); }

  function fail(message) {
    if (state.error !== null) { return; }
    state.error = String(message);
    state.ready = false;
    state.playing = false;
    var box = byId("error");
    if (box) {
      byId("error-message").textContent = state.error;
      box.hidden = false;
    }
    var status = byId("status");
    if (status) { status.hidden = true; }
    var app = byId("app");
    if (app) { app.hidden = true; }
    document.title = "Error - " + document.title;
  }

  window.addEventListener("error", function (ev) {
    fail("The viewer's script failed: " + (ev && ev.message ? ev.message : "unknown error"));
  });

  // ----- validation of the data block -------------------------------------------------------
  function DataError(message) { this.message = message; }

  function check(ok, message) { if (!ok) { throw new DataError(message); } }

  function isNum(x) { return typeof x === "number" && isFinite(x); }

  function numbers(a, len, name) {
    check(Array.isArray(a), name + ": expected an array of numbers");
    check(a.length === len, name + ": expected " + len + " numbers, got " + a.length);
    for (var i = 0; i < len; i++) {
      check(isNum(a[i]), name + "[" + i + "]: expected a finite number, got " +
            JSON.stringify(a[i]));
    }
  }

  function matrix3(m, name) {
    check(Array.isArray(m) && m.length === 3, name + ": expected a 3x3 matrix");
    for (var i = 0; i < 3; i++) { numbers(m[i], 3, name + "[" + i + "]"); }
  }

  function validate(d) {
    check(d !== null && typeof d === "object" && !Array.isArray(d),
          "the data block is not a JSON object");
    check(d.format === "polhode-viewer",
          "format: expected \"polhode-viewer\", got " + JSON.stringify(d.format));
    check(d.version === 1, "version: this viewer reads version 1, got " +
          JSON.stringify(d.version));
    check(typeof d.name === "string", "name: expected a string");
    check(typeof d.title === "string", "title: expected a string");
    check(Array.isArray(d.notes) && d.notes.every(function (s) { return typeof s === "string"; }),
          "notes: expected a list of strings");
    check(d.info !== null && typeof d.info === "object", "info: expected an object");
    check(Array.isArray(d.t) && d.t.length >= 1, "t: expected at least one sample time");
    var n = d.t.length, i;
    check(d.samples === n, "samples: the block says " + JSON.stringify(d.samples) +
          " but t has " + n + " times");
    numbers(d.t, n, "t");
    for (i = 1; i < n; i++) {
      check(d.t[i] > d.t[i - 1], "t: sample times must increase, t[" + i + "] <= t[" +
            (i - 1) + "]");
    }
    numbers(d.q, 4 * n, "q");
    for (i = 0; i < n; i++) {
      var a = d.q[4 * i], b = d.q[4 * i + 1], c = d.q[4 * i + 2], e = d.q[4 * i + 3];
      var norm = Math.sqrt(a * a + b * b + c * c + e * e);
      check(Math.abs(norm - 1) < 1e-6, "q: sample " + i + " is not a unit quaternion (norm " +
            norm + ")");
    }
    numbers(d.omega, 3 * n, "omega");
    check(d.h === null || Array.isArray(d.h), "h: expected null or an array");
    if (d.h !== null) { numbers(d.h, 3 * n, "h"); }
    matrix3(d.inertia, "inertia");
    matrix3(d.C_BP, "C_BP");
    numbers(d.moments, 3, "moments");
    numbers(d.box, 3, "box");
    for (i = 0; i < 3; i++) {
      check(d.moments[i] > 0, "moments: principal moments must be > 0");
      check(d.box[i] > 0, "box: edges must be > 0");
    }
    check(d.spin_axis === 0 || d.spin_axis === 1 || d.spin_axis === 2,
          "spin_axis: expected 0, 1 or 2, got " + JSON.stringify(d.spin_axis));
    check(Array.isArray(d.roles) && d.roles.length === 3, "roles: expected three strings");
    var colors = d.colors;
    check(colors !== null && typeof colors === "object", "colors: expected an object");
    var hex = /^#[0-9a-fA-F]{6}$/;
    ["H", "omega", "box", "inertial", "ellipsoid", "background"].forEach(function (k) {
      check(typeof colors[k] === "string" && hex.test(colors[k]),
            "colors." + k + ": expected a #rrggbb colour");
    });
    check(Array.isArray(colors.axes) && colors.axes.length === 3 &&
          colors.axes.every(function (s) { return typeof s === "string" && hex.test(s); }),
          "colors.axes: expected three #rrggbb colours");
    return d;
  }

  function loadData() {
    var el = byId("polhode-data");
    check(el !== null, "the data block (script#polhode-data) is missing");
    var text = el.textContent;
    check(text.replace(/\s+/g, "").length > 0, "the data block (script#polhode-data) is empty");
    var d;
    try {
      d = JSON.parse(text);
    } catch (e) {
      throw new DataError("the data block is not valid JSON (" + e.message + ")");
    }
    return validate(d);
  }

  // ----- small linear algebra (3-vectors as arrays, matrices as arrays of rows) ------------
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function scale(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function norm(a) { return Math.sqrt(dot(a, a)); }
  function mulMV(M, v) { return [dot(M[0], v), dot(M[1], v), dot(M[2], v)]; }
  function mulMtV(M, v) {
    return [M[0][0] * v[0] + M[1][0] * v[1] + M[2][0] * v[2],
            M[0][1] * v[0] + M[1][1] * v[1] + M[2][1] * v[2],
            M[0][2] * v[0] + M[1][2] * v[1] + M[2][2] * v[2]];
  }
  function mulMM(A, B) {
    var C = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (var i = 0; i < 3; i++) {
      for (var j = 0; j < 3; j++) {
        C[i][j] = A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j];
      }
    }
    return C;
  }
  function column(M, k) { return [M[0][k], M[1][k], M[2][k]]; }

  /* C_NB = R(q) for q = [q0, q1, q2, q3] scalar first, v_N = R(q) v_B (docs/conventions.md). */
  function dcm(q) {
    var w = q[0], x = q[1], y = q[2], z = q[3];
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]];
  }

  /* Spherical linear interpolation from a to b (unit quaternions), shortest arc, u in [0, 1]
   * (Shoemake 1985): constant angular rate about a fixed axis between the two samples. */
  function slerp(a, b, u) {
    var c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    var s = 1;
    if (c < 0) { c = -c; s = -1; }
    var k0, k1;
    if (c > 0.9999995) {
      k0 = 1 - u; k1 = u;
    } else {
      var th = Math.acos(c), sn = Math.sin(th);
      k0 = Math.sin((1 - u) * th) / sn; k1 = Math.sin(u * th) / sn;
    }
    k1 *= s;
    var q = [k0 * a[0] + k1 * b[0], k0 * a[1] + k1 * b[1], k0 * a[2] + k1 * b[2],
             k0 * a[3] + k1 * b[3]];
    var m = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    return [q[0] / m, q[1] / m, q[2] / m, q[3] / m];
  }

  /* Hamilton product a (x) b of scalar-first quaternions. */
  function qmul(a, b) {
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]];
  }

  /* exp([0, v / 2]): the rotation by |v| (rad) about v. */
  function qexp(v) {
    var a = norm(v);
    if (a < 1e-300) { return [1, 0, 0, 0]; }
    var s = Math.sin(0.5 * a) / a;
    return [Math.cos(0.5 * a), s * v[0], s * v[1], s * v[2]];
  }

  /* The attitude between samples i and j = i + 1 at fraction u, rebuilt from the body rates
   * (dq/dt = q (x) [0, w_B] / 2): propagated forward from i with its rate, backward from j with
   * its rate, blended by slerp. Exact for a constant body rate however many turns lie between
   * the samples; the shortest-arc slerp of the samples alone would turn a fast spinner
   * backwards. The same scheme as polhode.viewer.resampling.interpolate_attitude. */
  function attitudeBetween(i, j, u) {
    if (i === j || u === 0) { return q_at(i); }
    if (u === 1) { return q_at(j); }
    var dt = D.t[j] - D.t[i];
    var qa = qmul(q_at(i), qexp(scale(v_at(D.omega, i), u * dt)));
    var qb = qmul(q_at(j), qexp(scale(v_at(D.omega, j), -(1 - u) * dt)));
    return slerp(qa, qb, u);
  }

  // ----- the model at time t ------------------------------------------------------------------
  var D = null;          // validated data
  var traces = {};       // spin-axis traces in N, per axis: Float64Array(3 n)
  var polhodeP = null;   // omega in principal components, Float64Array(3 n)
  var ratesMax = 0;      // max |omega| over the run
  var ellipsoidR = 1;    // extent of rate space drawn in the polhode panel (rad/s)

  function q_at(i) { return [D.q[4 * i], D.q[4 * i + 1], D.q[4 * i + 2], D.q[4 * i + 3]]; }
  function v_at(a, i) { return a === null ? [0, 0, 0] : [a[3 * i], a[3 * i + 1], a[3 * i + 2]]; }
  function lerp3(a, b, u) { return add(scale(a, 1 - u), scale(b, u)); }

  function locate(t) {
    var T = D.t, n = T.length;
    if (n === 1 || t <= T[0]) { return { i: 0, j: 0, u: 0 }; }
    if (t >= T[n - 1]) { return { i: n - 1, j: n - 1, u: 0 }; }
    var lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (T[mid] <= t) { lo = mid; } else { hi = mid; }
    }
    return { i: lo, j: hi, u: (t - T[lo]) / (T[hi] - T[lo]) };
  }

  function frameAt(t) {
    var L = locate(t), i = L.i, j = L.j, u = L.u;
    var q = attitudeBetween(i, j, u);
    var w = lerp3(v_at(D.omega, i), v_at(D.omega, j), u);
    var h = lerp3(v_at(D.h, i), v_at(D.h, j), u);
    var C = dcm(q);
    var HB = add(mulMV(D.inertia, w), h);
    var f = {
      t: t, index: i, u: u, q: q, C_NB: C, omega_B: w, h_B: h, H_B: HB,
      H_N: mulMV(C, HB), omega_N: mulMV(C, w), axes_N: mulMM(C, D.C_BP),
      omega_P: mulMtV(D.C_BP, w), h_P: mulMtV(D.C_BP, h)
    };
    f.H = norm(HB);
    f.H_P = mulMtV(D.C_BP, HB);
    return f;
  }

  function spinTrace(k) {
    if (traces[k]) { return traces[k]; }
    var n = D.t.length, out = new Float64Array(3 * n), e = column(D.C_BP, k);
    for (var i = 0; i < n; i++) {
      var v = mulMV(dcm(q_at(i)), e);
      out[3 * i] = v[0]; out[3 * i + 1] = v[1]; out[3 * i + 2] = v[2];
    }
    traces[k] = out;
    return out;
  }

  function prepare() {
    var n = D.t.length, i, k;
    polhodeP = new Float64Array(3 * n);
    ratesMax = 0;
    ellipsoidR = 0;
    for (i = 0; i < n; i++) {
      var w = v_at(D.omega, i), wp = mulMtV(D.C_BP, w), hp = mulMtV(D.C_BP, v_at(D.h, i));
      polhodeP[3 * i] = wp[0]; polhodeP[3 * i + 1] = wp[1]; polhodeP[3 * i + 2] = wp[2];
      ratesMax = Math.max(ratesMax, norm(w));
      var H = norm(add(mulMV(D.inertia, w), v_at(D.h, i)));
      for (k = 0; k < 3; k++) {
        ellipsoidR = Math.max(ellipsoidR, Math.abs(hp[k] / D.moments[k]) + H / D.moments[k]);
      }
      ellipsoidR = Math.max(ellipsoidR, norm(w));
    }
    if (!(ellipsoidR > 0)) { ellipsoidR = 1; }
    if (!(ratesMax > 0)) { ratesMax = 1; }
  }

  // ----- cameras and the orthographic projection ---------------------------------------------
  function Camera(az, el, radius) {
    this.az = az; this.el = el; this.zoom = 1; this.radius = radius;
  }
  /* Unit vectors of the camera: c toward the viewer, r to the right, u up (r x u = c). */
  Camera.prototype.basis = function () {
    var ca = Math.cos(this.az), sa = Math.sin(this.az);
    var ce = Math.cos(this.el), se = Math.sin(this.el);
    return { c: [ce * ca, ce * sa, se], r: [-sa, ca, 0], u: [-se * ca, -se * sa, ce] };
  };

  function Panel(canvas, camera) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.camera = camera;
    this.dpr = 1;
    this.W = canvas.width; this.H = canvas.height;
  }
  Panel.prototype.resize = function () {
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    var h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w) { this.canvas.width = w; }
    if (this.canvas.height !== h) { this.canvas.height = h; }
    this.dpr = dpr; this.W = w; this.H = h;
  };
  Panel.prototype.begin = function (background) {
    var b = this.camera.basis();
    this.c = b.c; this.r = b.r; this.u = b.u;
    this.s = this.camera.zoom * Math.min(this.W, this.H) / 2 / this.camera.radius;
    var ctx = this.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.globalAlpha = 1;
    ctx.fillStyle = background;
    ctx.fillRect(0, 0, this.W, this.H);
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
  };
  /* Screen position (device pixels) and depth (toward the viewer) of a world point. */
  Panel.prototype.project = function (p) {
    return [this.W / 2 + this.s * dot(p, this.r), this.H / 2 - this.s * dot(p, this.u),
            dot(p, this.c)];
  };

  /* Draw the polyline pts (array of 3-vectors), skipping pieces for which hidden(midpoint). */
  Panel.prototype.polyline = function (pts, color, width, alpha, hidden, dash) {
    var ctx = this.ctx, drawing = false, prev = null;
    ctx.strokeStyle = color;
    ctx.lineWidth = width * this.dpr;
    ctx.globalAlpha = alpha;
    ctx.setLineDash(dash ? [6 * this.dpr, 5 * this.dpr] : []);
    ctx.beginPath();
    for (var i = 0; i < pts.length; i++) {
      var p = this.project(pts[i]);
      if (prev !== null) {
        var hid = hidden ? hidden(scale(add(pts[i - 1], pts[i]), 0.5)) : false;
        if (hid) {
          drawing = false;
        } else {
          if (!drawing) { ctx.moveTo(prev[0], prev[1]); drawing = true; }
          ctx.lineTo(p[0], p[1]);
        }
      }
      prev = p;
    }
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.globalAlpha = 1;
  };

  Panel.prototype.segment = function (a, b, color, width, alpha, hidden, pieces, dash) {
    var pts = [];
    for (var i = 0; i <= pieces; i++) { pts.push(lerp3(a, b, i / pieces)); }
    this.polyline(pts, color, width, alpha, hidden, dash);
  };

  Panel.prototype.arrow = function (a, b, color, width, hidden) {
    this.segment(a, b, color, width, 1, hidden, 32, false);
    if (hidden && hidden(b)) { return; }
    var pa = this.project(lerp3(a, b, 0.9)), pb = this.project(b), ctx = this.ctx;
    var dx = pb[0] - pa[0], dy = pb[1] - pa[1], len = Math.sqrt(dx * dx + dy * dy);
    var size = 9 * this.dpr;
    ctx.fillStyle = color;
    ctx.beginPath();
    if (len < 1e-6) {
      ctx.arc(pb[0], pb[1], size / 2, 0, 2 * Math.PI);
    } else {
      var ux = dx / len, uy = dy / len;
      ctx.moveTo(pb[0] + ux * size * 0.4, pb[1] + uy * size * 0.4);
      ctx.lineTo(pb[0] - ux * size + uy * size * 0.45, pb[1] - uy * size - ux * size * 0.45);
      ctx.lineTo(pb[0] - ux * size - uy * size * 0.45, pb[1] - uy * size + ux * size * 0.45);
      ctx.closePath();
    }
    ctx.fill();
  };

  Panel.prototype.label = function (p, text, color, hidden) {
    if (!state.show.labels || (hidden && hidden(p))) { return; }
    var s = this.project(p), ctx = this.ctx;
    ctx.globalAlpha = 1;
    ctx.fillStyle = color;
    ctx.font = (13 * this.dpr) + "px system-ui, sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(text, s[0] + 8 * this.dpr, s[1] - 8 * this.dpr);
  };

  function shade(hex, f) {
    var v = parseInt(hex.slice(1), 16);
    var r = Math.round(((v >> 16) & 255) * f), g = Math.round(((v >> 8) & 255) * f);
    var b = Math.round((v & 255) * f);
    return "rgb(" + r + "," + g + "," + b + ")";
  }

  // ----- panel 1: the body in the inertial frame ------------------------------------------
  var AXIS_LENGTH = 1.0, H_LENGTH = 1.3, OMEGA_LENGTH = 1.15, TRIAD_LENGTH = 1.2;
  var BOX_SCALE = 0.9;   // largest box half-edge: 0.45 of the axis length

  /* Is the world point p hidden behind (or inside) the box? Orthographic rays run along c:
   * slab test of the ray p + s c, s >= 0, against |x . a_k| <= h_k (Kay & Kajiya 1986). */
  function boxOccluder(axes, half, c) {
    var a = [column(axes, 0), column(axes, 1), column(axes, 2)];
    var d = [dot(c, a[0]), dot(c, a[1]), dot(c, a[2])];
    return function (p) {
      var lo = 0, hi = Infinity;
      for (var k = 0; k < 3; k++) {
        var x = dot(p, a[k]), h = half[k] * 1.0005;
        if (Math.abs(d[k]) < 1e-12) {
          if (Math.abs(x) > h) { return false; }
        } else {
          var s1 = (-h - x) / d[k], s2 = (h - x) / d[k];
          if (s1 > s2) { var tmp = s1; s1 = s2; s2 = tmp; }
          if (s1 > lo) { lo = s1; }
          if (s2 < hi) { hi = s2; }
          if (lo > hi) { return false; }
        }
      }
      return true;
    };
  }

  function drawBox(P, axes, half, color) {
    var ctx = P.ctx, light = add(add(scale(P.r, -0.35), scale(P.u, 0.55)), P.c);
    light = scale(light, 1 / norm(light));
    for (var k = 0; k < 3; k++) {
      for (var sg = -1; sg <= 1; sg += 2) {
        var n = scale(column(axes, k), sg);
        if (dot(n, P.c) <= 1e-9) { continue; }
        var j = (k + 1) % 3, l = (k + 2) % 3;
        var ctr = scale(n, half[k]);
        var aj = scale(column(axes, j), half[j]), al = scale(column(axes, l), half[l]);
        var corners = [add(add(ctr, aj), al), add(sub(ctr, aj), al), sub(sub(ctr, aj), al),
                       sub(add(ctr, aj), al)];
        ctx.beginPath();
        for (var m = 0; m < 4; m++) {
          var s = P.project(corners[m]);
          if (m === 0) { ctx.moveTo(s[0], s[1]); } else { ctx.lineTo(s[0], s[1]); }
        }
        ctx.closePath();
        ctx.fillStyle = shade(color, 0.62 + 0.38 * Math.max(0, dot(n, light)));
        ctx.fill();
        ctx.strokeStyle = shade(color, 0.45);
        ctx.lineWidth = 1 * P.dpr;
        ctx.stroke();
      }
    }
  }

  function draw3d(P, f) {
    var col = D.colors;
    P.begin(col.background);
    var maxEdge = Math.max(D.box[0], D.box[1], D.box[2]);
    var half = [0, 1, 2].map(function (k) { return 0.5 * BOX_SCALE * D.box[k] / maxEdge; });
    var axes = f.axes_N;
    var hidden = state.show.box ? boxOccluder(axes, half, P.c) : null;
    state.scene3d = { c: P.c, r: P.r, u: P.u, axes_N: axes, half: half, scale: P.s,
                      width: P.W, height: P.H, dpr: P.dpr };
    if (state.show.box) { drawBox(P, axes, half, col.box); }
    var k, o = [0, 0, 0];
    if (state.show.triad) {
      for (k = 0; k < 3; k++) {
        var e = [0, 0, 0]; e[k] = TRIAD_LENGTH;
        P.segment(o, e, col.inertial, 1.2, 0.9, hidden, 24, true);
        P.label(e, "N" + (k + 1), col.inertial, hidden);
      }
    }
    if (state.show.trace) {
      var tr = spinTrace(state.spinAxis), past = [];
      for (var i = 0; i <= f.index; i++) { past.push([tr[3 * i], tr[3 * i + 1], tr[3 * i + 2]]); }
      past.push(column(axes, state.spinAxis));
      P.polyline(past, col.axes[state.spinAxis], 1.6, 0.85, hidden, false);
    }
    if (state.show.axes) {
      for (k = 0; k < 3; k++) {
        var tip = scale(column(axes, k), AXIS_LENGTH);
        P.segment(o, tip, col.axes[k], k === state.spinAxis ? 3.5 : 2.5, 1, hidden, 32, false);
        P.label(tip, String(k + 1), col.axes[k], hidden);
      }
    }
    if (state.show.vectors) {
      if (f.H > 0) {
        var Htip = scale(f.H_N, H_LENGTH / f.H);
        P.arrow(o, Htip, col.H, 2.2, hidden);
        P.label(Htip, "H", col.H, hidden);
      }
      var wn = norm(f.omega_N);
      if (wn > 0) {
        var wtip = scale(f.omega_N, OMEGA_LENGTH / ratesMax);
        P.arrow(o, wtip, col.omega, 2.2, hidden);
        P.label(wtip, "\u03c9", col.omega, hidden);
      }
    }
  }

  // ----- panel 2: the polhode on the momentum ellipsoid, principal frame -----------------------
  function drawPolhode(P, f) {
    var col = D.colors;
    P.begin(col.background);
    var R = ellipsoidR, I = D.moments, k, i, j;
    var centre = [-f.h_P[0] / I[0] / R, -f.h_P[1] / I[1] / R, -f.h_P[2] / I[2] / R];
    var semi = [f.H / I[0] / R, f.H / I[1] / R, f.H / I[2] / R];
    var c = P.c;
    function front(p) {   // outward normal of the ellipsoid at p faces the viewer
      var n = [(p[0] - centre[0]) / (semi[0] * semi[0]), (p[1] - centre[1]) / (semi[1] * semi[1]),
               (p[2] - centre[2]) / (semi[2] * semi[2])];
      return dot(n, c) >= 0;
    }
    function back(p) { return !front(p); }
    function onEllipsoid(th, ph) {
      return [centre[0] + semi[0] * Math.cos(ph) * Math.cos(th),
              centre[1] + semi[1] * Math.cos(ph) * Math.sin(th),
              centre[2] + semi[2] * Math.sin(ph)];
    }
    if (state.show.ellipsoid && f.H > 0) {
      var lines = [];
      for (j = -5; j <= 5; j++) {                 // parallels every 15 degrees
        var ph = j * Math.PI / 12, ring = [];
        for (i = 0; i <= 72; i++) { ring.push(onEllipsoid(i * Math.PI / 36, ph)); }
        lines.push(ring);
      }
      for (j = 0; j < 12; j++) {                  // meridians every 30 degrees
        var th = j * Math.PI / 6, mer = [];
        for (i = -36; i <= 36; i++) { mer.push(onEllipsoid(th, i * Math.PI / 72)); }
        lines.push(mer);
      }
      for (j = 0; j < lines.length; j++) {
        P.polyline(lines[j], col.ellipsoid, 1, 0.35, front, false);
        P.polyline(lines[j], col.ellipsoid, 1, 0.9, back, false);
      }
    }
    var o = [0, 0, 0];
    if (state.show.axes) {
      for (k = 0; k < 3; k++) {
        var e = [0, 0, 0]; e[k] = 1.2;
        P.segment(o, e, col.axes[k], 2, 1, null, 1, false);
        P.label(e, "\u03c9" + (k + 1), col.axes[k], null);
      }
    }
    if (state.show.polhode) {
      var n = D.t.length, all = [], past = [];
      for (i = 0; i < n; i++) {
        var v = [polhodeP[3 * i] / R, polhodeP[3 * i + 1] / R, polhodeP[3 * i + 2] / R];
        all.push(v);
        if (i <= f.index) { past.push(v); }
      }
      var now = scale(f.omega_P, 1 / R);
      past.push(now);
      P.polyline(all, col.omega, 1.3, 0.3, null, false);
      P.polyline(past, col.omega, 2.2, 0.95, null, false);
    }
    if (state.show.vectors) {
      var wp = scale(f.omega_P, 1 / R);
      if (norm(wp) > 0) {
        P.arrow(o, wp, col.omega, 2.2, null);
        P.label(wp, "\u03c9", col.omega, null);
      }
    }
  }

  // ----- page, controls and playback ---------------------------------------------------------
  var panels = {};
  var SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16, 32, 64];

  function fmt(x) {
    var a = Math.abs(x);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) { return x.toExponential(3); }
    return x.toFixed(4);
  }
  function vec(v) { return "[" + v.map(fmt).join(", ") + "]"; }

  function showText(f) {
    var rpm = norm(f.omega_B) * 60 / (2 * Math.PI);
    byId("time").textContent = "t = " + f.t.toFixed(3) + " s   (" + fmt(state.t0) + " .. " +
      fmt(state.t1) + " s, speed " + state.speed + "x, " +
      (state.playing ? "playing" : "paused") + ")";
    byId("rates").textContent = "\u03c9_B = " + vec(f.omega_B) + " rad/s   |\u03c9| = " +
      fmt(norm(f.omega_B)) + " rad/s = " + rpm.toFixed(2) + " rpm";
    byId("momentum").textContent = "H_N = " + vec(f.H_N) + " N m s   |H| = " + fmt(f.H) +
      " N m s";
    var e = column(f.axes_N, state.spinAxis);
    var cosang = f.H > 0 ? Math.max(-1, Math.min(1, dot(e, f.H_N) / f.H)) : 1;
    state.nutationDeg = Math.acos(cosang) * 180 / Math.PI;
    byId("nutation").textContent = "angle between axis " + (state.spinAxis + 1) + " and H: " +
      state.nutationDeg.toFixed(2) + "\u00b0";
  }

  function render() {
    if (state.error !== null) { return; }
    var f = frameAt(state.t);
    state.current = f;
    draw3d(panels.view3d, f);
    drawPolhode(panels.polhode, f);
    showText(f);
    state.frames += 1;
  }

  function setTime(t) {
    state.t = Math.max(state.t0, Math.min(state.t1, t));
    var slider = byId("slider");
    if (Number(slider.value) !== state.t) { slider.value = String(state.t); }
  }

  function updateButton() {
    byId("play").textContent = state.playing ? "Pause" : "Play";
  }

  var lastStamp = null;
  function tick(stamp) {
    if (!state.playing || state.error !== null) { lastStamp = null; return; }
    if (lastStamp !== null) {
      var dt = Math.min((stamp - lastStamp) / 1000, 0.25);
      setTime(state.t + dt * state.speed);
      if (state.t >= state.t1) { state.playing = false; updateButton(); }
      render();
    }
    lastStamp = stamp;
    if (state.playing) { window.requestAnimationFrame(tick); } else { lastStamp = null; }
  }

  function play() {
    if (state.error !== null || state.playing) { return; }
    if (state.t >= state.t1) { setTime(state.t0); }
    state.playing = state.t1 > state.t0;
    updateButton();
    lastStamp = null;
    render();
    if (state.playing) { window.requestAnimationFrame(tick); }
  }

  function pause() {
    state.playing = false;
    updateButton();
    render();
  }

  function orbit(panel) {
    var canvas = panel.canvas, cam = panel.camera, last = null;
    canvas.addEventListener("pointerdown", function (ev) {
      last = [ev.clientX, ev.clientY];
      canvas.setPointerCapture(ev.pointerId);
      canvas.classList.add("dragging");
    });
    canvas.addEventListener("pointermove", function (ev) {
      if (last === null) { return; }
      cam.az -= (ev.clientX - last[0]) * 0.01;
      cam.el = Math.max(-1.55, Math.min(1.55, cam.el + (ev.clientY - last[1]) * 0.01));
      last = [ev.clientX, ev.clientY];
      render();
    });
    function end() { last = null; canvas.classList.remove("dragging"); }
    canvas.addEventListener("pointerup", end);
    canvas.addEventListener("pointercancel", end);
    canvas.addEventListener("wheel", function (ev) {
      ev.preventDefault();
      cam.zoom = Math.max(0.3, Math.min(6, cam.zoom * Math.exp(-ev.deltaY * 0.001)));
      render();
    }, { passive: false });
  }

  function legend(el, items) {
    items.forEach(function (it) {
      var key = document.createElement("span");
      key.className = "key";
      key.style.background = it[0];
      el.appendChild(key);
      el.appendChild(document.createTextNode(it[1]));
    });
  }

  function setup() {
    D = loadData();
    var n = D.t.length;
    state.t0 = D.t[0]; state.t1 = D.t[n - 1]; state.t = state.t0;
    state.spinAxis = D.spin_axis;
    state.samples = n;
    state.name = D.name;
    prepare();

    byId("name").textContent = D.title;
    document.title = D.title + " - polhode viewer";
    var info = [n + " samples, t = " + fmt(state.t0) + " .. " + fmt(state.t1) + " s"];
    if (typeof D.info.method === "string") { info.push("method " + D.info.method); }
    info.push("principal moments I = [" + D.moments.map(function (x) { return x.toPrecision(6); })
      .join(", ") + "] kg m\u00b2 (" + D.roles.join(", ") + ")");
    byId("info").textContent = info.join("; ");
    var notes = byId("notes");
    D.notes.forEach(function (s) {
      var li = document.createElement("li");
      li.textContent = s;
      notes.appendChild(li);
    });

    var speed = byId("speed");
    var duration = state.t1 - state.t0;
    state.speed = 1;
    for (var i = 0; i < SPEEDS.length; i++) {   // default: the whole run in a minute or less
      state.speed = SPEEDS[i];
      if (SPEEDS[i] >= 1 && duration / SPEEDS[i] <= 60) { break; }
    }
    SPEEDS.forEach(function (s) {
      var opt = document.createElement("option");
      opt.value = String(s);
      opt.textContent = s + "x";
      if (s === state.speed) { opt.selected = true; }
      speed.appendChild(opt);
    });
    speed.addEventListener("change", function () { state.speed = Number(speed.value); render(); });

    var axisSel = byId("axis");
    for (var k = 0; k < 3; k++) {
      var opt = document.createElement("option");
      opt.value = String(k);
      opt.textContent = (k + 1) + " (" + D.roles[k] + ")";
      if (k === state.spinAxis) { opt.selected = true; }
      axisSel.appendChild(opt);
    }
    axisSel.addEventListener("change", function () {
      state.spinAxis = Number(axisSel.value);
      render();
    });

    var slider = byId("slider");
    slider.min = String(state.t0);
    slider.max = String(state.t1);
    slider.value = String(state.t0);
    slider.disabled = !(state.t1 > state.t0);
    slider.addEventListener("input", function () { setTime(Number(slider.value)); render(); });

    var button = byId("play");
    button.disabled = !(state.t1 > state.t0);
    button.addEventListener("click", function () {
      if (state.playing) { pause(); } else { play(); }
    });
    document.addEventListener("keydown", function (ev) {
      if (ev.key === " " && ev.target === document.body) {
        ev.preventDefault();
        if (state.playing) { pause(); } else { play(); }
      }
    });

    legend(byId("legend3d"), [[D.colors.axes[0], "principal axes 1, 2, 3"],
      [D.colors.H, "H (unit length)"], [D.colors.omega, "\u03c9 (scaled by its maximum)"],
      [D.colors.inertial, "inertial axes N1, N2, N3"],
      [D.colors.axes[state.spinAxis], "trace of the chosen axis (so far)"]]);
    legend(byId("legendp"), [[D.colors.omega, "\u03c9(t) in principal axes (the polhode)"],
      [D.colors.ellipsoid, "momentum ellipsoid |I\u03c9 + h| = |H|, semi-axes |H|/I_k"]]);

    byId("status").hidden = true;
    byId("app").hidden = false;
    panels.view3d = new Panel(byId("view3d"), new Camera(0.6, 0.42, 1.45));
    panels.polhode = new Panel(byId("polhode"), new Camera(0.6, 0.42, 1.35));
    orbit(panels.view3d);
    orbit(panels.polhode);
    function resize() {
      panels.view3d.resize();
      panels.polhode.resize();
      render();
    }
    window.addEventListener("resize", resize);
    state.seek = function (t) { setTime(Number(t)); render(); return state.t; };
    state.play = play;
    state.pause = pause;
    state.render = render;
    state.frameAt = frameAt;
    state.panels = panels;
    resize();
    state.ready = true;
  }

  function start() {
    try {
      setup();
    } catch (e) {
      fail(e instanceof DataError ? "Invalid data: " + e.message
                                  : "The viewer's script failed: " + (e && e.message));
    }
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", start);
  } else {
    start();
  }
}());
