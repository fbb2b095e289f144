// locomo's plan viewer: draws one view document (embedded as JSON in this page) with plain SVG.
// No libraries, nothing fetched. The document's format is described in toolkit/view/document.py.
(function () {
  "use strict";
  var SVG = "http://www.w3.org/2000/svg";
  // Page-only colours; the level's, paths', feet's and events' come with the document (its palette).
  var C = { event: "#c62828", band: "#cfe0f3", budget: "#c62828", character: "#263238" };
  var EVENT_COLOURS = {};
  var DOC = JSON.parse(document.getElementById("locomo-data").textContent);
  if (DOC.palette) {  // the pictures' colours, from toolkit/view/roles.py
    Object.keys(DOC.palette.colours).forEach(function (k) { C[k] = DOC.palette.colours[k]; });
    Object.keys(DOC.palette.events).forEach(function (k) { EVENT_COLOURS[k] = DOC.palette.events[k]; });
  }

  function el(name, attrs, parent, ns) {
    var e = ns === false ? document.createElement(name) : document.createElementNS(SVG, name);
    if (attrs) { for (var k in attrs) { if (attrs[k] !== undefined && attrs[k] !== null) e.setAttribute(k, attrs[k]); } }
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(name, attrs, parent, text) {
    var e = el(name, attrs, parent, false);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined) return "–";
    if (typeof v === "number") {
      if (!isFinite(v)) return String(v);
      var d = digits === undefined ? (Math.abs(v) >= 100 ? 1 : Math.abs(v) >= 10 ? 2 : 3) : digits;
      var s = v.toFixed(d);
      if (s.indexOf(".") >= 0) s = s.replace(/0+$/, "").replace(/\.$/, "");
      return s === "-0" ? "0" : s;
    }
    if (Array.isArray(v)) return v.map(function (x) { return fmt(x, digits); }).join(", ");
    if (typeof v === "object") return Object.keys(v).map(function (k) { return k + " " + fmt(v[k]); }).join(", ");
    return String(v);
  }
  function clear(node) { while (node.firstChild) node.removeChild(node.firstChild); }
  function fresh(id) {  // the element emptied and without the listeners of a page drawn before
    var old = document.getElementById(id), copy = old.cloneNode(false);
    old.parentNode.replaceChild(copy, old);
    return copy;
  }

  // ---------------------------------------------------------------- page skeleton
  function skeleton() {
    document.body.innerHTML = "";
    var header = html("header", null, document.body);
    html("h1", { id: "title" }, header);
    html("div", { id: "source", "class": "source" }, header);
    html("div", { id: "summary", "class": "chips" }, header);
    var body = html("div", { id: "body" }, document.body);
    html("nav", { id: "scenarios", hidden: "" }, body);
    var stage = html("div", { id: "stage" }, body);
    var top = html("div", { id: "top" }, stage);
    var wrap = html("div", { id: "map-wrap" }, top);
    el("svg", { id: "map", role: "img", "aria-label": "level and paths" }, wrap);
    html("div", { id: "map-hint" }, wrap, "map: wheel zooms, drag pans, double-click shows the whole level · timeline: wheel zooms time, double-click shows the whole run");
    var aside = html("aside", null, top);
    html("h2", null, aside, "legend");
    html("div", { id: "legend", "class": "legend" }, aside);
    html("h2", { id: "details-title" }, aside, "selected");
    html("div", { id: "details" }, aside);
    html("h2", { id: "agents-title", hidden: "" }, aside, "agents");
    html("div", { id: "agents", hidden: "" }, aside);
    var bottom = html("div", { id: "bottom" }, stage);
    var controls = html("div", { id: "controls" }, bottom);
    html("button", { id: "step-back", title: "one frame back (←)" }, controls, "◀︎|");
    html("button", { id: "play", title: "play / pause (space)" }, controls, "▶︎ play");
    html("button", { id: "step-fwd", title: "one frame on (→)" }, controls, "|▶︎");
    var rate = html("select", { id: "rate", title: "playback speed" }, controls);
    [0.25, 0.5, 1, 2, 4].forEach(function (r) {
      var o = html("option", { value: String(r) }, rate, r + "×");
      if (r === 1) o.selected = true;
    });
    html("input", { id: "scrub", type: "range", min: "0", max: "0", step: "1", value: "0",
      "aria-label": "time" }, controls);
    html("span", { id: "time" }, controls);
    html("div", { id: "readout" }, bottom);
    var tw = html("div", { id: "timeline-wrap" }, bottom);
    el("svg", { id: "timeline" }, tw);
  }

  function summary(doc) {
    document.getElementById("title").textContent = doc.title;
    var box = document.getElementById("summary");
    clear(box);
    var s = doc.summary || {};
    Object.keys(s).forEach(function (k) {
      var chip = html("span", { "class": "chip" }, box, k.replace(/_/g, " ") + " ");
      html("b", null, chip, fmt(s[k]));
    });
  }

  function legend(items) {
    var box = document.getElementById("legend");
    clear(box);
    items.forEach(function (it) {
      var row = html("div", null, box);
      var sw = html("span", { "class": "sw " + (it.shape || "") }, row);
      sw.style.background = it.colour;
      if (it.dashed) { sw.style.background = "repeating-linear-gradient(90deg," + it.colour + " 0 4px,transparent 4px 7px)"; }
      if (it.border) sw.style.border = "1px solid " + it.border;
      html("span", null, row, it.label);
    });
  }

  // ---------------------------------------------------------------- the map
  function MapView(doc) {
    var svg = fresh("map");
    var lv = doc.level, b = lv.bounds, flip = !lv.flip_y;
    var span = Math.max(b[2] - b[0], b[3] - b[1], 1e-6);
    this.unit = span / 400;  // about one screen pixel at fit
    function Y(y) { return flip ? -y : y; }
    this.Y = Y;
    var m = 0.04 * span;
    var y0 = flip ? -b[3] : b[1], y1 = flip ? -b[1] : b[3];
    this.fit = [b[0] - m, y0 - m, b[2] - b[0] + 2 * m, y1 - y0 + 2 * m];
    this.view = this.fit.slice();
    this.svg = svg;
    // no polygons (a scenario kept without its level): nothing to tell apart, so no "not walkable" grey
    el("rect", { x: this.fit[0], y: this.fit[1], width: this.fit[2], height: this.fit[3],
      fill: lv.polygons.length ? C.blocked : C.walkable }, svg);
    var root = el("g", null, svg);
    this.root = root;
    function polyPath(indices) {
      var d = [];
      indices.forEach(function (i) {
        var p = lv.polygons[i];
        if (!p || p.length < 6) return;
        d.push("M" + p[0] + " " + Y(p[1]));
        for (var k = 2; k < p.length; k += 2) d.push("L" + p[k] + " " + Y(p[k + 1]));
        d.push("Z");
      });
      return d.join("");
    }
    var all = lv.polygons.map(function (_, i) { return i; });
    el("path", { d: polyPath(all), fill: C.walkable, stroke: C.walkEdge, "stroke-width": 0.6,
      "vector-effect": "non-scaling-stroke" }, root);
    if (lv.corridor_polygons.length) {  // the level searched: shrunk by the clearance, so its own polygons
      var dc = [];
      lv.corridor_polygons.forEach(function (p) {
        if (p.length < 6) return;
        dc.push("M" + p[0] + " " + Y(p[1]));
        for (var k = 2; k < p.length; k += 2) dc.push("L" + p[k] + " " + Y(p[k + 1]));
        dc.push("Z");
      });
      el("path", { d: dc.join(""), fill: C.corridor, stroke: C.corridorEdge, "stroke-width": 0.6,
        "vector-effect": "non-scaling-stroke" }, root);
    }
    if (lv.limit.length) {  // the centre's limit: the character's radius from the walls, dashed
      el("path", { d: lv.limit.map(function (w) { return "M" + w[0] + " " + Y(w[1]) + "L" + w[2] + " " + Y(w[3]); })
        .join(""), fill: "none", stroke: C.limit, "stroke-width": 0.9, "stroke-dasharray": "4 3",
        "vector-effect": "non-scaling-stroke" }, root);
    }
    var flagged = Object.keys(lv.flags).map(Number);
    if (flagged.length) {
      el("path", { d: polyPath(flagged), fill: C.flagged, "fill-opacity": 0.85, stroke: C.flagEdge,
        "stroke-width": 1, "vector-effect": "non-scaling-stroke" }, root);
    }
    this.overlay = el("g", null, svg);
    var self = this;
    flagged.forEach(function (i) {
      var p = lv.polygons[i], cx = 0, cy = 0, n = p.length / 2;
      for (var k = 0; k < p.length; k += 2) { cx += p[k] / n; cy += p[k + 1] / n; }
      self.label(cx, cy, lv.flags[i].join(", "), "#e65100");
    });
    this.apply();
    this.interact();
  }
  MapView.prototype.focus = function (points) {  // start on the paths' area; double-click shows the level
    if (!points.length) return;
    var Y = this.Y, xs = points.map(function (p) { return p[0]; }), ys = points.map(function (p) { return Y(p[1]); });
    var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs), y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
    var m = Math.max(4, 0.2 * Math.max(x1 - x0, y1 - y0));
    var v = [Math.max(this.fit[0], x0 - m), Math.max(this.fit[1], y0 - m)];
    v.push(Math.min(this.fit[0] + this.fit[2], x1 + m) - v[0], Math.min(this.fit[1] + this.fit[3], y1 + m) - v[1]);
    if (v[2] > 0 && v[3] > 0) { this.view = v; this.apply(); }
  };
  MapView.prototype.apply = function () {
    this.svg.setAttribute("viewBox", this.view.join(" "));
    // world units per screen pixel: the viewBox is fitted (aspect kept) into the element
    var px = Math.max(this.view[2] / Math.max(1, this.svg.clientWidth || 800),
                      this.view[3] / Math.max(1, this.svg.clientHeight || 500));
    this.px = px;
    var labels = Array.prototype.slice.call(this.svg.querySelectorAll("text.maplabel"));
    for (var i = 0; i < labels.length; i++) { labels[i].setAttribute("font-size", 11 * px); labels[i].removeAttribute("visibility"); }
    // No overprinting: labels claim space in priority order; one that would overlap a shown one hides.
    labels.sort(function (a, b) { return Number(a.getAttribute("data-priority") || 0) - Number(b.getAttribute("data-priority") || 0); });
    var shown = [];
    labels.forEach(function (t) {
      var bb;
      try { bb = t.getBBox(); } catch (e) { return; }
      var pad = 2 * px;
      var box = [bb.x - pad, bb.y - pad, bb.x + bb.width + pad, bb.y + bb.height + pad];
      for (var k = 0; k < shown.length; k++) {
        var o = shown[k];
        if (box[0] < o[2] && o[0] < box[2] && box[1] < o[3] && o[1] < box[3]) { t.setAttribute("visibility", "hidden"); return; }
      }
      shown.push(box);
    });
    var scaled = this.svg.querySelectorAll("[data-r-px]");
    for (var j = 0; j < scaled.length; j++) scaled[j].setAttribute("r", scaled[j].getAttribute("data-r-px") * px);
  };
  MapView.prototype.label = function (x, y, text, colour, priority) {
    var t = el("text", { x: x, y: this.Y(y), "class": "maplabel", fill: colour || "#37474f", "data-priority": priority || 0,
      "text-anchor": "middle", "paint-order": "stroke", stroke: "#fff", "stroke-width": 3,
      "vector-effect": "non-scaling-stroke", "pointer-events": "none" }, this.overlay);
    t.textContent = text;
    return t;
  };
  MapView.prototype.line = function (points, colour, width, opts) {
    opts = opts || {};
    var Y = this.Y;
    var d = points.map(function (p, i) { return (i ? "L" : "M") + p[0] + " " + Y(p[1]); }).join("");
    return el("path", { d: d, fill: "none", stroke: colour, "stroke-width": width, "stroke-linecap": opts.cap || "round",
      "stroke-linejoin": "round", "stroke-dasharray": opts.dash, "stroke-opacity": opts.opacity,
      "vector-effect": "non-scaling-stroke", "class": opts.cls }, opts.parent || this.root);
  };
  MapView.prototype.dot = function (x, y, rpx, colour, opts) {
    opts = opts || {};
    return el("circle", { cx: x, cy: this.Y(y), r: rpx * (this.px || this.unit), "data-r-px": rpx, fill: colour,
      stroke: opts.stroke, "stroke-width": opts.stroke ? 1.5 : undefined, "vector-effect": "non-scaling-stroke" },
      opts.parent || this.overlay);
  };
  MapView.prototype.interact = function () {
    var self = this, svg = this.svg, drag = null;
    function toWorld(ev) {
      var r = svg.getBoundingClientRect();
      var sx = self.view[2] / r.width, sy = self.view[3] / r.height, s = Math.max(sx, sy);
      var ox = self.view[0] - (r.width * s - self.view[2]) / 2, oy = self.view[1] - (r.height * s - self.view[3]) / 2;
      return [ox + (ev.clientX - r.left) * s, oy + (ev.clientY - r.top) * s, s];
    }
    svg.addEventListener("wheel", function (ev) {
      ev.preventDefault();
      var w = toWorld(ev), f = ev.deltaY > 0 ? 1.2 : 1 / 1.2, v = self.view;
      self.view = [w[0] - (w[0] - v[0]) * f, w[1] - (w[1] - v[1]) * f, v[2] * f, v[3] * f];
      self.apply();
    }, { passive: false });
    svg.addEventListener("pointerdown", function (ev) {
      if (ev.button !== 0) return;
      drag = { x: ev.clientX, y: ev.clientY, v: self.view.slice(), s: toWorld(ev)[2], id: ev.pointerId };
    });
    svg.addEventListener("pointermove", function (ev) {
      if (!drag) return;
      var dx = ev.clientX - drag.x, dy = ev.clientY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) < 3 && !svg.classList.contains("dragging")) return;
      if (!svg.classList.contains("dragging")) { svg.classList.add("dragging"); svg.setPointerCapture(drag.id); }
      self.view = [drag.v[0] - dx * drag.s, drag.v[1] - dy * drag.s, drag.v[2], drag.v[3]];
      self.apply();
    });
    function end() { drag = null; svg.classList.remove("dragging"); }
    svg.addEventListener("pointerup", end);
    svg.addEventListener("pointercancel", end);
    svg.addEventListener("dblclick", function () { self.view = self.fit.slice(); self.apply(); });
    window.onresize = function () { self.apply(); };
  };

  // ---------------------------------------------------------------- time control
  function Clock(count, dt, onFrame) {
    var self = this;
    this.count = count; this.dt = dt; this.frame = 0; this.playing = false; this.onFrame = onFrame;
    var scrub = document.getElementById("scrub");
    scrub.max = String(Math.max(0, count - 1));
    scrub.value = "0";
    scrub.oninput = function () { self.pause(); self.seek(Number(scrub.value)); };
    var play = document.getElementById("play");
    play.onclick = function () { if (self.playing) self.pause(); else self.play(); };
    document.getElementById("step-back").onclick = function () { self.pause(); self.seek(self.frame - 1); };
    document.getElementById("step-fwd").onclick = function () { self.pause(); self.seek(self.frame + 1); };
    document.onkeydown = function (ev) {
      if (ev.target && (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT")) return;
      if (ev.key === " ") { ev.preventDefault(); play.onclick(); }
      else if (ev.key === "ArrowLeft") { self.pause(); self.seek(self.frame - 1); }
      else if (ev.key === "ArrowRight") { self.pause(); self.seek(self.frame + 1); }
    };
  }
  Clock.prototype.seek = function (f) {
    this.frame = Math.max(0, Math.min(this.count - 1, Math.round(f)));
    document.getElementById("scrub").value = String(this.frame);
    this.onFrame(this.frame);
  };
  Clock.prototype.play = function () {
    var self = this;
    if (this.frame >= this.count - 1) this.seek(0);
    this.playing = true;
    document.getElementById("play").textContent = "❚❚ pause";
    var last = null, carry = 0;
    function tick(now) {
      if (!self.playing) return;
      if (last !== null) {
        carry += (now - last) / 1000 * Number(document.getElementById("rate").value);
        var n = Math.floor(carry / self.dt);
        if (n > 0) { carry -= n * self.dt; self.seek(self.frame + n); }
      }
      last = now;
      if (self.frame >= self.count - 1) { self.pause(); return; }
      requestAnimationFrame(tick);
    }
    requestAnimationFrame(tick);
  };
  Clock.prototype.pause = function () {
    this.playing = false;
    document.getElementById("play").textContent = "▶︎ play";
  };

  // ---------------------------------------------------------------- timeline lanes
  function Timeline(duration, lanes, onSeek) {
    this.svg = fresh("timeline");
    this.duration = Math.max(duration, 1e-6);
    this.view = [0, this.duration];
    this.lanes = lanes;
    this.left = 92; this.right = 14;
    this.now = 0;
    var self = this, svg = this.svg, dragging = false;
    this.render();
    function timeAt(ev) {
      var r = svg.getBoundingClientRect();
      var u = (ev.clientX - r.left - self.left) / (self.width - self.left - self.right);
      return self.view[0] + u * (self.view[1] - self.view[0]);
    }
    svg.addEventListener("pointerdown", function (ev) {
      if (ev.target.closest && ev.target.closest(".clip")) return;
      dragging = true; svg.setPointerCapture(ev.pointerId);
      onSeek(Math.max(0, Math.min(self.duration, timeAt(ev))));
    });
    svg.addEventListener("pointermove", function (ev) {
      if (dragging) onSeek(Math.max(0, Math.min(self.duration, timeAt(ev))));
    });
    svg.addEventListener("pointerup", function () { dragging = false; });
    svg.addEventListener("pointercancel", function () { dragging = false; });
    // wheel: zoom time around the pointer; double-click: the whole run
    svg.addEventListener("wheel", function (ev) {
      ev.preventDefault();
      var t = timeAt(ev), f = ev.deltaY > 0 ? 1.25 : 1 / 1.25, v = self.view;
      var span = Math.max(0.5, Math.min(self.duration, (v[1] - v[0]) * f));
      var a = t - (t - v[0]) * span / (v[1] - v[0]);
      a = Math.max(0, Math.min(self.duration - span, a));
      self.view = [a, a + span];
      self.render();
    }, { passive: false });
    svg.addEventListener("dblclick", function () { self.view = [0, self.duration]; self.render(); });
  }
  Timeline.prototype.render = function () {
    var self = this, svg = this.svg;
    clear(svg);
    this.width = Math.max(400, svg.clientWidth || document.body.clientWidth || 1000);
    svg.setAttribute("width", this.width);
    var defs = el("defs", null, svg);
    var clip = el("clipPath", { id: "lane-clip" }, defs);
    el("rect", { x: this.left, y: -2, width: this.width - this.left - this.right, height: 400 }, clip);
    var y = 18;
    this.axis = el("g", { "class": "axis" }, svg);
    this.lanes.forEach(function (lane) {
      var g = el("g", { "class": "lane", "data-lane": lane.name, transform: "translate(0," + y + ")" }, svg);
      var bg = el("rect", { x: self.left, y: 0, width: self.width - self.left - self.right, height: lane.height,
        fill: lane.background || "#f5f7f9" }, g);
      var label = el("text", { x: 6, y: lane.height / 2 + 4, "class": "lane-label" }, g);
      label.textContent = lane.name;
      // a lane may need more height than it was given (its labels in rows): draw returns the height it used
      var used = lane.draw(el("g", { "clip-path": "url(#lane-clip)" }, g), self, lane.height);
      var h = Math.max(lane.height, used || 0);
      bg.setAttribute("height", h); label.setAttribute("y", h / 2 + 4);
      y += h + 4;
    });
    this.height = y + 2;
    svg.setAttribute("height", this.height);
    this.drawAxis();
    this.head = el("line", { x1: 0, x2: 0, y1: 14, y2: this.height, stroke: "#263238", "stroke-width": 1.5,
      "pointer-events": "none" }, svg);
    this.setTime(this.now);
  };
  Timeline.prototype.x = function (t) {
    return this.left + (t - this.view[0]) / (this.view[1] - this.view[0]) * (this.width - this.left - this.right);
  };
  Timeline.prototype.drawAxis = function () {
    var d = this.view[1] - this.view[0], steps = [0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 30, 60, 120, 300, 600];
    var step = steps[steps.length - 1];
    for (var i = 0; i < steps.length; i++) { if (d / steps[i] <= 12) { step = steps[i]; break; } }
    for (var t = Math.ceil(this.view[0] / step - 1e-9) * step; t <= this.view[1] + 1e-9; t += step) {
      var x = this.x(t);
      el("line", { x1: x, x2: x, y1: 12, y2: this.height, stroke: "#e1e6eb" }, this.axis);
      var lab = el("text", { x: x, y: 10, "text-anchor": "middle" }, this.axis);
      lab.textContent = fmt(t, step < 0.1 ? 2 : step < 1 ? 1 : 0) + " s";
    }
  };
  Timeline.prototype.setTime = function (t) {
    this.now = t;
    var x = Math.max(this.left, Math.min(this.width - this.right, this.x(t)));
    this.head.setAttribute("x1", x); this.head.setAttribute("x2", x);
  };

  function runs(values, times, dt) {
    var out = [], start = null;
    for (var i = 0; i < values.length; i++) {
      if (values[i] && start === null) start = i;
      if ((!values[i] || i === values.length - 1) && start !== null) {
        var end = values[i] ? i : i - 1;
        out.push([times[start] - dt, times[end]]);
        start = null;
      }
    }
    return out;
  }

  function seriesLane(name, key, frames, actions, limitKey) {
    var lo = Infinity, hi = -Infinity;
    frames[key].forEach(function (v) { lo = Math.min(lo, v); hi = Math.max(hi, v); });
    actions.forEach(function (a) {
      if (a.limits) { lo = Math.min(lo, a.limits[limitKey][0]); hi = Math.max(hi, a.limits[limitKey][1]); }
    });
    if (!isFinite(lo)) { lo = 0.9; hi = 1.1; }
    var pad = Math.max(0.02, (hi - lo) * 0.12);
    lo -= pad; hi += pad;
    return { name: name, height: 40, draw: function (g, tl, h) {
      function Y(v) { return h - (v - lo) / (hi - lo) * h; }
      actions.forEach(function (a) {
        if (!a.limits || a.t1 <= a.t0) return;
        var b = a.limits[limitKey];
        el("rect", { x: tl.x(a.t0), width: Math.max(0.5, tl.x(a.t1) - tl.x(a.t0)), y: Y(b[1]),
          height: Math.max(0.5, Y(b[0]) - Y(b[1])), fill: C.band, "fill-opacity": 0.9 }, g);
      });
      el("line", { x1: tl.x(0), x2: tl.x(tl.duration), y1: Y(1), y2: Y(1), stroke: "#9aa7b3",
        "stroke-dasharray": "3 3" }, g);
      var step = Math.max(1, Math.floor(frames.t.length / 2000));
      var pts = [];
      for (var i = 0; i < frames.t.length; i += step) pts.push(tl.x(frames.t[i]).toFixed(1) + "," + Y(frames[key][i]).toFixed(1));
      el("polyline", { points: pts.join(" "), fill: "none", stroke: "#263238", "stroke-width": 1.2 }, g);
      var t1 = el("text", { x: tl.width - tl.right - 2, y: 10, "text-anchor": "end", "class": "lane-label" }, g);
      t1.textContent = "shaded: declared limits · axis " + fmt(lo, 2) + "–" + fmt(hi, 2);
    } };
  }

  // ---------------------------------------------------------------- plan and simulation pages
  function timelinePage(doc) {
    var tl = doc.timeline, fr = tl.frames, acts = tl.actions, map = new MapView(doc);
    var roles = tl.roles, selected = null;
    document.getElementById("source").textContent = tl.source === "planned"
      ? "planned timeline: the actions laid end to end at their planned durations (not a simulation); " +
        "feet: a plan fixes only the foot each stop and turn starts on and each start leaves on (▼)"
      : "simulated: every frame the executor played";
    // map layers, bottom to top
    if (doc.path.funnel.length) map.line(doc.path.funnel, C.funnel, 1, { dash: "4 3" });
    var actionLines = acts.map(function (a) {
      if (a.start[0] === a.end[0] && a.start[1] === a.end[1]) return null;
      var line = map.line([a.start, a.end], roles[a.role], 7, { opacity: 0.55, cap: "butt", cls: "action" });
      line.setAttribute("data-index", a.index);
      line.addEventListener("click", function () { select(a.index); });
      var t = el("title", null, line); t.textContent = a.clip + " (" + a.role + ")";
      return line;
    });
    map.line(doc.path.planned, C.planned, 1.6);
    if (doc.path.replanned.length) map.line(doc.path.replanned, C.planned, 1.2, { dash: "5 3" });
    if (tl.source === "simulated" && fr.x.length) {
      var ex = fr.x.map(function (x, i) { return [x, fr.y[i]]; });
      map.line(ex, C.executed, 1.6);
    }
    tl.obstacles.forEach(function (o) {
      el("circle", { cx: o[0], cy: map.Y(o[1]), r: o[2], fill: C.obstacle, "fill-opacity": 0.55 }, map.root);
    });
    var pts = doc.path.planned;
    if (pts.length) {
      map.dot(pts[0][0], pts[0][1], 5, C.start, { stroke: "#fff" });
      map.dot(pts[pts.length - 1][0], pts[pts.length - 1][1], 6, C.goal, { stroke: "#fff" });
    }
    tl.events.forEach(function (e) {
      var i = frameAt(e.t);
      if (i === null || e.event === "warning") return;
      map.dot(fr.x[i], fr.y[i], 4, EVENT_COLOURS[e.event] || C.event, { stroke: "#fff" });
    });
    // clip names on the map, one per action long enough to carry it
    acts.forEach(function (a) {
      var rank = { stop: 1, turn: 2, start: 3, "fail-safe": 1, extra: 2, gait: 9 }[a.role] || 5;
      map.label((a.start[0] + a.end[0]) / 2, (a.start[1] + a.end[1]) / 2, a.clip, tl.role_labels[a.role], rank);
    });
    var ch = el("g", { id: "character" }, map.overlay);
    var disc = el("circle", { cx: 0, cy: 0, r: tl.body_radius, fill: C.character, "fill-opacity": 0.25,
      stroke: C.character, "stroke-width": 1.5, "vector-effect": "non-scaling-stroke" }, ch);
    var face = el("line", { x1: 0, y1: 0, x2: tl.body_radius * 2, y2: 0, stroke: C.character, "stroke-width": 2.5,
      "vector-effect": "non-scaling-stroke" }, ch);
    void disc; void face;
    map.focus(doc.path.planned.concat(doc.path.replanned, acts.map(function (a) { return a.end; })));
    map.apply();

    var used = {};
    acts.forEach(function (a) { used[a.role] = true; });
    var items = [
      { label: "planned path", colour: C.planned, shape: "line" },
      { label: tl.source === "simulated" ? "executed root path" : "", colour: C.executed, shape: "line" },
      { label: "re-planned path", colour: C.planned, shape: "line", dashed: true, skip: !doc.path.replanned.length },
      { label: "funnel path", colour: C.funnel, shape: "line", dashed: true, skip: !doc.path.funnel.length },
      { label: "walkable", colour: C.walkable, border: "#90a4ae" },
      { label: "corridor", colour: C.corridor, border: C.corridorEdge },
      { label: "not walkable", colour: C.blocked },
      { label: "centre's limit (" + doc.level.limit_radius + " m from walls)", colour: C.limit, shape: "line",
        dashed: true, skip: !doc.level.limit.length },
      { label: "flagged area", colour: C.flagged, border: C.flagEdge, skip: !Object.keys(doc.level.flags).length },
      { label: "character (disc, facing)", colour: C.character, shape: "disc" },
      { label: "start", colour: C.start, shape: "disc" }, { label: "goal", colour: C.goal, shape: "disc" }
    ].filter(function (it) { return it.label && !it.skip; });
    if (tl.obstacles.length) items.push({ label: "obstacle", colour: C.obstacle, shape: "disc" });
    Object.keys(roles).forEach(function (r) { if (used[r]) items.push({ label: "clip: " + r, colour: roles[r] }); });
    legend(items);

    function frameAt(t) {
      var n = fr.t.length;
      if (!n) return null;
      var lo = 0, hi = n - 1;
      while (lo < hi) { var mid = (lo + hi) >> 1; if (fr.t[mid] < t - 1e-9) lo = mid + 1; else hi = mid; }
      return lo;
    }

    // timeline lanes
    var dt = fr.t.length > 1 ? fr.t[1] - fr.t[0] : 1 / 60;
    var lanes = [];
    lanes.push({ name: "segments", height: 16, draw: function (g, t, h) {
      tl.segments.forEach(function (s, k) {
        var members = s.actions.map(function (i) { return acts[i]; }).filter(Boolean);
        if (!members.length) return;
        var t0 = members[0].t0, t1 = members[members.length - 1].t1;
        el("rect", { x: t.x(t0), width: Math.max(1, t.x(t1) - t.x(t0)), y: 1, height: h - 2,
          fill: k % 2 ? "#e4e9ee" : "#d3dbe3" }, g);
        // The label fits its segment's run (as clip names do), the whole of it in the tooltip: a short
        // segment's label would otherwise run under the next one's.
        var full = (s.generation ? "re-plan " + s.generation + " · " : "") + "segment " + s.segment +
          (s.goal ? " · " + s.goal : "");
        var room = t.x(t1) - t.x(t0) - 5;
        var tip = el("title", null, g.lastChild); tip.textContent = full;
        if (room >= 12) {
          var lab = el("text", { x: t.x(t0) + 3, y: h - 4, "class": "segment-label", "data-segment": s.segment }, g);
          lab.textContent = full;
          // measured, not guessed: shorten until the rendered text fits its run
          for (var keep = full.length - 1; keep > 0 && lab.getComputedTextLength() > room; keep--) {
            lab.textContent = full.slice(0, keep) + "…";
          }
          if (lab.getComputedTextLength() > room) g.removeChild(lab);
        }
      });
    } });
    lanes.push({ name: "clips", height: 24, draw: function (g, t, h) {
      acts.forEach(function (a) {
        var cg = el("g", { "class": "clip", "data-index": a.index, "data-clip": a.clip }, g);
        var x0 = t.x(a.t0), w = Math.max(1.5, t.x(a.t1) - x0);
        el("rect", { x: x0, width: w, y: 1, height: h - 2, rx: 2, fill: roles[a.role] }, cg);
        var title = el("title", null, cg); title.textContent = a.clip + " · " + a.role + " · " + fmt(a.t0) + "–" + fmt(a.t1) + " s";
        var chars = Math.floor((w - 4) / 6);
        if (chars >= 3) {
          var name = a.clip.length > chars ? a.clip.slice(0, chars - 1) + "…" : a.clip;
          var txt = el("text", { x: x0 + 3, y: h / 2 + 4, "class": "clipname",
            fill: a.role === "gait" || a.role === "traversal" ? "#102a43" : "#fff" }, cg);
          txt.textContent = name;
        }
        cg.addEventListener("click", function (ev) { ev.stopPropagation(); select(a.index); });
      });
    } });
    ["left", "right"].forEach(function (foot) {
      lanes.push({ name: foot + " foot", height: 12, draw: function (g, t, h) {
        if (fr[foot].length) {
          runs(fr[foot], fr.t, dt).forEach(function (r) {
            el("rect", { x: t.x(r[0]), width: Math.max(0.8, t.x(r[1]) - t.x(r[0])), y: 2, height: h - 4,
              fill: C[foot] }, g);
          });
        }
        tl.foot_marks.forEach(function (m) {
          if (m.foot !== foot) return;
          var x = t.x(m.t);
          var tri = el("path", { d: "M" + (x - 4) + " 0L" + (x + 4) + " 0L" + x + " " + h + "Z", fill: "#102a43" }, g);
          var title = el("title", null, tri); title.textContent = m.what;
        });
      } });
    });
    lanes.push(seriesLane("speed scale", "speed_scale", fr, acts, "speed_scale"));
    lanes.push(seriesLane("playback rate", "playback_rate", fr, acts, "playback_rate"));
    lanes.push({ name: "corrections", height: 22, draw: function (g, t, h) {
      var marks = [];
      acts.forEach(function (a) {
        var parts = [];
        if (a.warp && (a.warp.m >= 0.005 || a.warp.deg >= 0.5)) parts.push("warp " + fmt(a.warp.m, 2) + " m " + fmt(a.warp.deg, 1) + "°");
        if (Math.abs(a.turn_warp_deg) >= 0.05) parts.push("turn warp " + fmt(a.turn_warp_deg, 1) + "°");
        if (Math.abs(a.start_correction_deg) >= 0.05) parts.push("start corr. " + fmt(a.start_correction_deg, 1) + "°");
        if (Math.abs(a.step_stretch - 1) >= 0.005) parts.push("stretch ×" + fmt(a.step_stretch, 3));
        if (parts.length) marks.push({ a: a, x: t.x(a.t0), w: Math.max(2, t.x(a.t1) - t.x(a.t0)), text: parts.join(", ") });
      });
      marks.forEach(function (m, k) {
        var mark = el("rect", { x: m.x, width: m.w, y: 3, height: h - 6, fill: "#ffe082", stroke: "#f9a825" }, g);
        var title = el("title", null, mark); title.textContent = m.a.clip + ": " + m.text;
        // the label may run on past its clip, up to the next mark
        var room = (k + 1 < marks.length ? marks[k + 1].x : t.width - t.right) - m.x - 4;
        var chars = Math.floor(room / 5.6);
        if (chars >= 4) {
          var txt = el("text", { x: m.x + 2, y: h / 2 + 4, "class": "clipname" }, g);
          txt.textContent = m.text.length > chars ? m.text.slice(0, chars - 1) + "…" : m.text;
        }
      });
      if (!marks.length) {
        var note = el("text", { x: t.left + 4, y: h / 2 + 4, "class": "lane-label" }, g);
        note.textContent = "no warps or corrections";
      }
    } });
    lanes.push({ name: "events", height: 22, draw: function (g, t, h) {
      // each event a line; its name in the first row where it overprints no other name (text measured
      // as drawn). Rows grow the lane up to EVENT_ROWS; a name with no room left is not written (its
      // line keeps the tooltip) and the lane says how many, so nothing is overprinted at any zoom.
      var ROW = 12, EVENT_ROWS = 4, rowsEnd = [], hidden = 0, lo = t.left, hi = t.width - t.right;
      var lines = el("g", null, g), names = el("g", null, g);  // names over every line, on a halo
      tl.events.forEach(function (e) {
        var x = t.x(e.t), colour = EVENT_COLOURS[e.event] || C.event;
        if (x < lo - 1 || x > hi + 1) return;
        var line = el("line", { x1: x, x2: x, y1: 0, y2: h, stroke: colour, "stroke-width": 2, "class": "event-line" }, lines);
        var lt = el("title", null, line); lt.textContent = fmt(e.t, 2) + " s: " + e.text;
        var txt = el("text", { x: x + 3, y: 10, "class": "event-name" }, names);
        txt.style.fill = colour;  // the stylesheet's text colour would win over an attribute
        txt.textContent = e.event.replace(/_/g, " ");
        var w = txt.getComputedTextLength(), row = 0;
        var x0 = x + 3 + w <= hi ? x + 3 : x - 3 - w;  // right of its line, or left of it at the end
        while (row < rowsEnd.length && rowsEnd[row] > x0) row++;
        if (row >= EVENT_ROWS || x0 < lo) { names.removeChild(txt); hidden++; return; }
        rowsEnd[row] = x0 + w + 4;
        txt.setAttribute("x", x0); txt.setAttribute("y", 10 + row * ROW);
        var title = el("title", null, txt); title.textContent = fmt(e.t, 2) + " s: " + e.text;
      });
      var used = Math.max(h, rowsEnd.length * ROW + 2, hidden ? 36 : 0);
      g.querySelectorAll("line.event-line").forEach(function (l) { l.setAttribute("y2", used); });
      if (hidden) {  // under the lane's name, outside the clipped lane
        var more = el("text", { x: 6, y: used / 2 + 15, "class": "lane-label event-hidden" }, g.parentNode);
        more.textContent = "+" + hidden + " unnamed";
        var mt = el("title", null, more);
        mt.textContent = hidden + " event name" + (hidden > 1 ? "s" : "") + " not written for want of room: " +
          "zoom in, or hover the lines";
      }
      if (!tl.events.length) {
        var note = el("text", { x: t.left + 4, y: h / 2 + 4, "class": "lane-label" }, g);
        note.textContent = "no re-plans, obstacles or fail-safes";
      }
      return used;
    } });

    var clock;
    var timeline = new Timeline(tl.duration, lanes, function (t) { clock.pause(); clock.seek(frameAt(t)); });
    var readout = document.getElementById("readout"), timeBox = document.getElementById("time");
    clock = new Clock(fr.t.length, dt, function (i) {
      var x = fr.x[i], y = fr.y[i], h = fr.heading[i], a = acts[fr.action[i]];
      var rot = map.Y(1) < 0 ? -h : h;
      ch.setAttribute("transform", "translate(" + x + "," + map.Y(y) + ") rotate(" + rot + ")");
      ch.setAttribute("data-x", x); ch.setAttribute("data-y", y);
      timeline.setTime(fr.t[i]);
      timeBox.textContent = fmt(fr.t[i], 2) + " / " + fmt(tl.duration, 2) + " s";
      var feet = fr.left.length ? (fr.left[i] ? "L" : "·") + (fr.right[i] ? "R" : "·") : "–";
      readout.textContent = (a ? a.clip + " (" + a.role + ", segment " + a.segment + ")" : "") +
        " · " + doc.level.axis_names[0] + " " + fmt(x, 2) + ", " + doc.level.axis_names[1] + " " +
        fmt(y, 2) + " · heading " + fmt(h, 1) + "° · speed scale " + fmt(fr.speed_scale[i], 3) +
        " · rate " + fmt(fr.playback_rate[i], 3) + " · feet " + feet;
    });
    clock.seek(0);

    function select(index) {
      var a = acts[index];
      selected = index;
      var nodes = document.querySelectorAll(".clip");
      for (var i = 0; i < nodes.length; i++) nodes[i].classList.toggle("selected", Number(nodes[i].getAttribute("data-index")) === index);
      actionLines.forEach(function (l) { if (l) l.classList.toggle("selected", Number(l.getAttribute("data-index")) === index); });
      details(a);
      clock.pause();
      clock.seek(frameAt(a.t0 + 1e-6));
    }
    function details(a) {
      var box = document.getElementById("details");
      clear(box);
      document.getElementById("details-title").textContent = "clip " + a.index + ": " + a.clip;
      var whyBox = html("div", null, box);
      var table = html("table", null, box);
      var rows = [["kind", a.kind], ["role", a.role], ["segment", a.segment], ["time", fmt(a.t0, 3) + " – " + fmt(a.t1, 3) + " s"],
        ["start", fmt(a.start)], ["end", fmt(a.end)], ["heading", fmt(a.heading_in, 1) + "° → " + fmt(a.heading_out, 1) + "°"],
        ["trigger at", fmt(a.trigger_at) + " m into the segment"], ["speed scale", fmt(a.speed_scale, 4)],
        ["playback rate", fmt(a.playback_rate, 4)], ["duration", fmt(a.duration, 3) + " s"], ["foot", a.foot || "–"],
        ["end kind", a.end_kind || "–"], ["turn warp", fmt(a.turn_warp_deg, 2) + "°"],
        ["start correction", fmt(a.start_correction_deg, 2) + "°"], ["step stretch", fmt(a.step_stretch, 4)]];
      if (a.warp) rows.push(["root warp", fmt(a.warp.m, 3) + " m, " + fmt(a.warp.deg, 2) + "°"]);
      if (a.limits) {
        rows.push(["limits (" + a.limits.gait + ")", "scale " + fmt(a.limits.speed_scale) + " · rate " +
          fmt(a.limits.playback_rate) + " · " + fmt(a.limits.rate_change_per_s) + "/s"]);
      }
      if (a.note) rows.push(["note", a.note]);
      rows.forEach(function (r) { var tr = html("tr", null, table); html("td", null, tr, r[0]); html("td", null, tr, String(r[1])); });
      var seg = tl.segments.filter(function (s) { return s.segment === a.segment && s.actions.indexOf(a.index) >= 0; })[0];
      var why = html("div", { "class": "why" }, whyBox);
      why.style.marginTop = "0"; why.style.marginBottom = "8px";
      html("h3", null, why, "why it won");
      if (!seg) {
        html("div", { "class": "note" }, why, "This clip was played outside the plan (for example an evasive clip); " +
          "the planner did not choose it.");
        return;
      }
      if (!seg.choice) {
        html("div", null, why, "segment " + seg.segment + " of re-plan " + seg.generation +
          (seg.goal ? " ends in: " + seg.goal : ""));
        html("div", { "class": "note" }, why, "This stack came from a re-plan during the simulation; the executor " +
          "keeps no record of its cost, so why it won cannot be shown.");
        return;
      }
      html("div", null, why, "segment " + seg.segment + " ends in: " + seg.goal + "; the stack's total cost " + fmt(seg.cost, 4));
      var ch = seg.choice;
      if (ch.terms) {
        var ru = ch.runner_up;
        html("div", { "class": "chosen" }, why, "chosen: " + ch.option + " (" + ch.options + " option" +
          (ch.options === 1 ? "" : "s") + " weighed)");
        html("div", { "class": "runner-up" }, why, ru ? "runner-up: " + ru.option : "runner-up: none (nothing else fits)");
        var oe = ch.other_end;
        if (oe && (!ru || oe.option !== ru.option)) {
          html("div", { "class": "other-end" }, why, "best other ending: " + oe.option + " · cost " + fmt(oe.cost, 3) +
            (Object.keys(oe.lookahead).length ? ", ranked " + fmt(oe.rank, 3) : ""));
        }
        var tt = html("table", { "class": "terms" }, why);
        var head = html("tr", null, tt); html("th", null, head, "term"); html("th", null, head, "chosen");
        if (ru) html("th", null, head, "runner-up");
        var termRow = function (name, mine, theirs, detail) {
          var tr = html("tr", { "data-term": name }, tt);
          var td = html("td", null, tr, name);
          if (detail) td.setAttribute("title", detail);
          html("td", { "class": "num" }, tr, mine === undefined ? "–" : fmt(mine, 3));
          if (ru) html("td", { "class": "num" }, tr, theirs === undefined ? "–" : fmt(theirs, 3));
        };
        var union = function (a, b) { return Object.keys(a).concat(Object.keys(b).filter(function (k) { return !(k in a); })); };
        var detailOf = function (k) { return (ch.detail && ch.detail[k]) || (ru && ru.detail && ru.detail[k]) || ""; };
        union(ch.terms, ru ? ru.terms : {}).forEach(function (k) {
          termRow(k, ch.terms[k], ru ? ru.terms[k] : undefined, detailOf(k));
        });
        var total = html("tr", { "class": "total" }, tt); html("td", null, total, "segment cost");
        html("td", { "class": "num" }, total, fmt(ch.cost, 3)); if (ru) html("td", { "class": "num" }, total, fmt(ru.cost, 3));
        var ahead = union(ch.lookahead, ru ? ru.lookahead : {});
        if (ahead.length) {
          ahead.forEach(function (k) { termRow(k, ch.lookahead[k], ru ? ru.lookahead[k] : undefined, detailOf(k)); });
          var rank = html("tr", { "class": "total" }, tt); html("td", null, rank, "ranked by (with the look-ahead)");
          html("td", { "class": "num" }, rank, fmt(ch.rank, 3)); if (ru) html("td", { "class": "num" }, rank, fmt(ru.rank, 3));
        }
        html("div", { "class": "note" }, why, (ahead.length ? "A gait's (start, end) pairs, and a moving character's " +
          "ends, are ranked with the look-ahead; the winners of different gaits, the step and stance changes by the " +
          "segment cost. " : "") + "Hover a term for its weight in costs.py.");
        (ch.not_offered || []).forEach(function (w) { html("div", { "class": "note not-offered" }, why, "not offered: " + w); });
      } else {
        html("div", { "class": "note" }, why, "This page was built without the planner's explanations; only the " +
          "winning stack's total cost is known.");
      }
      seg.warnings.forEach(function (w) { html("div", { "class": "note" }, why, "warning: " + w); });
    }
    var box = document.getElementById("details");
    clear(box);
    html("div", { "class": "empty" }, box, "Click a clip on the timeline or the map to see its fields and why it won.");
    window.locomoView = { kind: doc.kind, clock: clock, select: select, frames: fr.t.length,
      character: function () { return { x: Number(ch.getAttribute("data-x")), y: Number(ch.getAttribute("data-y")) }; } };
    void selected;
  }

  // ---------------------------------------------------------------- crowd page
  function crowdPage(doc) {
    var cr = doc.crowd, map = new MapView(doc), agents = cr.agents, n = cr.kept.length;
    document.getElementById("source").textContent = agents.length + " agents over " + cr.frames + " frames" +
      (cr.stride > 1 ? " (tracks keep every " + cr.stride + "th frame to keep the page small)" : "");
    function hue(k) { return agents[k].colour; }  // the document's colours, the picture's
    var tracks = agents.map(function (a) {
      var pts = [];
      for (var i = 0; i < a.track.length; i += 2) pts.push([a.track[i], a.track[i + 1]]);
      return map.line(pts, hue(a.id), 1, { opacity: 0.45 });
    });
    agents.forEach(function (a) {
      el("circle", { cx: a.start[0], cy: map.Y(a.start[1]), r: 3, "data-r-px": 3, fill: "#fff", stroke: hue(a.id),
        "stroke-width": 1.5, "vector-effect": "non-scaling-stroke" }, map.overlay);
      var s = 3.5;
      el("rect", { x: a.end[0], y: map.Y(a.end[1]), width: 1, height: 1, fill: hue(a.id), "class": "endmark",
        "data-s": s }, map.overlay);
    });
    var discs = agents.map(function (a) {
      return el("circle", { r: 0.35, fill: hue(a.id), stroke: "#fff", "stroke-width": 1, "vector-effect": "non-scaling-stroke" }, map.overlay);
    });
    var oldApply = map.apply;
    map.apply = function () {
      oldApply.call(map);
      var ends = map.svg.querySelectorAll(".endmark");
      for (var i = 0; i < ends.length; i++) {
        var s = 7 * map.px, a = agents[i];
        ends[i].setAttribute("x", a.end[0] - s / 2); ends[i].setAttribute("y", map.Y(a.end[1]) - s / 2);
        ends[i].setAttribute("width", s); ends[i].setAttribute("height", s);
      }
    };
    map.apply();
    legend([
      { label: "walkable", colour: C.walkable, border: "#90a4ae" }, { label: "not walkable", colour: C.blocked },
      { label: "flagged area", colour: C.flagged, border: C.flagEdge },
      { label: cr.track_key, colour: agents.length ? hue(0) : C.planned, shape: "line" },
      { label: "start", colour: "#fff", shape: "disc", border: "#37474f" }, { label: "end", colour: "#37474f" },
      { label: "agent now", colour: agents.length ? hue(0) : C.planned, shape: "disc" },
      { label: "planning ms", colour: "#546e7a", shape: "line" },
      { label: cr.budget_ms !== null ? "budget " + fmt(cr.budget_ms) + " ms" : "budget in work units (not ms)", colour: C.budget, shape: "line", dashed: true }
    ]);
    var selected = -1;
    var list = document.getElementById("agents");
    list.hidden = false; document.getElementById("agents-title").hidden = false;
    var table = html("table", null, list);
    var head = html("tr", null, table);
    ["agent", "distance m", "start", "end"].forEach(function (h) { html("th", null, head, h); });
    var rows = agents.map(function (a) {
      var tr = html("tr", { "data-agent": a.id }, table);
      html("td", null, tr, String(a.id)); html("td", null, tr, fmt(a.distance_m, 1));
      html("td", null, tr, fmt(a.start, 1)); html("td", null, tr, fmt(a.end, 1));
      tr.onclick = function () { pick(a.id); };
      return tr;
    });
    function pick(k) {
      selected = selected === k ? -1 : k;
      rows.forEach(function (r, i) { r.classList.toggle("selected", i === selected); });
      tracks.forEach(function (t, i) {
        t.setAttribute("stroke-opacity", selected < 0 ? 0.45 : i === selected ? 1 : 0.12);
        t.setAttribute("stroke-width", i === selected ? 2.5 : 1);
      });
      var box = document.getElementById("details");
      clear(box);
      if (selected < 0) { html("div", { "class": "empty" }, box, "Click an agent in the list to follow it."); return; }
      var a = agents[selected];
      document.getElementById("details-title").textContent = "agent " + a.id;
      var t = html("table", null, box);
      [["start", fmt(a.start)], ["end (last frame)", fmt(a.end)], ["distance", fmt(a.distance_m) + " m"]].forEach(function (r) {
        var tr = html("tr", null, t); html("td", null, tr, r[0]); html("td", null, tr, r[1]);
      });
      clock.seek(clock.frame);
    }
    var ms = cr.planning_ms, maxMs = 0;
    ms.forEach(function (v) { maxMs = Math.max(maxMs, v); });
    if (cr.budget_ms !== null) maxMs = Math.max(maxMs, cr.budget_ms * 1.15);
    var dt = cr.dt, duration = Math.max(cr.frames * dt, dt);
    var lanes = [{ name: "planning ms", height: 90, draw: function (g, t, h) {
      var top = Math.max(maxMs, 1e-3);
      function Y(v) { return h - v / top * (h - 4); }
      var step = Math.max(1, Math.floor(ms.length / 2400)), pts = [];
      for (var i = 0; i < ms.length; i += step) {
        var v = ms[i];
        for (var j = i; j < Math.min(ms.length, i + step); j++) v = Math.max(v, ms[j]);
        pts.push(t.x(i * dt).toFixed(1) + "," + Y(v).toFixed(1));
      }
      el("polyline", { points: pts.join(" "), fill: "none", stroke: "#546e7a", "stroke-width": 1 }, g);
      if (cr.budget_ms !== null) {
        el("line", { x1: t.x(0), x2: t.x(duration), y1: Y(cr.budget_ms), y2: Y(cr.budget_ms), stroke: C.budget,
          "stroke-dasharray": "5 3", "stroke-width": 1.2 }, g);
        var over = 0;
        ms.forEach(function (v, i) {
          if (v > cr.budget_ms) { over++; el("rect", { x: t.x(i * dt), y: Y(v), width: 1.5, height: 3, fill: C.budget }, g); }
        });
        var lab = el("text", { x: t.width - t.right - 2, y: 10, "text-anchor": "end", fill: C.budget }, g);
        lab.textContent = "budget " + fmt(cr.budget_ms) + " ms · " + over + " frames over";
      } else {
        var lab2 = el("text", { x: t.width - t.right - 2, y: 10, "text-anchor": "end", "class": "lane-label" }, g);
        lab2.textContent = "budget " + fmt(cr.budget_units) + " work units per frame (not comparable to ms)";
      }
      var top2 = el("text", { x: t.left + 3, y: 10, "class": "lane-label" }, g);
      top2.textContent = fmt(top, 2) + " ms";
    } }];
    var clock;
    var timeline = new Timeline(duration, lanes, function (t) {
      clock.pause();
      var f = t / dt, best = 0;
      for (var i = 0; i < n; i++) { if (Math.abs(cr.kept[i] - f) < Math.abs(cr.kept[best] - f)) best = i; }
      clock.seek(best);
    });
    var readout = document.getElementById("readout"), timeBox = document.getElementById("time");
    clock = new Clock(n, dt * cr.stride, function (i) {
      for (var k = 0; k < agents.length; k++) {
        var a = agents[k];
        discs[k].setAttribute("cx", a.track[2 * i]); discs[k].setAttribute("cy", map.Y(a.track[2 * i + 1]));
      }
      var frame = cr.kept[i];
      timeline.setTime(frame * dt);
      timeBox.textContent = "frame " + frame + " · " + fmt(frame * dt, 2) + " s";
      var sel = selected >= 0 ? " · agent " + selected + " at " + fmt(agents[selected].track[2 * i], 2) + ", " +
        fmt(agents[selected].track[2 * i + 1], 2) : "";
      readout.textContent = "planning " + fmt(ms[frame] || 0, 3) + " ms this frame" + sel;
      document.body.setAttribute("data-frame", String(frame));
    });
    clock.seek(0);
    pick(-1);
    window.locomoView = { kind: "crowd", clock: clock, pick: pick, frames: n,
      agent: function (k) { return { x: Number(discs[k].getAttribute("cx")), y: Number(discs[k].getAttribute("cy")) }; } };
  }

  // ---------------------------------------------------------------- evaluate page
  function evaluatePage(doc) {
    var nav = document.getElementById("scenarios");
    nav.hidden = false;
    html("h2", null, nav, "scenarios, worst first");
    var items = doc.scenarios.map(function (s, k) {
      var div = html("div", { "class": "scenario", "data-scenario": k }, nav);
      html("div", { "class": "name" }, div, s.name);
      html("div", { "class": "figs" }, div, Object.keys(s.summary).map(function (m) {
        return m.replace(/_/g, " ") + " " + fmt(s.summary[m]);
      }).join(" · "));
      div.onclick = function () { open(k); };
      return div;
    });
    function open(k) {
      if (window.locomoView && window.locomoView.clock) window.locomoView.clock.pause();
      items.forEach(function (d, i) { d.classList.toggle("selected", i === k); });
      var sub = doc.scenarios[k].document;
      timelinePage(sub);
      summary(sub);
      document.getElementById("title").textContent = doc.title + " — " + doc.scenarios[k].name;
      window.locomoView.scenario = k;
      window.locomoView.open = open;
    }
    if (items.length) open(0);
    else {
      document.getElementById("title").textContent = doc.title;
      html("div", { "class": "empty" }, document.getElementById("details"), "No scenarios.");
    }
  }

  skeleton();
  summary(DOC);
  if (DOC.kind === "crowd") crowdPage(DOC);
  else if (DOC.kind === "evaluate") evaluatePage(DOC);
  else timelinePage(DOC);
  document.body.setAttribute("data-ready-ms", String(Math.round(performance.now())));
  document.body.setAttribute("data-ready", "1");
})();
