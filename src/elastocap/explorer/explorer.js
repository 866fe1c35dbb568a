/* elastocap explorer: the equilibrium landscape of a tense membrane held by a drop.
 *
 * The lookup below is the algorithm of elastocap/explorer/lookup.py, step for step (segment,
 * 4-point Lagrange interpolation in Gamma, bisection for the position on each piece whose ends
 * bracket the clamp height, barycentric interpolation on the Chebyshev-Lobatto nodes); the
 * tests compare the two.  Plots are Bokeh models found by name; the panel is plain HTML.
 */
(function () {
  "use strict";
  var DATA = JSON.parse(document.getElementById("explorer-data").textContent);
  var Q = ["r_m", "c", "h_m", "force"];
  var BISECTIONS = 48;
  var COLORS = {nc: "#1f5fa8", c: "#c0392b", unstable: "#7f7f7f"};

  // ------------------------------------------------------------------ numerics
  function decode(b64) {
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }
  function chebyshevNodes(m) {
    var x = new Float64Array(m);
    for (var k = 0; k < m; k++) x[k] = 0.5 * (1.0 - Math.cos(Math.PI * k / (m - 1)));
    return x;
  }
  function baryWeights(m) {
    var w = new Float64Array(m);
    for (var k = 0; k < m; k++) w[k] = (k % 2 === 0) ? 1.0 : -1.0;
    w[0] *= 0.5; w[m - 1] *= 0.5;
    return w;
  }
  function bary(nodes, w, vals, off, x) {
    var m = nodes.length, num = 0.0, den = 0.0;
    for (var k = 0; k < m; k++) {
      var d = x - nodes[k];
      if (d === 0.0) return vals[off + k];
      var c = w[k] / d;
      num += vals[off + k] * c; den += c;
    }
    return num / den;
  }
  function prepare(p) {
    var m = p.nodes, land = {adhesion: p.adhesion, bending: p.bending || 0, m: m, nodes: chebyshevNodes(m),
                             weights: baryWeights(m), gammaRange: p.gamma_range, hinfMax: p.hinf_max, segments: [],
                             radii: p.profile_points ? 2 * p.profile_points : 0,
                             u: p.profile_points ? chebyshevNodes(p.profile_points) : null};
    p.segments.forEach(function (s) {
      land.segments.push({kinds: s.kinds, lg: s.log_gamma, sqrt: s.sqrt_start, origin: s.origin,
                          scaled: s.log_scaled, heights: decode(s.heights), table: decode(s.table),
                          profiles: s.profiles ? decode(s.profiles) : null,
                          rows: s.log_gamma.length, pieces: s.kinds.length});
    });
    return land;
  }
  function coordinate(seg, lg) { return seg.sqrt ? Math.sqrt(Math.max(lg - seg.origin, 0.0)) : lg; }
  function searchsorted(grid, x) {  // numpy.searchsorted(grid, x, side="left")
    var lo = 0, hi = grid.length;
    while (lo < hi) { var mid = (lo + hi) >> 1; if (grid[mid] < x) lo = mid + 1; else hi = mid; }
    return lo;
  }
  function stencil(grid, x) {
    var n = grid.length;
    if (n === 1) return {idx: [0], w: [1.0]};
    var i = Math.min(Math.max(searchsorted(grid, x) - 1, 0), n - 2);
    var lo = Math.max(0, Math.min(i - 1, n - 4)), idx = [], w = [];
    for (var k = lo; k < Math.min(n, lo + 4); k++) idx.push(k);
    for (var a = 0; a < idx.length; a++) {
      var v = 1.0;
      for (var b = 0; b < idx.length; b++) if (b !== a) v *= (x - grid[idx[b]]) / (grid[idx[a]] - grid[idx[b]]);
      w.push(v);
    }
    return {idx: idx, w: w};
  }
  function segmentOf(land, lg) {
    var best = null, dist = Infinity;
    land.segments.forEach(function (s) {
      var a = s.lg[0], b = s.lg[s.lg.length - 1];
      var d = (a <= lg && lg <= b) ? 0.0 : Math.min(Math.abs(lg - a), Math.abs(lg - b));
      if (d < dist) { best = s; dist = d; }
    });
    return best;
  }
  function rowAt(land, gamma) {
    var lg = Math.log(gamma), seg = segmentOf(land, lg), m = land.m;
    var grid = seg.lg.map(function (v) { return coordinate(seg, v); });
    var st = stencil(grid, coordinate(seg, lg));
    var nh = seg.pieces * m, nt = seg.pieces * 4 * m;
    var heights = new Float64Array(nh), table = new Float64Array(nt);
    var np_ = seg.profiles ? seg.pieces * land.radii * m : 0, profiles = seg.profiles ? new Float64Array(np_) : null;
    st.idx.forEach(function (r, k) {
      for (var i = 0; i < nh; i++) heights[i] += st.w[k] * seg.heights[r * nh + i];
      for (var j = 0; j < nt; j++) table[j] += st.w[k] * seg.table[r * nt + j];
      for (var l = 0; l < np_; l++) profiles[l] += st.w[k] * seg.profiles[r * np_ + l];
    });
    return {seg: seg, heights: heights, table: table, profiles: profiles};
  }
  // linear: the piece's H_inf is interpolated as it is, not in its logarithm (kind.linear_height)
  function position(land, heights, off, lh, linear) {
    var m = land.m, lo = 0.0, hi = 1.0;
    if (heights[off] - lh === 0.0) return 0.0;
    if (heights[off + m - 1] - lh === 0.0) return 1.0;
    var values = heights, target = lh;
    if (linear) {
      values = new Float64Array(m); target = Math.exp(lh);
      for (var i = 0; i < m; i++) values[i] = Math.exp(heights[off + i]);
      off = 0;
    }
    var fLo = values[off] - target;
    for (var k = 0; k < BISECTIONS; k++) {
      var mid = 0.5 * (lo + hi), f = bary(land.nodes, land.weights, values, off, mid) - target;
      if ((f > 0.0) === (fLo > 0.0)) { lo = mid; fLo = f; } else { hi = mid; }
    }
    return 0.5 * (lo + hi);
  }
  function heightAt(land, heights, off, x, linear) {  // H_inf at x on a piece
    if (!linear) return Math.exp(bary(land.nodes, land.weights, heights, off, x));
    var m = land.m, values = new Float64Array(m);
    for (var i = 0; i < m; i++) values[i] = Math.exp(heights[off + i]);
    return bary(land.nodes, land.weights, values, 0, x);
  }
  function valuesAt(land, row, j, x) {
    var m = land.m, out = {};
    for (var q = 0; q < 4; q++) {
      var v = bary(land.nodes, land.weights, row.table, (j * 4 + q) * m, x);
      out[Q[q]] = row.seg.scaled[j][q] ? Math.exp(v) : v;
    }
    return out;
  }
  function equilibriaAt(land, gamma, hinf) {
    var row = rowAt(land, gamma), m = land.m, lh = Math.log(hinf), out = [], prevEnd = null;
    row.seg.kinds.forEach(function (kind, j) {
      var a = row.heights[j * m], b = row.heights[j * m + m - 1];
      if (!(Math.min(a, b) <= lh && lh <= Math.max(a, b))) return;
      if ((kind.end === "flood" && lh === b) || (kind.start === "flood" && lh === a)) return;
      var x = position(land, row.heights, j * m, lh, kind.linear_height);
      if (x === 0.0 && prevEnd !== null && prevEnd[0] === j - 1 && prevEnd[1]) return;
      var eq = valuesAt(land, row, j, x);
      if (!kind.contact) eq.c = 0.0;
      if (row.profiles) eq.shape = shapeAt(land, row, j, x, eq);
      eq.contact = kind.contact; eq.stable = kind.stable; eq.piece = j; eq.x = x;
      out.push(eq);
      prevEnd = [j, x === 1.0];
    });
    out.sort(function (p, q) { return p.r_m - q.r_m; });
    return out;
  }
  function curveAt(land, gamma, points) {
    var row = rowAt(land, gamma), m = land.m, xs = chebyshevNodes(points), out = [];
    row.seg.kinds.forEach(function (kind, j) {
      var piece = {kind: kind, hinf: [], r_m: [], c: [], h_m: [], force: []};
      for (var k = 0; k < points; k++) {
        piece.hinf.push(heightAt(land, row.heights, j * m, xs[k], kind.linear_height));
        var v = valuesAt(land, row, j, xs[k]);
        Q.forEach(function (q) { piece[q].push(v[q]); });
      }
      out.push(piece);
    });
    return out;
  }
  // a sheet with bending: its heights at the node radii (bending_rows.profile_radii), interpolated
  // like the other quantities, at the radii of the interpolated R_M and C
  function shapeAt(land, row, j, x, eq) {
    var m = land.m, n = land.radii, k = n / 2, r = [], h = [];
    for (var i = 0; i < n; i++) {
      var u = land.u[i % k];
      r.push(i < k ? eq.c + (eq.r_m - eq.c) * u : eq.r_m + (1.0 - eq.r_m) * u);
      h.push(bary(land.nodes, land.weights, row.profiles, (j * n + i) * m, x));
    }
    return {r: r, h: h};
  }
  function shapeHeight(shape, r) {  // piecewise linear in the stored radii
    var rs = shape.r, hs = shape.h;
    if (r <= rs[0]) return hs[0];
    for (var i = 1; i < rs.length; i++) {
      if (r > rs[i]) continue;
      return rs[i] > rs[i - 1] ? hs[i - 1] + (hs[i] - hs[i - 1]) * (r - rs[i - 1]) / (rs[i] - rs[i - 1]) : hs[i];
    }
    return hs[hs.length - 1];
  }
  // membrane height from R_M, H_M, C alone (lookup.profile); a sheet's from its stored shape
  function profile(r, eq, gamma, hinf) {
    if (eq.shape) return (eq.c > 0.0 && r <= eq.c) ? 0.0 : shapeHeight(eq.shape, r);
    var k = gamma / (2.0 * eq.h_m), c = eq.c, rm = eq.r_m;
    if (r >= rm) return hinf + (eq.h_m - hinf) * Math.log(r > 0 ? r : 1.0) / Math.log(rm);
    if (c > 0.0) {
      if (r <= c) return 0.0;
      var a = (eq.h_m - k * (rm * rm - c * c)) / Math.log(rm / c);
      return k * (r * r - c * c) + a * Math.log(r / c);
    }
    return eq.h_m - k * (rm * rm - r * r);
  }

  // ------------------------------------------------------------------ state and units
  var lands = DATA.landscapes.map(prepare);
  var state = {w: 0, b: 0, units: -1, gamma: DATA.initial.gamma, hinf: DATA.initial.hinf, run: 0, frame: 0,
               timer: null};
  function current() { return state.b > 0 ? state.b : state.w; }  // the landscape shown
  function preset() { return state.units >= 0 ? DATA.presets[state.units] : null; }
  function fmt(v) { return (v === 0) ? "0" : Number(v).toPrecision(6); }
  var U = {
    force: function (f) { var p = preset(); return p ? f * p.force_N * 1e3 : f; },
    radial: function (r) { var p = preset(); return p ? r * p.radial_m * 1e3 : r; },
    vertical: function (h) { var p = preset(); return p ? h * p.vertical_m * 1e3 : h; },
    time: function (t) { var p = preset(); return (p && p.time_s) ? t * p.time_s : t; },
    label: function (dimless, si) { return preset() ? si : dimless; }
  };
  function model(name) { return Bokeh.documents[0].get_model_by_name(name); }
  function setData(name, data) { var m = model(name); if (m) m.data = data; }
  function colorOf(eq) { return !eq.stable ? COLORS.unstable : eq.contact ? COLORS.c : COLORS.nc; }

  // ------------------------------------------------------------------ the equilibria panel
  function describe(eqs) {
    var nc = eqs.filter(function (e) { return !e.contact; }).length, c = eqs.length - nc;
    if (!eqs.length) return "no equilibrium: the drop floods the gap (R_M would reach 1)";
    var parts = [];
    if (c) parts.push(c + " in contact");
    if (nc) parts.push(nc + " without contact");
    return eqs.length + (eqs.length === 1 ? " equilibrium" : " equilibria") + " (" + parts.join(", ") + ")";
  }
  function renderPanel(eqs) {
    var p = preset(), g = state.gamma, h = state.hinf;
    var head = "<p class='point'>Γ = <b id='eq-gamma'>" + fmt(g) + "</b>, H∞ = <b id='eq-hinf'>" + fmt(h) +
      "</b>, W = " + fmt(lands[current()].adhesion) +
      ", β = " + fmt(lands[current()].bending) + "</p>";
    if (p) {
      head += "<p class='si'>" + p.name + ": tension T = " + fmt(p.tension_coefficient / g) + " N/m, gap h∞ = " +
        fmt(h * p.vertical_m * 1e3) + " mm (L = " + fmt(p.radial_m * 1e3) + " mm, V/L² = " +
        fmt(p.vertical_m * 1e6) + " µm)</p>";
    }
    head += "<p class='count' id='eq-count' data-count='" + eqs.length + "'>" + describe(eqs) + "</p>";
    var unit = p ? [" [mN]", " [mm]", " [mm]", " [mm]", " [mm]"] : ["", "", "", "", ""];
    var rows = "<table id='eq-table'><thead><tr><th></th><th>state</th><th>F" + unit[0] + "</th><th>R<sub>M</sub>" + unit[1] +
      "</th><th>C" + unit[2] + "</th><th>H<sub>M</sub>" + unit[3] + "</th><th>H(0)" + unit[4] + "</th></tr></thead><tbody>";
    eqs.forEach(function (e, i) {
      var h0 = profile(0.0, e, g, h);
      rows += "<tr class='eq' data-force='" + e.force + "' data-r_m='" + e.r_m + "' data-c='" + e.c + "' data-h_m='" +
        e.h_m + "' data-contact='" + e.contact + "' data-stable='" + e.stable + "'>" +
        "<td><span class='swatch' style='background:" + colorOf(e) + "'></span>" + (i + 1) + "</td><td>" +
        (e.contact ? "contact" : "no contact") + ", " + (e.stable ? "stable" : "<i>unstable</i>") + "</td>" +
        "<td class='force'>" + fmt(U.force(e.force)) + "</td><td class='r_m'>" + fmt(U.radial(e.r_m)) +
        "</td><td class='c'>" + fmt(U.radial(e.c)) + "</td><td class='h_m'>" + fmt(U.vertical(e.h_m)) +
        "</td><td class='h0'>" + fmt(U.vertical(h0)) + "</td></tr>";
    });
    rows += "</tbody></table>";
    document.getElementById("equilibria").innerHTML = head + rows;
  }

  // ------------------------------------------------------------------ plots at the point
  function renderProfiles(eqs) {
    var g = state.gamma, h = state.hinf, mem = {xs: [], ys: [], color: [], dash: []},
        drop = {xs: [], ys: [], color: []}, disc = {xs: [], ys: [], color: []};
    eqs.forEach(function (e) {
      var rs = [], n = 160, xs = [], ys = [];
      for (var k = 0; k <= n; k++) rs.push(k / n);
      if (e.shape) rs = rs.concat(e.shape.r);
      [e.c, e.r_m].forEach(function (v) { if (v > 0 && v < 1) rs.push(v); });
      rs.sort(function (a, b) { return a - b; });
      var hs = rs.map(function (r) { return profile(r, e, g, h); });
      for (var i = rs.length - 1; i >= 0; i--) { xs.push(-U.radial(rs[i])); ys.push(U.vertical(hs[i])); }
      for (var j = 0; j < rs.length; j++) { xs.push(U.radial(rs[j])); ys.push(U.vertical(hs[j])); }
      mem.xs.push(xs); mem.ys.push(ys); mem.color.push(colorOf(e)); mem.dash.push(e.stable ? "solid" : "dashed");
      [-1, 1].forEach(function (side) {  // the drop: between plate and membrane, C < |R| < R_M
        var px = [], py = [];
        rs.forEach(function (r, i) { if (r >= e.c && r <= e.r_m) { px.push(side * U.radial(r)); py.push(U.vertical(hs[i])); } });
        px.push(side * U.radial(e.r_m)); py.push(0.0); px.push(side * U.radial(e.c)); py.push(0.0);
        drop.xs.push(px); drop.ys.push(py); drop.color.push(colorOf(e));
      });
      if (e.c > 0) { disc.xs.push([-U.radial(e.c), U.radial(e.c)]); disc.ys.push([0, 0]); disc.color.push(colorOf(e)); }
    });
    setData("profile_membrane", mem);
    setData("profile_drop", drop);
    setData("profile_disc", disc);
  }
  function renderCurve(eqs) {
    var land = lands[current()], g = state.gamma, pieces = curveAt(land, g, 64);
    var groups = {nc: {xs: [], ys: []}, c: {xs: [], ys: []}, nc_unstable: {xs: [], ys: []}, c_unstable: {xs: [], ys: []}};
    var folds = {x: [], y: []}, flood = {x: [], y: []}, jumps = {x0: [], y0: [], x1: [], y1: []};
    var hTop = land.hinfMax;
    pieces.forEach(function (p) {
      var key = (p.kind.contact ? "c" : "nc") + (p.kind.stable ? "" : "_unstable");
      groups[key].xs.push(p.hinf.map(U.vertical)); groups[key].ys.push(p.force.map(U.force));
      var last = p.hinf.length - 1;
      if (p.kind.end === "fold") { folds.x.push(U.vertical(p.hinf[last])); folds.y.push(U.force(p.force[last])); }
      if (p.kind.end === "flood") { flood.x.push(U.vertical(p.hinf[last])); flood.y.push(U.force(p.force[last])); }
      // the quasi-static jump off a stable piece at its fold, onto the other stable state there
      if (p.kind.stable && p.kind.end === "fold") {
        var hf = p.hinf[last], ff = p.force[last];
        var target = equilibriaAt(land, g, hf * (1 + 1e-9)).concat(equilibriaAt(land, g, hf * (1 - 1e-9)))
          .filter(function (e) { return e.stable && e.contact !== p.kind.contact; });
        if (target.length) {
          jumps.x0.push(U.vertical(hf)); jumps.y0.push(U.force(ff));
          jumps.x1.push(U.vertical(hf)); jumps.y1.push(U.force(target[0].force));
        }
      }
    });
    // a jump also starts where a stable contacting piece ends at a fold above (raising the clamp)
    pieces.forEach(function (p) {
      if (p.kind.stable && p.kind.start === "fold") {
        var hf = p.hinf[0], ff = p.force[0];
        var target = equilibriaAt(land, g, hf * (1 + 1e-9)).concat(equilibriaAt(land, g, hf * (1 - 1e-9)))
          .filter(function (e) { return e.stable && e.contact !== p.kind.contact; });
        if (target.length) {
          jumps.x0.push(U.vertical(hf)); jumps.y0.push(U.force(ff));
          jumps.x1.push(U.vertical(hf)); jumps.y1.push(U.force(target[0].force));
        }
      }
    });
    Object.keys(groups).forEach(function (k) { setData("curve_" + k, groups[k]); });
    setData("curve_folds", folds);
    setData("curve_flood", flood);
    setData("curve_jumps", jumps);
    setData("curve_point", {x: eqs.map(function () { return U.vertical(state.hinf); }),
                            y: eqs.map(function (e) { return U.force(e.force); }), color: eqs.map(colorOf)});
    var span = model("curve_span"); if (span) span.location = U.vertical(state.hinf);
    var fig = model("curve"); if (fig) {
      fig.title.text = "F against " + U.label("H∞", "gap h∞") + " at Γ = " + fmt(g) + (preset() ? " (T = " +
        fmt(preset().tension_coefficient / g) + " N/m)" : "");
      fig.x_range.start = U.vertical(0.9 * Math.min.apply(null, pieces.map(function (p) { return Math.min.apply(null, p.hinf); })));
      fig.x_range.end = U.vertical(hTop);
    }
    void hTop;
  }
  function renderAxes() {
    var p = preset();
    var labels = {curve_x: U.label("clamp height H∞", "gap h∞ [mm]"), curve_y: U.label("adhesive force F", "adhesive force [mN]"),
                  profile_x: U.label("radius R", "radius r [mm]"), profile_y: U.label("height H", "height h [mm]"),
                  dyn_profile_x: U.label("radius R", "radius r [mm]"), dyn_profile_y: U.label("height H", "height h [mm]"),
                  dyn_force_x: (p && p.time_s) ? "time t [s]" : "time t", dyn_force_y: U.label("force F", "force [mN]")};
    Object.keys(labels).forEach(function (k) { var a = model(k); if (a) a.axis_label = labels[k]; });
  }
  function renderMap() {
    var r = DATA.regimes[current()], legend = model("map_legend");
    r.regions.forEach(function (quads, k) {
      setData("map_region_" + k, quads);
      if (legend && k < r.regions.length - 1) legend.items[k].visible = quads.left.length > 0;
    });
    function gaps(a) { return a.map(function (v) { return v === null ? NaN : v; }); }
    ["fold", "onset", "flood"].forEach(function (k) { setData("map_" + k, {x: gaps(r.lines[k].gamma), y: gaps(r.lines[k].hinf)}); });
    var p = preset();
    setData("map_preset", p && p.hinf ? {x: [p.gamma], y: [p.hinf]} : {x: [], y: []});
  }

  // ------------------------------------------------------------------ selection
  function clamp(v, lo, hi) { return Math.min(Math.max(v, lo), hi); }
  function select(gamma, hinf) {
    var land = lands[current()];
    if (!(gamma > 0) || !(hinf > 0)) return [];
    state.gamma = clamp(gamma, land.gammaRange[0], land.gammaRange[1]);
    state.hinf = clamp(hinf, DATA.hinf_range[0], DATA.hinf_range[1]);
    var eqs = equilibriaAt(land, state.gamma, state.hinf);
    setData("map_point", {x: [state.gamma], y: [state.hinf]});
    renderPanel(eqs); renderProfiles(eqs); renderCurve(eqs);
    document.getElementById("gamma-input").value = fmt(state.gamma);
    document.getElementById("hinf-input").value = fmt(state.hinf);
    return eqs;
  }
  function refresh() {
    var pr = model("profile");
    if (pr) pr.title.text = (lands[current()].bending > 0 ? "Sheet (β = " + fmt(lands[current()].bending) + ")" :
                             "Membrane") + " H(R) and drop (shaded) of each equilibrium";
    renderAxes(); renderMap(); select(state.gamma, state.hinf); renderRun();
  }

  // ------------------------------------------------------------------ dynamics
  var runs = DATA.runs.map(function (run) {
    var r = decode(run.r), h = decode(run.h), offsets = [0];
    run.lengths.forEach(function (n) { offsets.push(offsets[offsets.length - 1] + n); });
    return {meta: run, r: r, h: h, offsets: offsets};
  });
  function renderRun() {
    if (!runs.length) return;
    var run = runs[state.run], k = state.frame, m = run.meta, a = run.offsets[k], b = run.offsets[k + 1];
    var xs = [], ys = [], px = [], py = [];
    for (var i = b - 1; i >= a; i--) { xs.push(-U.radial(run.r[i])); ys.push(U.vertical(run.h[i])); }
    for (var j = a; j < b; j++) { xs.push(U.radial(run.r[j])); ys.push(U.vertical(run.h[j])); }
    for (var s = a; s < b; s++) if (run.r[s] <= m.r_m[k] * (1 + 1e-9)) { px.push(U.radial(run.r[s])); py.push(U.vertical(run.h[s])); }
    var drop = {xs: [], ys: []};
    [-1, 1].forEach(function (side) {
      var qx = px.map(function (v) { return side * v; }).concat([side * px[px.length - 1], 0]);
      var qy = py.concat([0, 0]);
      drop.xs.push(qx); drop.ys.push(qy);
    });
    setData("dyn_membrane", {x: xs, y: ys});
    setData("dyn_drop", drop);
    var ts = [], fs = [];
    m.t.forEach(function (t, i) { if (t > 0) { ts.push(U.time(t)); fs.push(U.force(m.force[i])); } });
    setData("dyn_force_line", {x: ts, y: fs});
    setData("dyn_force_point", m.t[k] > 0 ? {x: [U.time(m.t[k])], y: [U.force(m.force[k])]} : {x: [], y: []});
    var label = document.getElementById("run-status");
    label.textContent = "t = " + fmt(U.time(m.t[k])) + ((preset() && preset().time_s) ? " s" : "") +
      ", H∞ = " + fmt(m.hinf[k]) + ", F = " + fmt(U.force(m.force[k])) + (preset() ? " mN" : "") +
      ", R_M = " + fmt(m.r_m[k]) + "  (" + m.status + ")";
    document.getElementById("frame").max = m.t.length - 1;
    document.getElementById("frame").value = k;
  }
  function play() {
    var button = document.getElementById("play");
    if (state.timer) { clearInterval(state.timer); state.timer = null; button.textContent = "▶ play"; return; }
    button.textContent = "❚❚ pause";
    if (state.frame >= runs[state.run].meta.t.length - 1) state.frame = 0;
    state.timer = setInterval(function () {
      if (state.frame >= runs[state.run].meta.t.length - 1) { play(); return; }
      state.frame += 1; renderRun();
    }, 70);
  }

  // ------------------------------------------------------------------ wiring
  function init() {
    var wSel = document.getElementById("w-select"), uSel = document.getElementById("units-select"),
        rSel = document.getElementById("run-select");
    var bSel = document.getElementById("b-select");
    wSel.addEventListener("change", function () { state.w = +wSel.value; refresh(); });
    bSel.addEventListener("change", function () {  // beta > 0 is tabulated at W = 0 only
      state.b = +bSel.value;
      if (state.b > 0) { state.w = 0; wSel.value = "0"; }
      wSel.disabled = state.b > 0;
      document.getElementById("b-note").style.fontWeight = state.b > 0 ? "600" : "normal";
      refresh();
    });
    uSel.addEventListener("change", function () {
      state.units = +uSel.value;
      var p = preset();
      if (p && p.hinf) { state.gamma = p.gamma; state.hinf = p.hinf; }
      refresh();
    });
    rSel.addEventListener("change", function () { state.run = +rSel.value; state.frame = 0; renderRun(); });
    document.getElementById("frame").addEventListener("input", function (ev) { state.frame = +ev.target.value; renderRun(); });
    document.getElementById("play").addEventListener("click", play);
    document.getElementById("point-form").addEventListener("submit", function (ev) {
      ev.preventDefault();
      select(parseFloat(document.getElementById("gamma-input").value), parseFloat(document.getElementById("hinf-input").value));
    });
    refresh();
    document.body.setAttribute("data-explorer-ready", "1");
  }
  window.elastocapExplorer = {
    select: select,
    selectOnCurve: function (x) { var p = preset(); select(state.gamma, p ? x / (p.vertical_m * 1e3) : x); },
    equilibriaAt: function (gamma, hinf, w) {
      return equilibriaAt(lands[w === undefined ? current() : w], gamma, hinf);
    },
    current: current,
    state: state
  };
  (function waitForBokeh() {
    if (window.Bokeh && Bokeh.documents && Bokeh.documents.length && Bokeh.documents[0].get_model_by_name("map")) init();
    else setTimeout(waitForBokeh, 30);
  })();
})();
