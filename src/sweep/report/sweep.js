// sweep.html: a heatmap over the sweep's axes for every comparison (or, in a train sweep,
// every outcome), and parallel coordinates over the axes and outcomes whose brushes filter
// the points, from the data embedded in the page (navrec.data, see sweep/report/html.rs).
(() => {
  const { data, svg, el, hover, scale, ticks, fmt, signed } = navrec;
  const axes = data.axes;
  const points = data.points;
  /** Which points the brushes keep (all of them without a brush). */
  let kept = points.map(() => true);

  /** A point's options as lines: its axes' values. */
  function optionLines(p) {
    return axes.map((a, k) => `${a.name} = ${p.ax[k] === null ? "?" : a.values[p.ax[k]]}`);
  }

  /** The heatmap grids: x and y the first two varied axes, one facet per value of the rest. */
  const [xAxisIx, yAxisIx] = [data.varied[0], data.varied[1]];
  const facetAxes = data.varied.slice(2);
  const facetOf = (p) => facetAxes.map((k) => `${axes[k].name}=${axes[k].values[p.ax[k]]}`).join(" ");
  const xs = xAxisIx === undefined ? points.map((p) => p.id) : axes[xAxisIx].values;
  const ys = yAxisIx === undefined ? [""] : axes[yAxisIx].values;
  const cellOf = (p, i) => [xAxisIx === undefined ? i : p.ax[xAxisIx], yAxisIx === undefined ? 0 : p.ax[yAxisIx]];

  const heatCells = [];

  /** One heatmap: `paint(pointIndex)` gives a cell's class, fill and lines, or null. */
  function heatmap(parent, title, facet, paint, attrs) {
    const cw = Math.max(3, Math.min(48, Math.floor(640 / xs.length)));
    const ch = Math.max(3, Math.min(32, Math.floor(420 / ys.length)));
    const [l, t] = [yAxisIx === undefined ? 20 : 120, 40];
    const w = l + cw * xs.length + 20;
    const h = t + ch * ys.length + 56;
    const fig = el("figure", Object.assign({ class: "heatmap", "data-facet": facet }, attrs), null, parent);
    const root = svg("svg", { viewBox: `0 0 ${w} ${h}`, width: w, height: h }, fig);
    svg("text", { x: 4, y: 16, class: "title" }, root).textContent = facet ? `${title} (${facet})` : title;
    // Every label where there is room for it, else every k-th.
    const widest = Math.max(...xs.map((v) => String(v).length));
    const xStep = Math.max(1, Math.ceil((widest * 6 + 6) / cw));
    xs.forEach((v, i) => {
      if (i % xStep) return;
      svg("text", { x: l + cw * (i + 0.5), y: t + ch * ys.length + 14, "text-anchor": "middle" }, root).textContent = v;
    });
    const yStep = Math.max(1, Math.ceil(14 / ch));
    ys.forEach((v, j) => {
      if (j % yStep) return;
      svg("text", { x: l - 6, y: t + ch * (ys.length - j - 0.5) + 4, "text-anchor": "end" }, root).textContent = v;
    });
    if (xAxisIx !== undefined) {
      svg("text", { x: l + (cw * xs.length) / 2, y: t + ch * ys.length + 34, "text-anchor": "middle", class: "label" }, root).textContent = axes[xAxisIx].name;
    }
    if (yAxisIx !== undefined) {
      svg("text", { x: 4, y: t - 6, class: "label" }, root).textContent = `${axes[yAxisIx].name} (up)`;
    }
    points.forEach((p, i) => {
      if (facetOf(p) !== facet) return;
      const [cx, cy] = cellOf(p, i);
      if (cx === null || cy === null) return;
      const look = paint(i);
      if (!look) return;
      const link = p.href ? svg("a", { href: p.href }, root) : root;
      const r = svg("rect", {
        x: l + cw * cx, y: t + ch * (ys.length - 1 - cy), width: cw, height: ch,
        class: `cell ${look.cls}`, "data-point": p.id,
      }, link);
      if (look.fill) r.setAttribute("fill", look.fill);
      hover(r, () => look.lines.concat(p.state === "done" ? optionLines(p).concat([`command: ${p.command}`]) : optionLines(p).concat([`error: ${p.error || p.state}`, `rerun: ${p.command}`])));
      heatCells.push([r, i]);
    });
  }

  /** The look of a point that did not finish. */
  const failedLook = (p) => ({ cls: "failed", lines: [`point ${p.id}: ${p.state}`] });

  function heatmaps() {
    const box = document.getElementById("heatmap-plots");
    const facets = [...new Set(points.map(facetOf))].sort();
    const VERDICT = { "first-faster": "the first is faster", "second-faster": "the second is faster", "cannot-tell": "cannot tell" };
    for (const c of data.comparisons) {
      const at = new Map(c.cells.map((x) => [x[0], x]));
      const title = `N = ${c.n}: A${c.first_number} ${c.first} - A${c.second_number} ${c.second}`;
      for (const f of facets) {
        heatmap(box, title, f, (i) => {
          const p = points[i];
          if (p.state !== "done") return failedLook(p);
          const x = at.get(i);
          if (!x) return null;
          return { cls: `v-${x[4]}`, lines: [`point ${p.id}`, `${title}: ${signed(x[1], 1)} s, 95 % [${signed(x[2], 1)}, ${signed(x[3], 1)}]`, VERDICT[x[4]]] };
        }, { "data-n": c.n, "data-first": c.first_number, "data-second": c.second_number });
      }
    }
    if (data.comparisons.length > 0) return;
    // No comparisons (a train sweep): each outcome on a blue-to-red scale.
    data.dims.forEach((d, k) => {
      const vals = points.map((p) => p.v[k]).filter((v) => typeof v === "number");
      const s = scale(Math.min(...vals), Math.max(...vals), 0, 1);
      for (const f of facets) {
        heatmap(box, `${d}: ${data.metric}`, f, (i) => {
          const p = points[i];
          if (p.state !== "done") return failedLook(p);
          const v = p.v[k];
          if (typeof v !== "number") return null;
          const u = vals.length > 1 ? s(v) : 0.5;
          return { cls: "value", fill: `rgb(${Math.round(255 * u)},${Math.round(80 + 100 * (1 - u))},${Math.round(255 * (1 - u))})`, lines: [`point ${p.id}`, `${d}: ${data.metric} = ${v}`] };
        }, { "data-dim": d });
      }
    });
  }

  /** The parallel coordinates: one vertical axis per varied axis and per outcome. */
  const dims = [];
  data.varied.forEach((k) => dims.push({ name: axes[k].name, values: points.map((p) => p.ax[k]), labels: axes[k].values }));
  data.dims.forEach((d, k) => dims.push({ name: `${d}`, values: points.map((p) => p.v[k]) }));
  data.comparisons.forEach((c) => {
    const v = points.map(() => null);
    for (const x of c.cells) v[x[0]] = x[1];
    dims.push({ name: `N = ${c.n}: A${c.first_number} - A${c.second_number} s`, values: v });
  });
  const PH = 320;
  const [PT, PB] = [34, 28];
  let canvas = null;
  let place = [];

  function parallel() {
    const box = document.getElementById("parallel-plot");
    if (dims.length === 0) {
      el("p", {}, "No axis varies and no outcome was found.", box);
      return;
    }
    const gap = Math.max(110, Math.min(200, Math.floor(1100 / dims.length)));
    const W = 60 + gap * (dims.length - 1) + 60;
    const wrap = el("div", { class: "parallel", style: `width:${W}px;height:${PH}px` }, null, box);
    canvas = el("canvas", { width: W, height: PH }, null, wrap);
    const root = svg("svg", { width: W, height: PH, viewBox: `0 0 ${W} ${PH}` }, wrap);
    place = dims.map((d, j) => {
      const x = 60 + gap * j;
      const nums = d.values.filter((v) => typeof v === "number");
      const [lo, hi] = d.labels ? [0, Math.max(1, d.labels.length - 1)] : [Math.min(...nums), Math.max(...nums)];
      const y = scale(lo, hi === lo ? lo + 1 : hi, PH - PB, PT);
      const g = svg("g", { class: "paxis", "data-dim": j, "data-name": d.name }, root);
      svg("text", { x, y: 14, "text-anchor": "middle", class: "title" }, g).textContent = d.name;
      svg("line", { x1: x, x2: x, y1: PT, y2: PH - PB }, g);
      const labels = d.labels ? d.labels.map((l, i) => [i, l]) : nums.length ? ticks(lo, hi, 5).map((t) => [t, String(+t.toPrecision(5))]) : [];
      const step = Math.max(1, Math.ceil(labels.length / 12));
      labels.forEach(([v, l], i) => {
        if (i % step === 0) svg("text", { x: x - 6, y: y(v) + 4, "text-anchor": "end" }, g).textContent = l;
      });
      const band = svg("rect", { x: x - 12, y: PT - 4, width: 24, height: PH - PB - PT + 8, class: "band", "data-dim": j }, g);
      const brush = svg("rect", { x: x - 9, width: 18, y: 0, height: 0, class: "brush" }, g);
      brushing(band, brush, j);
      return { x, y, range: null, brush };
    });
    draw();
  }

  /** Dragging on an axis' band sets its range; a click without a drag clears it. */
  function brushing(band, brush, j) {
    band.addEventListener("mousedown", (e) => {
      e.preventDefault();
      const top = band.ownerSVGElement.getBoundingClientRect().top;
      const y0 = e.clientY - top;
      const move = (m) => {
        const y1 = m.clientY - top;
        const [a, b] = [Math.max(PT, Math.min(y0, y1)), Math.min(PH - PB, Math.max(y0, y1))];
        brush.setAttribute("y", a);
        brush.setAttribute("height", Math.max(0, b - a));
        place[j].range = b - a > 3 ? [a, b] : null;
      };
      const up = (m) => {
        move(m);
        if (!place[j].range) brush.setAttribute("height", 0);
        window.removeEventListener("mousemove", move);
        window.removeEventListener("mouseup", up);
        filter();
      };
      window.addEventListener("mousemove", move);
      window.addEventListener("mouseup", up);
    });
  }

  /** Applies the brushes: the lines, the heatmap cells, the table rows and the count. */
  function filter() {
    kept = points.map((p, i) => place.every((pl, j) => {
      if (!pl.range) return true;
      const v = dims[j].values[i];
      if (typeof v !== "number") return false;
      const y = pl.y(v);
      return y >= pl.range[0] && y <= pl.range[1];
    }));
    draw();
    for (const [r, i] of heatCells) r.classList.toggle("dim", !kept[i]);
    const rows = document.querySelectorAll("#points-table tbody tr");
    const byId = new Map(points.map((p, i) => [p.id, i]));
    rows.forEach((r) => (r.hidden = !kept[byId.get(r.dataset.point)]));
    const n = kept.filter(Boolean).length;
    document.getElementById("selected-count").textContent = `${n} of ${points.length} points selected`;
  }

  /** The lines: kept ones in colour over the others in grey. */
  function draw() {
    if (!canvas) return;
    const g = canvas.getContext("2d");
    g.clearRect(0, 0, canvas.width, canvas.height);
    g.lineWidth = points.length > 2000 ? 0.6 : 1.4;
    for (const pass of [false, true]) {
      g.strokeStyle = pass ? "rgba(31,119,180,0.55)" : "rgba(180,180,180,0.35)";
      g.beginPath();
      points.forEach((p, i) => {
        if (kept[i] !== pass) return;
        let on = false;
        dims.forEach((d, j) => {
          const v = d.values[i];
          if (typeof v !== "number") {
            on = false;
            return;
          }
          const [x, y] = [place[j].x, place[j].y(v)];
          if (on) g.lineTo(x, y);
          else g.moveTo(x, y);
          on = true;
        });
      });
      g.stroke();
    }
  }

  document.getElementById("clear-brushes").addEventListener("click", () => {
    for (const pl of place) {
      pl.range = null;
      pl.brush.setAttribute("height", 0);
    }
    filter();
  });

  heatmaps();
  parallel();
  filter();
  navrec.ready();
})();
