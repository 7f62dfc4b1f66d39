// report.html: the forest plot of the paired comparisons, the paths of the chosen scenario,
// the training curves, and the runs table's filters and copy buttons, all from the data
// embedded in the page (navrec.data, see html/report.rs).
(() => {
  const { data, svg, el, hover, scale, ticks, fmt, signed, color } = navrec;
  const VERDICT = {
    "first-faster": (c) => `A${c.first_number} faster`,
    "second-faster": (c) => `A${c.second_number} faster`,
    "cannot-tell": () => "cannot tell",
  };

  /** An x axis with ticks along `y` of an SVG, over [lo, hi] mapped by `x`. */
  function xAxis(root, x, lo, hi, y, label) {
    const g = svg("g", { class: "axis" }, root);
    svg("line", { x1: x(lo), x2: x(hi), y1: y, y2: y }, g);
    for (const t of ticks(lo, hi, 6)) {
      svg("line", { x1: x(t), x2: x(t), y1: y, y2: y + 4 }, g);
      svg("text", { x: x(t), y: y + 16, "text-anchor": "middle" }, g).textContent = String(+t.toFixed(6));
    }
    svg("text", { x: (x(lo) + x(hi)) / 2, y: y + 32, "text-anchor": "middle", class: "label" }, g).textContent = label;
  }

  /** Every comparison at every N: its mean difference and 95 % interval, coloured by verdict. */
  function forest() {
    const box = document.getElementById("forest");
    const cs = data.comparisons;
    if (!box || cs.length === 0) {
      if (box) el("p", {}, "No pair of approaches ran on the same scenarios.", box);
      return;
    }
    const ns = [...new Set(cs.map((c) => c.obstacles))];
    const rowH = 20;
    const top = 12;
    const left = 230;
    const width = 780;
    const rows = cs.length + ns.length;
    const height = top + rows * rowH + 44;
    const lo = Math.min(0, ...cs.map((c) => c.interval.lo_s));
    const hi = Math.max(0, ...cs.map((c) => c.interval.hi_s));
    const pad = (hi - lo) * 0.05 || 1;
    const x = scale(lo - pad, hi + pad, left, width - 16);
    const root = svg("svg", { viewBox: `0 0 ${width} ${height}`, width, height, class: "forest" }, box);
    const bottom = top + rows * rowH;
    svg("line", { class: "zero", x1: x(0), x2: x(0), y1: top - 6, y2: bottom, "data-x": x(0) }, root);
    let row = 0;
    for (const n of ns) {
      svg("text", { x: 8, y: top + row * rowH + 14, class: "group" }, root).textContent = `N = ${n}`;
      row += 1;
      for (const c of cs.filter((c) => c.obstacles === n)) {
        const i = c.interval;
        const y = top + row * rowH + 10;
        const g = svg("g", {
          class: `mark v-${i.verdict}`,
          "data-n": n,
          "data-first": c.first_number,
          "data-second": c.second_number,
          "data-verdict": i.verdict,
        }, root);
        svg("rect", { x: 0, y: y - rowH / 2, width, height: rowH, class: "hit" }, g);
        svg("text", { x: 24, y: y + 4 }, g).textContent = `A${c.first_number} ${c.first} - A${c.second_number} ${c.second}`;
        svg("line", { class: "ci", x1: x(i.lo_s), x2: x(i.hi_s), y1: y, y2: y }, g);
        svg("circle", { class: "mean", cx: x(i.mean_s), cy: y, r: 4.5 }, g);
        hover(g, () => [
          `N = ${n}: A${c.first_number} ${c.first} - A${c.second_number} ${c.second}`,
          `mean difference ${signed(i.mean_s, 1)} s over ${i.n} scenarios`,
          `95 % interval [${signed(i.lo_s, 1)}, ${signed(i.hi_s, 1)}] s`,
          VERDICT[i.verdict](c),
        ]);
        row += 1;
      }
    }
    xAxis(root, x, lo - pad, hi + pad, bottom + 4, "first minus second, s (left of 0: the first is faster)");
    const legend = el("ul", { class: "legend" }, null, box);
    for (const [cls, text] of [["first-faster", "first faster"], ["second-faster", "second faster"], ["cannot-tell", "cannot tell"]]) {
      const li = el("li", { class: `v-${cls}` }, null, legend);
      el("span", { class: "swatch" }, null, li);
      li.appendChild(document.createTextNode(text));
    }
  }

  /** The paths of the scenario `index` under every approach, with its obstacles. */
  function drawPaths(index) {
    const root = document.getElementById("paths-svg");
    const legend = document.getElementById("paths-legend");
    const sc = data.scenarios[index];
    if (!root || !sc) return;
    const size = 600;
    const m = 24;
    const f = data.field_m;
    const X = scale(0, f, m, size - m);
    const Y = scale(0, f, size - m, m);
    const k = (size - 2 * m) / f;
    root.textContent = "";
    legend.textContent = "";
    root.setAttribute("viewBox", `0 0 ${size} ${size}`);
    root.dataset.scenario = `${sc.n}-${sc.seed}`;
    svg("rect", { x: X(0), y: Y(f), width: f * k, height: f * k, class: "field" }, root);
    const points = (xy) => {
      const p = [];
      for (let i = 0; i + 1 < xy.length; i += 2) p.push(`${X(xy[i]).toFixed(1)},${Y(xy[i + 1]).toFixed(1)}`);
      return p.join(" ");
    };
    for (const o of sc.obstacles) {
      const g = svg("g", { class: "obstacle" }, root);
      svg("polyline", { points: points(o.xy) }, g);
      svg("circle", { cx: X(o.xy[0]), cy: Y(o.xy[1]), r: Math.max(1, o.r * k) }, g);
      svg("text", { x: X(o.xy[0]), y: Y(o.xy[1]) + 4, "text-anchor": "middle" }, g).textContent = o.id;
    }
    for (const r of sc.runs) {
      const g = svg("g", { class: "run", "data-approach": r.approach_number, "data-outcome": r.outcome }, root);
      const c = color(r.approach_number);
      svg("polyline", { points: points(r.xy), stroke: c, class: "path" }, g);
      svg("polyline", { points: points(r.xy), class: "hit" }, g);
      if (r.collision) {
        const [cx, cy] = [X(r.collision[0]), Y(r.collision[1])];
        svg("path", { d: `M${cx - 6},${cy - 6}L${cx + 6},${cy + 6}M${cx - 6},${cy + 6}L${cx + 6},${cy - 6}`, stroke: c, class: "cross" }, g);
      }
      const label = data.approaches[r.approach_number] || r.approach;
      const lines = () => [label, `${r.outcome}, ${fmt(r.travel_time_s, 1)} s`, r.file];
      hover(g, lines);
      const li = el("li", {}, null, legend);
      el("span", { class: "swatch", style: `background:${c}` }, null, li);
      li.appendChild(document.createTextNode(`${label}: ${r.outcome}, ${fmt(r.travel_time_s, 1)} s`));
      hover(li, lines);
      li.addEventListener("mouseenter", () => g.classList.add("lit"));
      li.addEventListener("mouseleave", () => g.classList.remove("lit"));
    }
    for (const [p, name] of [[data.start, "S"], [data.goal, "G"]]) {
      svg("circle", { cx: X(p[0]), cy: Y(p[1]), r: 5, class: "endpoint" }, root);
      svg("text", { x: X(p[0]) + (name === "S" ? 9 : -18), y: Y(p[1]) + 5, class: "endpoint" }, root).textContent = name;
    }
  }

  function paths() {
    const pick = document.getElementById("scenario");
    if (!pick) return;
    pick.addEventListener("change", () => drawPaths(Number(pick.value)));
    drawPaths(Number(pick.value));
  }

  /** One small line chart of `ys` against `xs`. */
  function lineChart(parent, xs, ys, title, unit, c) {
    const w = 300;
    const h = 190;
    const [l, r, t, b] = [52, 10, 22, 40];
    const vals = ys.filter((v) => typeof v === "number");
    if (vals.length === 0) return;
    let lo = Math.min(...vals);
    let hi = Math.max(...vals);
    const pad = (hi - lo) * 0.1 || Math.abs(hi) * 0.1 || 1;
    [lo, hi] = [lo - pad, hi + pad];
    const x = scale(Math.min(...xs), Math.max(...xs), l, w - r);
    const y = scale(lo, hi, h - b, t);
    const root = svg("svg", { viewBox: `0 0 ${w} ${h}`, width: w, height: h, class: "curve" }, parent);
    svg("text", { x: l, y: 14, class: "label" }, root).textContent = title;
    for (const v of ticks(lo, hi, 4)) {
      svg("line", { x1: l, x2: w - r, y1: y(v), y2: y(v), class: "grid" }, root);
      svg("text", { x: l - 4, y: y(v) + 4, "text-anchor": "end" }, root).textContent = String(+v.toPrecision(4));
    }
    xAxis(root, x, Math.min(...xs), Math.max(...xs), h - b, unit);
    const pts = xs.map((v, i) => (typeof ys[i] === "number" ? `${x(v).toFixed(1)},${y(ys[i]).toFixed(1)}` : null)).filter(Boolean);
    svg("polyline", { points: pts.join(" "), stroke: c, class: "path" }, root);
  }

  function training() {
    const box = document.getElementById("training-plots");
    if (!box) return;
    const number = { "nn-flc": 3, "ga-flc": 4, "ga-anfis": 5 };
    for (const t of data.trainings) {
      const fig = el("figure", { class: "training", "data-approach": t.approach, "data-n": t.n }, null, box);
      el("figcaption", {}, `${t.approach}, N = ${t.n} (${t.source})`, fig);
      const c = color(number[t.approach] || 1);
      lineChart(fig, t.iteration, t.deviation_error, "average deviation error", t.unit, c);
      lineChart(fig, t.iteration, t.accel_error, "average acceleration error", t.unit, c);
      lineChart(fig, t.iteration, t.mean_travel_time_s, "mean training travel time (s)", t.unit, c);
    }
  }

  /** The runs table's filters (approach, N, outcome) and copy buttons. */
  function runs() {
    const table = document.getElementById("runs-table");
    if (!table) return;
    const filters = Array.from(document.querySelectorAll("select.filter"));
    const count = document.getElementById("runs-count");
    const rows = Array.from(table.tBodies[0].rows);
    const apply = () => {
      let shown = 0;
      for (const r of rows) {
        const ok = filters.every((f) => f.value === "" || r.dataset[f.dataset.key] === f.value);
        r.hidden = !ok;
        shown += ok ? 1 : 0;
      }
      count.textContent = `${shown} of ${rows.length} runs shown`;
    };
    filters.forEach((f) => f.addEventListener("change", apply));
    apply();
    table.addEventListener("click", (e) => {
      const b = e.target.closest("button.copy");
      if (!b) return;
      const cmds = Array.from(b.closest("tr").querySelectorAll("td.cmds code")).map((c) => c.textContent);
      navrec.copy(cmds.join("\n"), b);
    });
  }

  forest();
  paths();
  training();
  runs();
  navrec.ready();
})();
