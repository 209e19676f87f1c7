// flickervideo report: frame stepping, sortable tables, and the light selectors. No libraries.
"use strict";
(function () {
  // -- the video player: frame-accurate stepping ------------------------------------------------
  for (const player of document.querySelectorAll("[data-player]")) {
    const video = player.querySelector("video");
    const box = player.closest("section");
    const fps = parseFloat(player.dataset.fps);
    const frames = parseInt(player.dataset.frames, 10);
    const out = box.querySelector("output[data-frame]");
    if (!video || !(fps > 0)) continue;
    let frame = 0;
    const show = (k) => {
      frame = Math.max(0, Math.min(frames - 1, k));
      out.value = `frame ${frame} / ${frames - 1}  t = ${(frame / fps).toFixed(4)} s`;
      player.dataset.current = String(frame);
    };
    // the middle of frame k: a seek there shows frame k whatever the decoder's rounding
    const seek = (k) => { video.pause(); show(k); video.currentTime = (frame + 0.5) / fps; };
    // a frame's media time is its start, rounded to microseconds: round it, never floor it
    const fromTime = (t) => show(Math.floor(t * fps + 0.01));
    if ("requestVideoFrameCallback" in HTMLVideoElement.prototype) {
      const tick = (now, meta) => {
        show(Math.round(meta.mediaTime * fps));
        video.requestVideoFrameCallback(tick);
      };
      video.requestVideoFrameCallback(tick);
    }
    video.addEventListener("timeupdate", () => { if (!video.paused) fromTime(video.currentTime); });
    video.addEventListener("seeked", () => player.dataset.seeked = String(frame));
    const act = {
      prev: () => seek(frame - 1), next: () => seek(frame + 1),
      first: () => seek(0), last: () => seek(frames - 1),
      play: () => (video.paused ? video.play() : video.pause()),
    };
    for (const b of box.querySelectorAll("button[data-act]")) {
      b.addEventListener("click", () => act[b.dataset.act]());
    }
    const overlay = box.querySelector("input[data-overlay]");
    if (overlay) overlay.addEventListener("change", () => {
      player.querySelector("svg").style.display = overlay.checked ? "" : "none";
    });
    box.addEventListener("keydown", (e) => {
      const key = { ArrowLeft: "prev", ArrowRight: "next", Home: "first", End: "last", " ": "play" }[e.key];
      if (key) { e.preventDefault(); act[key](); }
    });
    window.flickervideoSeek = seek;  // for tests and the console: seek(k) shows frame k
    show(0);
  }

  // -- sortable tables: click a header; numbers sort as numbers, empty cells last ---------------
  for (const table of document.querySelectorAll("table[data-sortable]")) {
    const heads = Array.from(table.tHead.rows[0].cells);
    heads.forEach((th, col) => th.addEventListener("click", () => {
      const dir = th.getAttribute("aria-sort") === "ascending" ? "descending" : "ascending";
      heads.forEach((h) => h.removeAttribute("aria-sort"));
      th.setAttribute("aria-sort", dir);
      const sign = dir === "ascending" ? 1 : -1;
      const body = table.tBodies[0];
      const key = (tr) => tr.cells[col].dataset.v ?? tr.cells[col].textContent.trim();
      const rows = Array.from(body.rows);
      rows.sort((a, b) => {
        const x = key(a), y = key(b);
        if (x === "" || y === "") return (x === "") - (y === "");
        const nx = Number(x), ny = Number(y);
        const c = Number.isFinite(nx) && Number.isFinite(ny) ? nx - ny : x.localeCompare(y);
        return sign * c;
      });
      rows.forEach((r) => body.appendChild(r));
    }));
  }

  // -- selectors that show one of several figures (a light's banding view, ...) -----------------
  for (const sel of document.querySelectorAll("select[data-choose]")) {
    const group = document.querySelectorAll(`[data-choice="${sel.dataset.choose}"]`);
    const pick = () => group.forEach((el) => { el.hidden = el.dataset.value !== sel.value; });
    sel.addEventListener("change", pick);
    pick();
  }
})();
