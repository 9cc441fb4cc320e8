/* quadlab interactive figures (see crates/render/src/interactive.rs).
 * Reads the JSON data element (class qf-data) of each figure of class qf
 * and draws live SVG panels with one shared legend:
 * drag across a plot to zoom into an x range, Shift+drag to pan,
 * Ctrl+wheel to zoom, double-click to reset; panels with the same x label
 * share their x axis; hovering reads the values under the cursor. */
(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var root = document.documentElement;
  var errors = [];
  window.addEventListener("error", function (e) {
    errors.push(String(e.message));
    root.setAttribute("data-qf-status", "error: " + errors.join("; "));
  });

  var DASH = { solid: "", dashed: "7 6", dotted: "1 4", ref: "4 4" };
  var FONT = 13;

  function svg(tag, attrs, parent) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) {
      if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(tag, cls, parent, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function text(parent, x, y, s, attrs) {
    var t = svg("text", attrs || {}, parent);
    t.setAttribute("x", x);
    t.setAttribute("y", y);
    t.textContent = s;
    return t;
  }

  /* 1-2-5 ticks inside [lo, hi], about `target` intervals (same rule as the
   * static figures). */
  function ticks(lo, hi, target) {
    var span = hi - lo, best = null;
    var e0 = Math.floor(Math.log10(span / target));
    for (var ex = e0 - 1; ex <= e0 + 1; ex++) {
      [1, 2, 5].forEach(function (n) {
        var step = n * Math.pow(10, ex);
        var count = Math.floor(hi / step + 1e-9) - Math.ceil(lo / step - 1e-9) + 1;
        var score = Math.abs(span / step - target) + (count < 2 ? 1e6 : 0);
        if (!best || score <= best.score + 1e-9) best = { score: score, step: step, ex: ex, n: n };
      });
    }
    var values = [];
    for (var i = Math.ceil(lo / best.step - 1e-9); i <= Math.floor(hi / best.step + 1e-9) && values.length < 64; i++) {
      values.push(best.ex < 0 ? i * best.n / Math.pow(10, -best.ex) : i * best.step);
    }
    var maxAbs = 0;
    values.forEach(function (v) { maxAbs = Math.max(maxAbs, Math.abs(v)); });
    return { values: values, dec: Math.max(0, -best.ex), sci: maxAbs >= 1e5 || (maxAbs > 0 && maxAbs < 1e-3) };
  }
  function minus(s) {
    if (/^-0(\.0*)?$/.test(s)) s = s.slice(1);
    return s.replace(/-/g, "\u2212");
  }
  function fmtTick(v, t) {
    if (t.sci) return v === 0 ? "0" : minus(v.toExponential(1).replace("e+", "e"));
    return minus(v.toFixed(t.dec));
  }
  function fmtVal(v) {
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) return minus(v.toExponential(3).replace("e+", "e"));
    return minus(String(Number(v.toPrecision(4))));
  }

  function decode(p) {
    var q = p.q, lo = Infinity, hi = -Infinity;
    p.s.forEach(function (s) {
      s.segs = s.g.map(function (g) {
        var n = g.length / 2, xs = new Float64Array(n), ys = new Float64Array(n);
        var xi = 0, yi = 0, mono = true;
        for (var k = 0; k < n; k++) {
          xi += g[2 * k];
          yi += g[2 * k + 1];
          xs[k] = q[0] + xi * q[1];
          ys[k] = q[2] + yi * q[3];
          if (k > 0 && xs[k] < xs[k - 1]) mono = false;
          lo = Math.min(lo, xs[k]);
          hi = Math.max(hi, xs[k]);
        }
        return { x: xs, y: ys, mono: mono };
      });
    });
    if (p.win) return [p.win[0], p.win[1]];
    if (!(hi > lo)) return [lo - 1, lo + 1];
    var pad = 0.015 * (hi - lo);
    return [lo - pad, hi + pad];
  }

  /* First index with x >= v in a sorted array. */
  function lower(xs, v) {
    var a = 0, b = xs.length;
    while (a < b) {
      var m = (a + b) >> 1;
      if (xs[m] < v) a = m + 1; else b = m;
    }
    return a;
  }

  function Chart(figure, data, fi) {
    var self = this;
    this.data = data;
    this.hidden = {};
    this.panels = [];
    this.keys = [];
    var cols = data.cols > 0 ? Math.min(data.cols, data.panels.length) : Math.ceil(Math.sqrt(data.panels.length));
    var live = html("div", "qf-live");
    figure.insertBefore(live, figure.firstChild);
    var tools = html("div", "qf-tools", live);
    var legend = html("div", "qf-legend", tools);
    legend.setAttribute("role", "group");
    legend.setAttribute("aria-label", "Series (click to show or hide)");
    data.legend.forEach(function (e, i) {
      var b = html("button", "qf-key", legend);
      b.type = "button";
      b.setAttribute("aria-pressed", "true");
      b.setAttribute("data-li", e.d === "ref" ? "ref" : String(i));
      var sw = svg("svg", { width: 32, height: 12, viewBox: "0 0 32 12", "aria-hidden": "true" }, b);
      svg("line", { x1: 2, y1: 6, x2: 30, y2: 6, stroke: e.c, "stroke-width": e.d === "ref" ? 1.5 : 2.5, "stroke-dasharray": DASH[e.d], "stroke-linecap": "round" }, sw);
      if (e.m) svg("circle", { cx: 16, cy: 6, r: 4, fill: e.c, stroke: "#222", "stroke-width": 1.2 }, sw);
      html("span", "", b, e.l);
      b.addEventListener("click", function () {
        var key = e.d === "ref" ? "ref" : i;
        self.hidden[key] = !self.hidden[key];
        b.setAttribute("aria-pressed", self.hidden[key] ? "false" : "true");
        self.redraw();
      });
      self.keys.push(b);
    });
    var bar = html("div", "qf-bar", tools);
    var out = html("button", "qf-btn", bar, "Zoom out");
    out.type = "button";
    out.addEventListener("click", function () { self.zoomOut(); });
    var reset = html("button", "qf-btn", bar, "Reset");
    reset.type = "button";
    reset.addEventListener("click", function () { self.reset(); });
    html("span", "qf-hint", bar, "Drag across a plot to zoom in \u00b7 Shift+drag to pan \u00b7 Ctrl+wheel to zoom \u00b7 double-click to reset \u00b7 click a legend entry to hide it");
    var grid = html("div", "qf-grid", live);
    grid.style.gridTemplateColumns = "repeat(" + cols + ", minmax(0, 1fr))";
    var W = cols === 1 ? 900 : cols === 2 ? 520 : 360;
    var H = cols === 1 ? 340 : Math.round(W * 0.72);
    data.panels.forEach(function (p, pi) {
      var box = html("div", "qf-panel", grid);
      var home = decode(p);
      var P = {
        p: p, box: box, W: W, H: H, home: home, v0: home[0], v1: home[1],
        id: "qf" + fi + "-" + pi,
        svg: svg("svg", { viewBox: "0 0 " + W + " " + H, class: "qf-svg", role: "img", "aria-label": p.t || p.yl }, box),
        tip: html("div", "qf-tip", box)
      };
      P.tip.hidden = true;
      self.panels.push(P);
      self.events(P);
    });
    figure.classList.add("qf-on");
    this.redraw();
  }

  Chart.prototype.isHidden = function (s) { return s.i >= 0 && this.hidden[s.i]; };

  /* Panels share zoom and pan when they share the x label and the x
     window: a "first 2 s" zoom moves with the other zooms of its figure,
     not with the full-length panels beside it. */
  Chart.prototype.linked = function (P) {
    var w = String(P.p.win);
    return this.panels.filter(function (Q) { return Q.p.xl === P.p.xl && String(Q.p.win) === w; });
  };

  Chart.prototype.setView = function (P, v0, v1) {
    if (!(v1 > v0)) return;
    this.linked(P).forEach(function (Q) { Q.v0 = v0; Q.v1 = v1; });
    this.redraw();
  };

  Chart.prototype.zoomOut = function () {
    var seen = {};
    var self = this;
    this.panels.forEach(function (P) {
      if (seen[P.p.xl]) return;
      seen[P.p.xl] = true;
      var c = (P.v0 + P.v1) / 2, h = P.v1 - P.v0;
      var span = Math.min(2 * h, P.home[1] - P.home[0]);
      var v1 = Math.min(P.home[1], Math.max(P.home[0], c - span / 2) + span);
      self.linked(P).forEach(function (Q) { Q.v0 = v1 - span; Q.v1 = v1; });
    });
    this.redraw();
  };

  Chart.prototype.reset = function () {
    this.panels.forEach(function (P) { P.v0 = P.home[0]; P.v1 = P.home[1]; });
    this.redraw();
  };

  Chart.prototype.redraw = function () {
    var self = this;
    this.panels.forEach(function (P) { self.draw(P); });
  };

  /* Names of a panel's labelled reference lines, without repeats. */
  function refNames(p) {
    return p.hn.filter(function (l, k) { return l && p.hn.indexOf(l) === k; }).join(", ");
  }

  /* Top margin a panel needs, and the baseline of its reference names:
   * top right, beside the centred title if there is room, else on a row of
   * their own under it. */
  function top(p, pw) {
    var names = refNames(p);
    var beside = names.length * 7 + 34 <= pw / 2 - (p.t ? p.t.length * 4.8 : 0);
    return names ? (beside ? { T: 28, refY: 18 } : { T: 40, refY: 32 }) : { T: p.t ? 28 : 10, refY: 18 };
  }

  Chart.prototype.geometry = function (P) {
    var pw = P.W - 76, own = top(P.p, pw), T = own.T;
    /* One top margin per figure, so the plot areas of a row line up. */
    this.data.panels.forEach(function (p) { T = Math.max(T, top(p, pw).T); });
    return { L: 64, R: 12, T: T, B: 42, pw: pw, ph: P.H - T - 42, refY: own.refY + (T - own.T) };
  };

  Chart.prototype.draw = function (P) {
    var self = this, p = P.p, g = P.svg, G = this.geometry(P);
    while (g.firstChild) g.removeChild(g.firstChild);
    var v0 = P.v0, v1 = P.v1, lo = Infinity, hi = -Infinity;
    p.s.forEach(function (s) {
      if (self.isHidden(s)) return;
      s.segs.forEach(function (seg) {
        for (var k = 0; k < seg.x.length; k++) {
          if (seg.x[k] >= v0 && seg.x[k] <= v1) {
            lo = Math.min(lo, seg.y[k]);
            hi = Math.max(hi, seg.y[k]);
          }
        }
      });
    });
    if (!this.hidden.ref) p.hl.forEach(function (v) { lo = Math.min(lo, v); hi = Math.max(hi, v); });
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    var span = hi - lo;
    if (span <= 1e-12 * Math.max(Math.abs(lo), Math.abs(hi))) {
      var c = (lo + hi) / 2, pad = Math.abs(c) > 1e-300 ? 0.1 * Math.abs(c) : 1;
      lo = c - pad;
      hi = c + pad;
    } else {
      lo -= 0.05 * span;
      hi += 0.05 * span;
    }
    var sx = G.pw / (v1 - v0), sy = G.ph / (hi - lo);
    var X = function (x) { return G.L + (x - v0) * sx; };
    var Y = function (y) { return G.T + (hi - y) * sy; };
    P.X = X;
    P.inv = function (px) { return v0 + (px - G.L) / sx; };
    P.G = G;
    if (p.t) text(g, G.L + G.pw / 2, 18, p.t, { "text-anchor": "middle", "font-weight": "bold", "font-size": FONT + 1 });
    var yt = ticks(lo, hi, Math.max(3, Math.min(8, Math.round(G.ph / 40))));
    yt.values.forEach(function (v) {
      var y = Y(v).toFixed(1);
      svg("line", { x1: G.L, x2: G.L + G.pw, y1: y, y2: y, class: "qf-gl" }, g);
      text(g, G.L - 6, y, fmtTick(v, yt), { "text-anchor": "end", dy: "0.35em", "font-size": FONT - 1 });
    });
    var target = Math.max(5, Math.min(12, Math.round(G.pw / 45)));
    var xt;
    for (;;) {
      xt = ticks(v0, v1, target);
      var widest = 0;
      xt.values.forEach(function (v) { widest = Math.max(widest, fmtTick(v, xt).length * 7.5); });
      if (widest + 8 <= G.pw / Math.max(1, xt.values.length) || target <= 2) break;
      target--;
    }
    xt.values.forEach(function (v) {
      var x = X(v).toFixed(1);
      svg("line", { x1: x, x2: x, y1: G.T, y2: G.T + G.ph, class: "qf-gl" }, g);
      text(g, x, G.T + G.ph + 15, fmtTick(v, xt), { "text-anchor": "middle", "font-size": FONT - 1 });
    });
    text(g, G.L + G.pw / 2, P.H - 6, p.xl, { "text-anchor": "middle", "font-size": FONT });
    var yl = text(g, 14, G.T + G.ph / 2, p.yl, { "text-anchor": "middle", "font-size": FONT });
    yl.setAttribute("transform", "rotate(-90 14 " + (G.T + G.ph / 2) + ")");
    var clip = svg("clipPath", { id: P.id }, svg("defs", {}, g));
    svg("rect", { x: G.L, y: G.T, width: G.pw, height: G.ph }, clip);
    var data = svg("g", { "clip-path": "url(#" + P.id + ")" }, g);
    if (!this.hidden.ref) {
      p.hl.forEach(function (v, k) {
        svg("line", { x1: G.L, x2: G.L + G.pw, y1: Y(v), y2: Y(v), class: "qf-ref", "stroke-dasharray": DASH.ref }, data);
      });
    }
    p.s.forEach(function (s) {
      if (self.isHidden(s)) return;
      s.segs.forEach(function (seg) {
        var a = 0, b = seg.x.length;
        if (seg.mono) {
          a = Math.max(0, lower(seg.x, v0) - 1);
          b = Math.min(seg.x.length, lower(seg.x, v1) + 1);
        }
        var pts = [];
        for (var k = a; k < b; k++) pts.push(X(seg.x[k]).toFixed(1) + "," + Y(seg.y[k]).toFixed(1));
        if (pts.length === 1) pts.push(pts[0]);
        if (pts.length === 0) return;
        svg("polyline", {
          points: pts.join(" "), fill: "none", stroke: s.c, "stroke-width": 1.8,
          "stroke-dasharray": DASH[s.d], "stroke-linejoin": "round", "stroke-linecap": "round",
          class: "qf-line", "data-li": s.i
        }, data);
      });
      if (s.m && s.m[0] >= v0 && s.m[0] <= v1) {
        svg("line", { x1: X(s.m[0]), x2: X(s.m[0]), y1: Y(s.m[1]), y2: G.T + G.ph, stroke: s.c, "stroke-dasharray": DASH.ref }, data);
        svg("circle", { cx: X(s.m[0]), cy: Y(s.m[1]), r: 4.5, fill: s.c, stroke: "#222", "stroke-width": 1.2, class: "qf-marker" }, data);
      }
    });
    /* Reference lines are named top right, above the plot area (never on
     * the data), after a sample of their stroke. */
    var names = refNames(p);
    if (names && !this.hidden.ref) {
      var right = G.L + G.pw;
      var label = text(g, right, G.refY, names, { "text-anchor": "end", "font-size": FONT - 2, class: "qf-ref-label" });
      var x0 = right - (label.getComputedTextLength() || names.length * 7) - 24;
      svg("line", { x1: x0, x2: x0 + 18, y1: G.refY - 4, y2: G.refY - 4, class: "qf-ref", "stroke-dasharray": DASH.ref }, g);
    }
    svg("rect", { x: G.L, y: G.T, width: G.pw, height: G.ph, class: "qf-frame" }, g);
    P.cross = svg("line", { y1: G.T, y2: G.T + G.ph, class: "qf-cross", visibility: "hidden" }, g);
    P.brush = svg("rect", { y: G.T, height: G.ph, width: 0, class: "qf-brush", visibility: "hidden" }, g);
    P.hit = svg("rect", { x: G.L, y: G.T, width: G.pw, height: G.ph, class: "qf-hit" }, g);
  };

  /* Pointer position in viewBox units. */
  function local(P, ev) {
    var r = P.svg.getBoundingClientRect();
    return { x: (ev.clientX - r.left) * P.W / r.width, y: (ev.clientY - r.top) * P.H / r.height };
  }

  Chart.prototype.hover = function (P, x) {
    var self = this;
    this.linked(P).forEach(function (Q) {
      if (!Q.X) return;
      var px = Q.X(x);
      Q.cross.setAttribute("x1", px);
      Q.cross.setAttribute("x2", px);
      Q.cross.setAttribute("visibility", px >= Q.G.L && px <= Q.G.L + Q.G.pw ? "visible" : "hidden");
    });
    var tip = P.tip;
    while (tip.firstChild) tip.removeChild(tip.firstChild);
    html("div", "qf-tip-x", tip, P.p.xl + ": " + fmtVal(x));
    P.p.s.forEach(function (s) {
      if (self.isHidden(s)) return;
      var best = null;
      s.segs.forEach(function (seg) {
        if (!seg.mono || seg.x.length === 0 || x < seg.x[0] || x > seg.x[seg.x.length - 1]) return;
        var k = Math.min(seg.x.length - 1, lower(seg.x, x));
        if (k > 0 && x - seg.x[k - 1] < seg.x[k] - x) k--;
        best = seg.y[k];
      });
      if (best === null) return;
      var row = html("div", "qf-tip-row", tip);
      var sw = html("span", "qf-sw", row);
      sw.style.background = s.c;
      var label = s.i >= 0 ? self.data.legend[s.i].l : "";
      html("span", "", row, (label ? label + ": " : "") + fmtVal(best));
    });
    var right = P.X(x) > P.W / 2;
    tip.style.left = right ? "" : (100 * (P.X(x) + 10) / P.W) + "%";
    tip.style.right = right ? (100 * (P.W - P.X(x) + 10) / P.W) + "%" : "";
    tip.hidden = false;
  };

  Chart.prototype.unhover = function (P) {
    this.linked(P).forEach(function (Q) { if (Q.cross) Q.cross.setAttribute("visibility", "hidden"); });
    P.tip.hidden = true;
  };

  Chart.prototype.events = function (P) {
    var self = this, drag = null;
    var g = P.svg;
    g.addEventListener("pointerdown", function (ev) {
      if (ev.target !== P.hit || ev.button !== 0) return;
      var at = local(P, ev);
      drag = { mode: ev.shiftKey ? "pan" : "brush", px: at.x, x: P.inv(at.x), v0: P.v0, v1: P.v1 };
      g.setPointerCapture(ev.pointerId);
      ev.preventDefault();
    });
    g.addEventListener("pointermove", function (ev) {
      var at = local(P, ev);
      if (!drag) {
        if (ev.target === P.hit) self.hover(P, P.inv(at.x)); else self.unhover(P);
        return;
      }
      if (drag.mode === "pan") {
        var dx = (at.x - drag.px) * (drag.v1 - drag.v0) / P.G.pw;
        self.setView(P, drag.v0 - dx, drag.v1 - dx);
      } else {
        var a = Math.max(P.G.L, Math.min(drag.px, at.x));
        var b = Math.min(P.G.L + P.G.pw, Math.max(drag.px, at.x));
        P.brush.setAttribute("x", a);
        P.brush.setAttribute("width", Math.max(0, b - a));
        P.brush.setAttribute("visibility", "visible");
      }
    });
    g.addEventListener("pointerup", function (ev) {
      if (!drag) return;
      var d = drag;
      drag = null;
      if (d.mode === "brush") {
        var at = local(P, ev);
        P.brush.setAttribute("visibility", "hidden");
        if (Math.abs(at.x - d.px) > 4) {
          var x1 = P.inv(at.x);
          self.setView(P, Math.min(d.x, x1), Math.max(d.x, x1));
        }
      }
    });
    g.addEventListener("pointerleave", function () { if (!drag) self.unhover(P); });
    g.addEventListener("dblclick", function () {
      self.linked(P).forEach(function (Q) { Q.v0 = Q.home[0]; Q.v1 = Q.home[1]; });
      self.redraw();
    });
    g.addEventListener("wheel", function (ev) {
      if (!ev.ctrlKey || ev.target !== P.hit) return;
      ev.preventDefault();
      var x = P.inv(local(P, ev).x), f = ev.deltaY > 0 ? 1.25 : 0.8;
      self.setView(P, x - (x - P.v0) * f, x + (P.v1 - x) * f);
    }, { passive: false });
  };

  function countLines(ch, li) {
    var n = 0;
    ch.panels.forEach(function (P) {
      n += P.svg.querySelectorAll('.qf-line[data-li="' + li + '"]').length;
    });
    return n;
  }

  /* #selftest: exercise legend toggle, zoom and read-out; record results. */
  function selftest(charts) {
    var results = charts.map(function (ch) {
      var r = { legend: ch.keys.length };
      var first = ch.data.legend.findIndex(function (e) { return e.d !== "ref"; });
      if (first >= 0) {
        r.before = countLines(ch, first);
        ch.keys[first].click();
        r.after = countLines(ch, first);
        r.pressed = ch.keys[first].getAttribute("aria-pressed");
        ch.keys[first].click();
        r.restored = countLines(ch, first);
      }
      var P = ch.panels[0], span = P.home[1] - P.home[0];
      ch.setView(P, P.home[0], P.home[0] + span / 4);
      r.zoomLinked = ch.linked(P).every(function (Q) { return Math.abs(Q.v1 - Q.v0 - span / 4) < 1e-9 * span; });
      ch.hover(P, P.home[0] + span / 8);
      r.readout = P.tip.textContent;
      ch.unhover(P);
      ch.reset();
      r.ok = first >= 0 && r.before > 0 && r.after === 0 && r.restored === r.before &&
        r.pressed === "false" && r.zoomLinked && /\d/.test(r.readout);
      return r;
    });
    var pre = document.getElementById("qf-selftest") || html("pre", "qf-selftest", document.body);
    pre.id = "qf-selftest";
    pre.textContent = JSON.stringify({
      ok: results.length > 0 && results.every(function (r) { return r.ok; }),
      figures: results.length,
      results: results
    });
  }

  function start() {
    var charts = [];
    try {
      var figs = document.querySelectorAll("figure.qf");
      for (var i = 0; i < figs.length; i++) {
        var node = figs[i].querySelector("script.qf-data");
        if (node) charts.push(new Chart(figs[i], JSON.parse(node.textContent), i + 1));
      }
      var panels = 0, empty = 0;
      charts.forEach(function (ch) {
        ch.panels.forEach(function (P) {
          panels++;
          if (!P.svg.querySelector(".qf-line")) empty++;
        });
      });
      if (location.hash === "#selftest") selftest(charts);
      if (!errors.length) {
        root.setAttribute("data-qf-status", "ok figures=" + charts.length + " panels=" + panels + " empty=" + empty);
      }
    } catch (e) {
      errors.push(String(e && e.stack || e));
      root.setAttribute("data-qf-status", "error: " + errors.join("; "));
    }
  }
  start();
})();
