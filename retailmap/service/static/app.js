// retailmap pages: hover and click on the department map, the product finder, live run progress.
"use strict";
const retailmap = {
  storePage(objects) {
    const map = document.querySelector("#deptmap svg");
    const hover = document.getElementById("hover");
    const list = document.getElementById("productlist");
    if (map) {
      const spans = map.querySelectorAll("polygon.span");
      const describe = (el) => `${el.dataset.name}: ${Number(el.dataset.metres).toFixed(2)} m ` +
        `(side ${el.dataset.side}, ${el.dataset.start}-${el.dataset.end} m)`;
      spans.forEach((el) => {
        el.addEventListener("mouseenter", () => { hover.textContent = describe(el); });
        el.addEventListener("focus", () => { hover.textContent = describe(el); });
        el.addEventListener("click", () => {
          spans.forEach((s) => s.classList.remove("selected"));
          el.classList.add("selected");
          const side = Number(el.dataset.side), a = Number(el.dataset.start), b = Number(el.dataset.end);
          const here = objects.filter((o) => o.side === side && o.along >= a && o.along <= b)
            .sort((p, q) => p.along - q.along);
          list.replaceChildren(...here.map((o) => {
            const li = document.createElement("li");
            li.textContent = `${o.name} at ${o.along.toFixed(2)} m`;
            return li;
          }));
          if (!here.length) list.replaceChildren(Object.assign(document.createElement("li"), {textContent: "no product recognized here"}));
          hover.textContent = describe(el);
        });
      });
    }
    const form = document.getElementById("finder");
    if (form) {
      form.addEventListener("submit", async (ev) => {
        ev.preventDefault();
        const q = document.getElementById("q").value.trim();
        const out = document.getElementById("found");
        if (!q) return;
        const resp = await fetch(`/api/stores/${encodeURIComponent(form.dataset.store)}/find?q=${encodeURIComponent(q)}`);
        const hits = resp.ok ? (await resp.json()).places : [];
        map && map.querySelectorAll(".found-mark").forEach((m) => m.remove());
        out.replaceChildren(...hits.slice(0, 10).map((h) => {
          const li = document.createElement("li");
          li.textContent = h.summary || `${h.name} (side ${h.side_id})`;
          if (map && h.pixel) {
            const c = document.createElementNS("http://www.w3.org/2000/svg", "circle");
            c.setAttribute("cx", h.pixel[0]); c.setAttribute("cy", h.pixel[1]); c.setAttribute("r", 9);
            c.setAttribute("class", "found-mark"); map.appendChild(c);
          }
          return li;
        }));
        if (!hits.length) out.replaceChildren(Object.assign(document.createElement("li"), {textContent: "not found"}));
      });
    }
  },
  runPage(runId) {
    const tick = async () => {
      const resp = await fetch(`/api/runs/${runId}`);
      if (!resp.ok) return;
      const r = await resp.json();
      const st = document.getElementById("status");
      st.textContent = r.status; st.className = `status ${r.status}`;
      const bar = document.getElementById("bar");
      bar.max = r.progress.frames_total || 1; bar.value = r.progress.frames_done;
      document.getElementById("frames").textContent = r.progress.text;  // "loading library", then "12 / 300 frames"
      document.getElementById("error").textContent = r.error || "";
      if (r.links.files) {
        document.getElementById("files").replaceChildren(...Object.entries(r.links.files).map(([name, href]) => {
          const li = document.createElement("li"); const a = document.createElement("a");
          a.href = href; a.textContent = name; li.appendChild(a); return li;
        }));
      }
      if (r.status === "queued" || r.status === "running") setTimeout(tick, 1000);
    };
    tick();
  },
};
