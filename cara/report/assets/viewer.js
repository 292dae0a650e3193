/* cara 3D cell viewer: vanilla WebGL 1, no dependencies, no network.
 * Reads the scene from the JSON script element with id "cara-scene".
 * Layers: voxel boundary quads (base64 uint16 [code, p, u0, v0, du, dv]), boxes, line loops.
 * Mouse: drag = orbit, shift/right drag = pan, wheel = zoom. Frame: cell frame, z up, metres.
 * Test hooks: window.__caraViewerStats, window.__caraViewerPixels(), window.caraHighlight(id).
 */
(function () {
  "use strict";
  var stats = { drawn: false, triangles: 0, segments: 0, layers: 0, frames: 0, error: null };
  window.__caraViewerStats = stats;
  var canvas = document.getElementById("cara-canvas");
  var panel = document.getElementById("cara-layers");
  var fallback = document.getElementById("cara-fallback");
  var sceneEl = document.getElementById("cara-scene");
  if (!canvas || !sceneEl) { stats.error = "no viewer elements"; return; }
  var scene = JSON.parse(sceneEl.textContent);
  var gl = null;
  try {
    gl = canvas.getContext("webgl", { preserveDrawingBuffer: true, antialias: true }) ||
      canvas.getContext("experimental-webgl", { preserveDrawingBuffer: true });
  } catch (e) { gl = null; }
  if (!gl) {
    stats.error = "WebGL unavailable";
    canvas.style.display = "none";
    if (fallback) fallback.style.display = "block";
    return;
  }
  var BG = [0.97, 0.975, 0.98];
  var UV = [[1, 2], [0, 2], [0, 1]];

  function decodeU16(b64) {
    var bin = atob(b64), n = bin.length >> 1, out = new Uint16Array(n);
    for (var i = 0; i < n; i++) out[i] = bin.charCodeAt(2 * i) | (bin.charCodeAt(2 * i + 1) << 8);
    return out;
  }

  function quadTriangles(layer, pos, nrm) {
    var q = decodeU16(layer.quads), o = layer.origin, s = layer.step;
    for (var i = 0; i + 5 < q.length; i += 6) {
      var a = q[i] >> 1, sign = (q[i] & 1) ? 1 : -1, p = q[i + 1];
      var u0 = q[i + 2], v0 = q[i + 3], u1 = u0 + q[i + 4], v1 = v0 + q[i + 5];
      var ua = UV[a][0], va = UV[a][1];
      var cs = [[u0, v0], [u1, v0], [u1, v1], [u0, v0], [u1, v1], [u0, v1]];
      for (var k = 0; k < 6; k++) {
        var c = [0, 0, 0];
        c[a] = p; c[ua] = cs[k][0]; c[va] = cs[k][1];
        pos.push(o[0] + s * c[0], o[1] + s * c[1], o[2] + s * c[2]);
        var nn = [0, 0, 0]; nn[a] = sign;
        nrm.push(nn[0], nn[1], nn[2]);
      }
    }
  }

  function boxTriangles(b, pos, nrm) {
    // b = 8 corners x, y, z (24 numbers), corner index = ix + 2 iy + 4 iz
    var faces = [[1, 3, 7, 5], [0, 4, 6, 2], [2, 6, 7, 3], [0, 1, 5, 4], [4, 5, 7, 6], [0, 2, 3, 1]];
    function c(i) { return [b[3 * i], b[3 * i + 1], b[3 * i + 2]]; }
    faces.forEach(function (f) {
      var p0 = c(f[0]), n = norm(cross(sub(c(f[1]), p0), sub(c(f[2]), p0)));
      [0, 1, 2, 0, 2, 3].forEach(function (k) {
        var p = c(f[k]);
        pos.push(p[0], p[1], p[2]); nrm.push(n[0], n[1], n[2]);
      });
    });
  }

  function lineSegments(loop, pos) {
    // loop = [x0, y0, z0, x1, y1, z1, ...], closed
    var n = loop.length / 3;
    for (var i = 0; i < n; i++) {
      var j = (i + 1) % n;
      pos.push(loop[3 * i], loop[3 * i + 1], loop[3 * i + 2], loop[3 * j], loop[3 * j + 1], loop[3 * j + 2]);
    }
  }

  function buffer(data) {
    var b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(data), gl.STATIC_DRAW);
    return b;
  }

  var VS = "attribute vec3 aPos; attribute vec3 aNrm; uniform mat4 uMvp; varying vec3 vN;" +
    "void main(){ vN = aNrm; gl_Position = uMvp * vec4(aPos, 1.0); }";
  var FS = "precision mediump float; varying vec3 vN; uniform vec4 uColor; uniform float uLit;" +
    "void main(){ vec3 L = normalize(vec3(0.35, 0.55, 0.76));" +
    " float d = uLit > 0.5 ? 0.55 + 0.45 * abs(dot(normalize(vN + vec3(1e-6)), L)) : 1.0;" +
    " gl_FragColor = vec4(uColor.rgb * d, uColor.a); }";

  function shader(type, src) {
    var s = gl.createShader(type);
    gl.shaderSource(s, src); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  var prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER, VS));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, FS));
  gl.linkProgram(prog);
  gl.useProgram(prog);
  var aPos = gl.getAttribLocation(prog, "aPos"), aNrm = gl.getAttribLocation(prog, "aNrm");
  var uMvp = gl.getUniformLocation(prog, "uMvp"), uColor = gl.getUniformLocation(prog, "uColor");
  var uLit = gl.getUniformLocation(prog, "uLit");

  var layers = [];
  (scene.layers || []).forEach(function (L) {
    var pos = [], nrm = [], lpos = [];
    if (L.quads) quadTriangles(L, pos, nrm);
    (L.boxes || []).forEach(function (b) { boxTriangles(b, pos, nrm); });
    (L.loops || []).forEach(function (lp) { lineSegments(lp, lpos); });
    var layer = {
      id: L.id, label: L.label, color: L.color, alpha: L.alpha == null ? 1 : L.alpha,
      visible: L.visible !== false, n: pos.length / 3, ln: lpos.length / 3,
      tri: pos.length ? buffer(pos) : null, nb: nrm.length ? buffer(nrm) : null,
      lines: lpos.length ? buffer(lpos) : null, group: L.group || ""
    };
    stats.triangles += layer.n / 3; stats.segments += layer.ln / 2;
    layers.push(layer);
  });
  stats.layers = layers.length;
  var highlighted = null;

  // --- camera (orbit about a target; z up) ---
  var bb = scene.bounds || [[-1, -1, 0], [1, 1, 2]];
  var target = [(bb[0][0] + bb[1][0]) / 2, (bb[0][1] + bb[1][1]) / 2, (bb[0][2] + bb[1][2]) / 3];
  var radius = Math.max(bb[1][0] - bb[0][0], bb[1][1] - bb[0][1], bb[1][2] - bb[0][2], 0.5);
  var cam = { az: -0.9, el: 0.55, dist: radius * 1.3 };

  function mul(a, b) {
    var o = new Float32Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += a[k * 4 + j] * b[i * 4 + k];
      o[i * 4 + j] = s;
    }
    return o;
  }
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function eye() {
    var ce = Math.cos(cam.el);
    return [target[0] + cam.dist * ce * Math.cos(cam.az), target[1] + cam.dist * ce * Math.sin(cam.az),
      target[2] + cam.dist * Math.sin(cam.el)];
  }
  function lookAt(e, t) {
    var f = norm(sub(t, e)), s = norm(cross(f, [0, 0, 1])), u = cross(s, f);
    return new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
      -dot(s, e), -dot(u, e), dot(f, e), 1]);
  }

  function resize() {
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  }

  function drawLayer(L, mvp, alpha) {
    var c = L.color;
    gl.uniformMatrix4fv(uMvp, false, mvp);
    gl.uniform4f(uColor, c[0], c[1], c[2], alpha);
    if (L.tri) {
      gl.uniform1f(uLit, 1);
      gl.bindBuffer(gl.ARRAY_BUFFER, L.tri); gl.vertexAttribPointer(aPos, 3, gl.FLOAT, false, 0, 0);
      gl.enableVertexAttribArray(aNrm);
      gl.bindBuffer(gl.ARRAY_BUFFER, L.nb); gl.vertexAttribPointer(aNrm, 3, gl.FLOAT, false, 0, 0);
      gl.drawArrays(gl.TRIANGLES, 0, L.n);
    }
    if (L.lines) {
      gl.uniform1f(uLit, 0);
      gl.disableVertexAttribArray(aNrm); gl.vertexAttrib3f(aNrm, 0, 0, 1);
      gl.uniform4f(uColor, c[0] * 0.8, c[1] * 0.8, c[2] * 0.8, 1);
      gl.bindBuffer(gl.ARRAY_BUFFER, L.lines); gl.vertexAttribPointer(aPos, 3, gl.FLOAT, false, 0, 0);
      gl.drawArrays(gl.LINES, 0, L.ln);
    }
  }

  var pending = false;
  function render() {
    pending = false;
    resize();
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(BG[0], BG[1], BG[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enableVertexAttribArray(aPos);
    var P = perspective(0.75, canvas.width / canvas.height, radius * 0.02, radius * 20);
    var mvp = mul(P, lookAt(eye(), target));
    gl.disable(gl.BLEND); gl.depthMask(true);
    layers.forEach(function (L) {
      if (L.visible && L.alpha >= 1) drawLayer(L, mvp, 1);
    });
    gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); gl.depthMask(false);
    layers.forEach(function (L) {
      if (!L.visible || L.alpha >= 1) return;
      var a = L.alpha;
      if (highlighted) a = L.id === highlighted ? Math.max(0.75, a) : a * 0.25;
      drawLayer(L, mvp, a);
    });
    gl.depthMask(true);
    stats.frames += 1;
    stats.drawn = gl.getError() === gl.NO_ERROR || stats.drawn;
  }
  function redraw() { if (!pending) { pending = true; requestAnimationFrame(render); } }

  window.__caraViewerPixels = function () {
    render();
    var w = canvas.width, h = canvas.height, px = new Uint8Array(w * h * 4), n = 0;
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var br = Math.round(BG[0] * 255), bg = Math.round(BG[1] * 255), bb2 = Math.round(BG[2] * 255);
    for (var i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - br) > 3 || Math.abs(px[i + 1] - bg) > 3 || Math.abs(px[i + 2] - bb2) > 3) n++;
    }
    return { width: w, height: h, nonBackground: n };
  };
  window.caraHighlight = function (id) {
    highlighted = id || null;
    layers.forEach(function (L) {
      if (L.id === id) { L.visible = true; if (L.box) L.box.checked = true; }
    });
    redraw();
  };

  // --- layer toggles ---
  if (panel) {
    layers.forEach(function (L) {
      var lab = document.createElement("label"), box = document.createElement("input"), sw = document.createElement("span");
      box.type = "checkbox"; box.checked = L.visible;
      box.addEventListener("change", function () { L.visible = box.checked; redraw(); });
      sw.className = "swatch";
      sw.style.background = "rgb(" + L.color.map(function (v) { return Math.round(v * 255); }).join(",") + ")";
      lab.appendChild(box); lab.appendChild(sw); lab.appendChild(document.createTextNode(L.label || L.id));
      panel.appendChild(lab); L.box = box;
    });
    var reset = document.createElement("button");
    reset.type = "button"; reset.textContent = "clear highlight";
    reset.addEventListener("click", function () { window.caraHighlight(null); });
    panel.appendChild(reset);
  }

  Array.prototype.forEach.call(document.querySelectorAll("[data-cara-highlight]"), function (el) {
    el.addEventListener("click", function (e) {
      e.preventDefault();
      window.caraHighlight(el.getAttribute("data-cara-highlight"));
      canvas.scrollIntoView({ behavior: "smooth", block: "center" });
    });
  });

  // --- mouse ---
  var drag = null;
  canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  canvas.addEventListener("mousedown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
  });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      var k = cam.dist / canvas.clientHeight;
      var f = norm(sub(target, eye())), s = norm(cross(f, [0, 0, 1])), u = cross(s, f);
      for (var i = 0; i < 3; i++) target[i] += (-dx * s[i] + dy * u[i]) * k;
    } else {
      cam.az -= dx * 0.008;
      cam.el = Math.max(-1.45, Math.min(1.45, cam.el + dy * 0.008));
    }
    redraw();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.dist = Math.max(radius * 0.1, Math.min(radius * 10, cam.dist * Math.exp(e.deltaY * 0.001)));
    redraw();
  }, { passive: false });
  window.addEventListener("resize", redraw);
  render();
})();
