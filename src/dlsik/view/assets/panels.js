// dlsik viewer: the linked 2D panels (canvas line plots with the current time marked)
// and the singularity gauge. Plain script; defines window.DlsikPanels.
(function () {
  "use strict";

  const COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];

  // closeness to a singularity as a colour: r = sigma_min / eps (clamped to [0, 1]);
  // red at a singularity, orange inside the band, steel blue outside it (no damping)
  function bandColor(sigma, eps) {
    if (sigma === null || !isFinite(sigma)) return [0.6, 0.6, 0.6];
    const r = Math.max(0, Math.min(1, sigma / eps));
    if (r >= 1) return [0.27, 0.51, 0.71];
    if (r < 0.5) return [0.85, 0.1 + 0.8 * r, 0.1];
    return [0.85 - 0.58 * (2 * r - 1), 0.5, 0.1 + 0.61 * (2 * r - 1)];
  }

  function cssColor(rgb) {
    return "rgb(" + rgb.map(function (v) { return Math.round(255 * v); }).join(",") + ")";
  }

  function finite(values) {
    return values.filter(function (v) { return v !== null && isFinite(v); });
  }

  // one plot: series [{label, values, color}], optional log y axis and reference lines
  function Plot(container, title, options) {
    this.options = options || {};
    this.series = [];
    const box = document.createElement("div");
    box.className = "dlsik-plot";
    const head = document.createElement("div");
    head.className = "dlsik-plot-title";
    head.textContent = title;
    this.legend = document.createElement("div");
    this.legend.className = "dlsik-legend";
    this.canvas = document.createElement("canvas");
    this.canvas.width = 360;
    this.canvas.height = 120;
    box.appendChild(head);
    box.appendChild(this.canvas);
    box.appendChild(this.legend);
    container.appendChild(box);
  }

  // a click on the plot asks for the sample nearest to the time under the pointer
  Plot.prototype.onSeek = function (seek) {
    const self = this;
    this.canvas.addEventListener("click", function (event) {
      if (!self.t || self.t.length === 0) return;
      const box = self.canvas.getBoundingClientRect();
      const u = ((event.clientX - box.left) * self.canvas.width / box.width - 40) / (self.canvas.width - 48);
      const t = self.t[0] + Math.max(0, Math.min(1, u)) * (self.t[self.t.length - 1] - self.t[0]);
      let k = 0;
      while (k + 1 < self.t.length && Math.abs(self.t[k + 1] - t) <= Math.abs(self.t[k] - t)) k++;
      seek(k);
    });
  };

  Plot.prototype.setData = function (t, series, lines) {
    this.t = t;
    this.series = series.filter(function (s) { return s.values && finite(s.values).length > 0; });
    this.lines = lines || [];
    this.legend.innerHTML = "";
    const self = this;
    this.series.concat(this.lines).forEach(function (s, i) {
      const item = document.createElement("span");
      item.style.color = s.color || COLORS[i % COLORS.length];
      item.textContent = (s.dash ? "-- " : "\u2014 ") + s.label;
      self.legend.appendChild(item);
    });
    let all = [];
    this.series.forEach(function (s) { all = all.concat(finite(s.values)); });
    this.lines.forEach(function (l) { all.push(l.y); });
    if (this.options.log) all = all.filter(function (v) { return v > 0; });
    let lo = Math.min.apply(null, all), hi = Math.max.apply(null, all);
    if (this.options.log) { lo = Math.log10(Math.max(lo, 1e-12)); hi = Math.log10(hi); }
    if (!isFinite(lo) || !isFinite(hi)) { lo = 0; hi = 1; }
    if (this.options.zero && !this.options.log) lo = Math.min(lo, 0);
    // padded so that the two ends never read the same value (one sample, a constant signal)
    if (this.options.log) {
      lo = Math.floor(lo); hi = Math.ceil(hi);  // whole decades, labelled 1eN
      if (hi <= lo) hi = lo + 1;
    } else if (hi - lo <= 1e-9 * Math.max(Math.abs(lo), Math.abs(hi), 1e-300)) {
      const m = lo === 0 ? 1 : 0.1 * Math.abs(lo);
      if (this.options.zero && lo >= 0) { hi = lo + 2 * m; lo = Math.max(0, lo - m); } else { lo -= m; hi += m; }
    }
    this.lo = lo;
    this.hi = hi;
  };

  // the labels of the top and bottom of the y axis, with as many digits as make them differ
  Plot.prototype.labels = function () {
    if (this.options.log) return ["1e" + this.hi.toFixed(0), "1e" + this.lo.toFixed(0)];
    let digits = 2;
    while (digits < 12 && this.hi.toPrecision(digits) === this.lo.toPrecision(digits)) digits++;
    return [this.hi.toPrecision(digits), this.lo.toPrecision(digits)];
  };

  Plot.prototype.y = function (v) {
    const h = this.canvas.height, pad = 8;
    const u = this.options.log ? Math.log10(Math.max(v, 1e-12)) : v;
    return h - pad - (u - this.lo) / (this.hi - this.lo) * (h - 2 * pad);
  };

  Plot.prototype.draw = function (k) {
    const ctx = this.canvas.getContext("2d"), w = this.canvas.width, h = this.canvas.height;
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, w, h);
    if (!this.t || this.t.length === 0) return;
    const t0 = this.t[0], t1 = this.t[this.t.length - 1] === t0 ? t0 + 1 : this.t[this.t.length - 1];
    const x = function (t) { return 40 + (t - t0) / (t1 - t0) * (w - 48); };
    ctx.strokeStyle = "#dddddd";
    ctx.strokeRect(40, 4, w - 48, h - 8);
    ctx.fillStyle = "#444444";
    ctx.font = "10px sans-serif";
    const ends = this.labels();
    ctx.fillText(ends[0], 2, 12);
    ctx.fillText(ends[1], 2, h - 6);
    const self = this;
    this.lines.forEach(function (l) {
      ctx.strokeStyle = l.color;
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      ctx.moveTo(40, self.y(l.y));
      ctx.lineTo(w - 8, self.y(l.y));
      ctx.stroke();
    });
    ctx.setLineDash([]);
    this.series.forEach(function (s, i) {
      ctx.strokeStyle = s.color || COLORS[i % COLORS.length];
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      let pen = false;
      for (let j = 0; j < s.values.length; j++) {
        const v = s.values[j];
        if (v === null || !isFinite(v) || (self.options.log && v <= 0)) { pen = false; continue; }
        if (pen) ctx.lineTo(x(self.t[j]), self.y(v)); else ctx.moveTo(x(self.t[j]), self.y(v));
        pen = true;
      }
      ctx.stroke();
    });
    ctx.lineWidth = 1;
    ctx.strokeStyle = "#000000";
    ctx.beginPath();
    ctx.moveTo(x(this.t[k]), 4);
    ctx.lineTo(x(this.t[k]), h - 4);
    ctx.stroke();
  };

  function column(rows, i) {
    return rows.map(function (r) { return r === null ? null : r[i]; });
  }

  function scale(values, factor) {
    return values.map(function (v) { return v === null ? null : v * factor; });
  }

  // the panels of one run; a click on one calls seek(k); returns {draw(k)}
  function build(container, scene, jointNames, seek) {
    container.innerHTML = "";
    const s = scene.signals, eps = scene.eps_band, plots = [];
    const sigma = new Plot(container, "sigma_min of J (exact, estimated) against the band eps", { log: true });
    sigma.setData(s.t, [
      { label: "sigma_min", values: s.sigma_min, color: COLORS[0] },
      { label: "sigma_min estimate", values: s.sigma_min_est || [], color: COLORS[1] },
    ], [{ label: "eps = " + eps, y: eps, color: "#d62728", dash: true }]);
    plots.push(sigma);
    if (s.lam2) {
      const lam = new Plot(container, "damping lambda^2", { zero: true });
      lam.setData(s.t, [{ label: "lambda^2", values: s.lam2, color: COLORS[3] }]);
      plots.push(lam);
    }
    if (s.speed_ratio) {
      const speed = new Plot(container, "joint speed |dq_i| / limit", { zero: true });
      const joints = jointNames.map(function (name, i) {
        return { label: name, values: column(s.speed_ratio, i), color: COLORS[i % COLORS.length] };
      });
      // the factor that held the speeds within their limits, where it acted
      if (s.speed_scale && finite(s.speed_scale).some(function (v) { return v < 1; })) {
        joints.push({ label: "speed scale", values: s.speed_scale, color: "#000000" });
      }
      speed.setData(s.t, joints, [{ label: "limit", y: 1, color: "#000000", dash: true }]);
      plots.push(speed);
    }
    if (s.position_error) {
      const err = new Plot(container, "tracking error", { zero: true });
      err.setData(s.t, [
        { label: "|e_p| [mm]", values: scale(s.position_error, 1e3), color: COLORS[0] },
        { label: "theta [mrad]", values: scale(s.rotation_error, 1e3), color: COLORS[2] },
      ]);
      plots.push(err);
    }
    plots.forEach(function (p) { p.onSeek(seek); });
    return { plots: plots, draw: function (k) { plots.forEach(function (p) { p.draw(k); }); } };
  }

  // the gauge: sigma_min against the band, in the arm's colour
  function gauge(element, sigma, eps, lam2) {
    const rgb = bandColor(sigma, eps);
    const fill = sigma === null ? 0 : Math.max(0, Math.min(1, sigma / (2 * eps)));
    const where = sigma === null ? "unknown" : sigma < eps ? "inside the damping band" : "outside the band";
    element.querySelector(".dlsik-gauge-fill").style.width = (100 * fill).toFixed(1) + "%";
    element.querySelector(".dlsik-gauge-fill").style.background = cssColor(rgb);
    let text = "sigma_min = " + (sigma === null ? "?" : sigma.toExponential(2)) + " (eps = " + eps + "): " + where;
    if (lam2 !== undefined && lam2 !== null) text += ", lambda^2 = " + lam2.toExponential(2);
    element.querySelector(".dlsik-gauge-text").textContent = text;
  }

  window.DlsikPanels = { build: build, gauge: gauge, bandColor: bandColor };
})();
