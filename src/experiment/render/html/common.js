// What every navrec page shares: its data, SVG and element helpers, the tooltip, nice
// axis ticks, sortable tables, copying commands, and the ready mark the browser test and
// docs/pages_bench.py wait for. Plain ES2017, no library: the page fetches nothing.
"use strict";

const navrec = (() => {
  const data = JSON.parse(document.getElementById("navrec-data").textContent);
  const SVGNS = "http://www.w3.org/2000/svg";

  /** An SVG element with attributes, appended to `parent` when given. */
  function svg(tag, attrs, parent) {
    const e = document.createElementNS(SVGNS, tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (parent) parent.appendChild(e);
    return e;
  }

  /** An HTML element with attributes and text, appended to `parent` when given. */
  function el(tag, attrs, text, parent) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined && text !== null) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  const tip = document.getElementById("tooltip");

  function placeTip(evt) {
    const pad = 14;
    let x = evt.clientX + pad;
    let y = evt.clientY + pad;
    const w = tip.offsetWidth;
    const h = tip.offsetHeight;
    if (x + w > window.innerWidth - 4) x = Math.max(4, evt.clientX - w - pad);
    if (y + h > window.innerHeight - 4) y = Math.max(4, evt.clientY - h - pad);
    tip.style.left = x + "px";
    tip.style.top = y + "px";
  }

  function showTip(evt, lines) {
    tip.textContent = "";
    for (const l of lines) el("div", {}, l, tip);
    tip.hidden = false;
    placeTip(evt);
  }

  function hideTip() {
    tip.hidden = true;
  }

  /** Shows the lines `linesOf()` returns while the pointer is over `node`. */
  function hover(node, linesOf) {
    node.addEventListener("mouseenter", (e) => showTip(e, linesOf()));
    node.addEventListener("mousemove", placeTip);
    node.addEventListener("mouseleave", hideTip);
  }

  /** A linear map from [d0, d1] onto [r0, r1]. */
  function scale(d0, d1, r0, r1) {
    const k = d1 === d0 ? 0 : (r1 - r0) / (d1 - d0);
    return (v) => r0 + (v - d0) * k;
  }

  /** About `count` round tick values covering [lo, hi]. */
  function ticks(lo, hi, count) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / Math.max(1, count);
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
    const out = [];
    for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) {
      out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
    }
    return out;
  }

  /** `v` with `digits` decimals, or "-" for no number. */
  function fmt(v, digits) {
    return typeof v === "number" && isFinite(v) ? v.toFixed(digits) : "-";
  }

  /** `v` with a sign and `digits` decimals. */
  function signed(v, digits) {
    return (v > 0 ? "+" : "") + fmt(v, digits);
  }

  /** The value a cell sorts by: its data-sort, else its text; a number where it is one. */
  function sortKey(td) {
    const raw = td ? (td.dataset.sort !== undefined ? td.dataset.sort : td.textContent) : "";
    const n = parseFloat(raw);
    return raw.trim() !== "" && !isNaN(n) && isFinite(raw) ? n : raw.trim().toLowerCase();
  }

  /** Sorting by a column when its header is clicked (again: the other way round). */
  function sortable(table) {
    const heads = table.tHead ? Array.from(table.tHead.rows[0].cells) : [];
    heads.forEach((th, col) => {
      th.classList.add("sort");
      th.tabIndex = 0;
      const go = () => {
        const up = th.getAttribute("aria-sort") !== "ascending";
        heads.forEach((h) => h.removeAttribute("aria-sort"));
        th.setAttribute("aria-sort", up ? "ascending" : "descending");
        const body = table.tBodies[0];
        const rows = Array.from(body.rows);
        const keyed = rows.map((r, i) => [sortKey(r.cells[col]), i, r]);
        keyed.sort((a, b) => {
          const [x, y] = [a[0], b[0]];
          // Empty cells last either way; numbers before text.
          if (x === "" || y === "") return x === y ? a[1] - b[1] : x === "" ? 1 : -1;
          const c = typeof x === typeof y ? (x < y ? -1 : x > y ? 1 : 0) : typeof x === "number" ? -1 : 1;
          return (up ? c : -c) || a[1] - b[1];
        });
        for (const k of keyed) body.appendChild(k[2]);
      };
      th.addEventListener("click", go);
      th.addEventListener("keydown", (e) => {
        if (e.key === "Enter" || e.key === " ") {
          e.preventDefault();
          go();
        }
      });
    });
  }

  /** Copies `text`; where the clipboard API is missing or refused (a file:// page in some
   * browsers), through a selected text area. `button` says whether it worked. */
  function copy(text, button) {
    const said = (ok) => {
      const was = button.textContent;
      button.textContent = ok ? "copied" : "select and copy";
      setTimeout(() => (button.textContent = was), 1500);
    };
    const fallback = () => {
      const t = el("textarea", { readonly: "", class: "offscreen" }, text, document.body);
      t.select();
      let ok = false;
      try {
        ok = document.execCommand("copy");
      } catch (e) {
        ok = false;
      }
      t.remove();
      said(ok);
    };
    if (navigator.clipboard && navigator.clipboard.writeText) {
      navigator.clipboard.writeText(text).then(() => said(true), fallback);
    } else {
      fallback();
    }
  }

  /** Marks the page ready: every script has run (what the tests wait for). */
  function ready() {
    window.navrecReady = performance.now();
    document.body.dataset.ready = "true";
  }

  /** The approaches' colours, by number (the plots' palette). */
  const COLORS = ["#787878", "#d62728", "#ff7f0e", "#1f77b4", "#2ca02c", "#9467bd", "#17becf"];
  const color = (number) => COLORS[(Math.max(1, number) - 1) % COLORS.length];

  document.querySelectorAll("table.sortable").forEach(sortable);

  return { data, svg, el, hover, showTip, hideTip, scale, ticks, fmt, signed, copy, ready, color };
})();
