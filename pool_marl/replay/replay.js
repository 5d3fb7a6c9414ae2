// Replay of one recorded game: draws the table on a canvas and animates each shot from
// its sampled trajectory (see pool_marl/replay/data.py for the data layout).
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  const T = D.table, R = T.R, U = D.units, shots = D.shots, N = shots.length;
  const [X0, Y0, X1, Y1] = T.extent;
  const S = 340; // pixels per metre
  const W = (Y1 - Y0) * S, H = (X1 - X0) * S;
  const COL = {
    cloth: "#267a4e", cushion: "#185c38", rail: "#683c1e", railEdge: "#462612",
    pocket: "#0c0c0c", diamond: "#ece4c8", white: "#fafaf4", edge: "#141414", ink: "#0c0c0c",
  };
  // tables[k]: the table after k shots (tables[0] is the initial one)
  const tables = [D.initial].concat(shots.map((s) => s.after));

  const canvas = document.getElementById("table");
  const ctx = canvas.getContext("2d");
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(W * dpr);
  canvas.height = Math.round(H * dpr);
  canvas.style.width = W + "px";
  canvas.style.height = H + "px";
  ctx.scale(dpr, dpr);

  let p = 0; // shots completed on the table shown
  let anim = null; // {i, t}: shot i in motion, t seconds into it
  let playing = false;
  let stopAt = null; // stop playing once p reaches this
  let hold = 0; // real seconds to wait between two shots
  let speed = 1;
  let lastTs = null;
  let dirty = true;

  const px = (x, y) => [(y - Y0) * S, (x - X0) * S];

  function trackAt(s, b, f) {
    const tr = s.tracks[b];
    const n = tr.length / 2;
    const pf = s.pocketed_frame[b];
    if (pf !== undefined && f >= pf) return null;
    const i = Math.floor(f);
    if (i >= n - 1) return [tr[2 * n - 2] / U, tr[2 * n - 1] / U];
    const a = f - i;
    return [(tr[2 * i] * (1 - a) + tr[2 * i + 2] * a) / U,
            (tr[2 * i + 1] * (1 - a) + tr[2 * i + 3] * a) / U];
  }

  function balls() {
    if (!anim) return tables[p];
    const s = shots[anim.i], f = anim.t / s.dt, out = {};
    const before = s.placed ? Object.assign({}, tables[anim.i], { cue: s.placed }) : tables[anim.i];
    for (const b of Object.keys(before)) {
      if (b in s.tracks) {
        const q = trackAt(s, b, f);
        if (q) out[b] = q;
      } else {
        out[b] = before[b];
      }
    }
    return out;
  }

  // -- drawing -------------------------------------------------------------------------
  function poly(pts, fill) {
    ctx.beginPath();
    pts.forEach(([x, y], k) => { const [c, r] = px(x, y); k ? ctx.lineTo(c, r) : ctx.moveTo(c, r); });
    ctx.closePath();
    ctx.fillStyle = fill;
    ctx.fill();
  }
  function ring(x, y, r, stroke, dashed) { // the called pocket; where the cue ball will be placed
    const [c, rr] = px(x, y);
    ctx.save();
    ctx.beginPath();
    ctx.arc(c, rr, r * S, 0, 2 * Math.PI);
    ctx.strokeStyle = stroke;
    ctx.lineWidth = 2;
    if (dashed) ctx.setLineDash([4, 3]);
    ctx.stroke();
    ctx.restore();
  }
  function rect(x0, y0, x1, y1, fill) { poly([[x0, y0], [x0, y1], [x1, y1], [x1, y0]], fill); }
  function disc(x, y, r, fill) {
    const [c, rr] = px(x, y);
    ctx.beginPath();
    ctx.arc(c, rr, r * S, 0, 2 * Math.PI);
    ctx.fillStyle = fill;
    ctx.fill();
  }

  function drawTable() {
    rect(X0, Y0, X1, Y1, COL.railEdge);
    rect(X0 + 0.008, Y0 + 0.008, X1 - 0.008, Y1 - 0.008, COL.rail);
    rect(...T.cloth, COL.cloth);
    T.cushions.forEach((c) => poly(c, COL.cushion));
    Object.values(T.pockets).forEach(([x, y, r]) => disc(x, y, r, COL.pocket));
    T.diamonds.forEach(([x, y]) => disc(x, y, 0.006, COL.diamond));
  }

  function drawPath(s, b, upto, alpha) {
    const tr = s.tracks[b];
    let n = tr.length / 2;
    const pf = s.pocketed_frame[b];
    if (pf !== undefined) n = Math.min(n, pf + 1);
    n = Math.min(n, Math.floor(upto) + 1);
    if (n < 2) return;
    ctx.save();
    ctx.globalAlpha = alpha;
    ctx.strokeStyle = D.palette[b].path;
    ctx.lineWidth = 1.6;
    ctx.lineJoin = "round";
    if (D.palette[b].stripe) ctx.setLineDash([0.03 * S, 0.03 * S]);
    ctx.beginPath();
    for (let k = 0; k < n; k++) {
      const [c, r] = px(tr[2 * k] / U, tr[2 * k + 1] / U);
      k ? ctx.lineTo(c, r) : ctx.moveTo(c, r);
    }
    ctx.stroke();
    ctx.restore();
  }

  function drawBall(b, x, y) {
    const [c, r] = px(x, y);
    const rad = R * S, pal = D.palette[b];
    ctx.save();
    ctx.beginPath();
    ctx.arc(c, r, rad, 0, 2 * Math.PI);
    if (pal.stripe) {
      ctx.fillStyle = COL.white;
      ctx.fill();
      ctx.clip();
      ctx.fillStyle = pal.colour;
      ctx.fillRect(c - rad, r - 0.55 * rad, 2 * rad, 1.1 * rad);
    } else {
      ctx.fillStyle = pal.colour;
      ctx.fill();
    }
    ctx.restore();
    ctx.beginPath();
    ctx.arc(c, r, rad, 0, 2 * Math.PI);
    ctx.strokeStyle = COL.edge;
    ctx.lineWidth = 1;
    ctx.stroke();
    if (b === "cue") return;
    ctx.beginPath();
    ctx.arc(c, r, 0.58 * rad, 0, 2 * Math.PI);
    ctx.fillStyle = COL.white;
    ctx.fill();
    ctx.fillStyle = COL.ink;
    ctx.font = `${Math.round(0.9 * rad)}px sans-serif`;
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillText(b, c, r + 0.5);
  }

  function draw() {
    ctx.clearRect(0, 0, W, H);
    drawTable();
    if (anim) {
      const s = shots[anim.i];
      Object.keys(s.tracks).forEach((b) => drawPath(s, b, anim.t / s.dt, 0.9));
    } else if (p > 0) {
      const s = shots[p - 1];
      Object.keys(s.tracks).forEach((b) => drawPath(s, b, Infinity, 0.55));
    }
    const next = anim ? shots[anim.i] : shots[p];
    if (next && next.called) ring(...T.pockets[next.called].slice(0, 2), T.pockets[next.called][2] + 0.01, "#ffd24a");
    if (next && next.placed && !anim) ring(next.placed[0], next.placed[1], R, COL.white, true);
    const bs = balls();
    D.balls.filter((b) => b in bs && b !== "8").concat("8" in bs ? ["8"] : [])
      .forEach((b) => drawBall(b, bs[b][0], bs[b][1]));
    canvas.dataset.shot = String(p);
    canvas.dataset.animating = anim ? "1" : "0";
    updateText();
  }

  // -- text ----------------------------------------------------------------------------
  const g = D.game;
  const who = (seat) => `${seat} (${g.players[seat] || seat})`;
  const groupOf = (seat) => g.groups[seat] || "open";
  const fmt = (v, d) => Number(v).toFixed(d);
  const leftText = (l) => `${l.solid} solid · ${l.stripe} stripe${l["8"] ? "" : " · 8 down"}`;
  const result = () => g.winner ? `${who(g.winner)} wins (${g.end})` : (g.end ? `draw (${g.end})` : "unfinished");

  function updateText() {
    const status = document.getElementById("status");
    const clock = document.getElementById("clock");
    if (anim) {
      const s = shots[anim.i];
      status.textContent = `shot ${s.n}/${N}: ${who(s.agent)} shooting`;
      clock.textContent = `t = ${fmt(Math.min(anim.t, s.duration), 2)} s / ${fmt(s.duration, 2)} s`;
    } else if (p < N) {
      const l = p ? shots[p - 1].left : D.initial_left;
      const restored = p && shots[p - 1].fouls.length ? " (foul: table restored)" : "";
      status.textContent = `after ${p}/${N} shots${restored}: ${who(shots[p].agent)} to shoot · ${leftText(l)}`;
      clock.textContent = "";
    } else {
      status.textContent = `game over after ${N} shots: ${result()}`;
      clock.textContent = "";
    }
    document.getElementById("play").innerHTML = playing ? "&#10074;&#10074; pause" : "&#9654; play";
    const cur = anim ? anim.i : p - 1;
    rows.forEach((tr, k) => {
      tr.classList.toggle("current", k === cur);
      tr.classList.toggle("done", k < p);
      tr.classList.toggle("todo", k >= p && k !== cur);
    });
  }

  const rows = shots.map((s, k) => {
    const tr = document.createElement("tr");
    const a = s.action;
    const cells = [
      [String(s.n), "num"],
      [`P${s.agent.slice(-1)} ${s.player}`, "player"],
      [`${fmt(a.V0, 2)} ${fmt(a.phi, 2)} ${fmt(a.theta, 2)} ${fmt(a.a, 3)} ${fmt(a.b, 3)}` +
        (s.placed ? ` · cue placed (${fmt(s.placed[0], 3)}, ${fmt(s.placed[1], 3)})` : "") +
        (s.called ? ` · 8 called ${s.called}` : ""), "act"],
      [s.pocketed.length ? s.pocketed.map(([b, q]) => `${b}@${q}`).join(", ") : "–", ""],
      [s.fouls.join(", ") + (s.error ? " (sim error)" : ""), "foul"],
      [`${s.left.solid} / ${s.left.stripe}` + (s.end ? ` · ${s.winner === null ? "draw" : "P" + s.winner + " wins"} (${s.end})` : ""), ""],
    ];
    cells.forEach(([text, cls]) => {
      const td = document.createElement("td");
      td.textContent = text;
      if (cls) td.className = cls;
      if (cls === "player") td.title = text;
      tr.appendChild(td);
    });
    tr.className = s.agent === "player_0" ? "seat0" : "seat1";
    tr.dataset.shot = String(s.n);
    tr.title = `first contact: ${s.first_contact || "none"}; requested: ` +
      (s.requested ? s.requested.map((v) => fmt(v, 3)).join(" ") : "?");
    tr.addEventListener("click", () => playShot(k));
    return tr;
  });
  const tbody = document.querySelector("#shots tbody");
  rows.forEach((r) => tbody.appendChild(r));

  document.getElementById("summary").textContent =
    `P0 = ${who("player_0")}: ${groupOf("player_0")}, breaks · P1 = ${who("player_1")}: ${groupOf("player_1")} · ` +
    `rules ${g.rules} · noise ${g.noise ? "on" : "off"} · seed ${g.seed} · ${N} shots · ${result()}`;
  if (D.warnings.length) {
    const w = document.getElementById("warnings");
    w.hidden = false;
    w.textContent = "Re-simulation differs from the record: " + D.warnings.join("; ");
  }

  // -- control -------------------------------------------------------------------------
  function touch() { draw(); dirty = false; }
  function play() {
    if (!anim && p >= N) p = 0;
    playing = true; stopAt = null; hold = 0; touch();
  }
  function pause() { playing = false; touch(); }
  function next() { p = Math.min(N, p + 1); anim = null; playing = false; touch(); }
  function prev() { if (anim) anim = null; else p = Math.max(0, p - 1); playing = false; touch(); }
  function seek(k) { p = Math.max(0, Math.min(N, k)); anim = null; playing = false; touch(); }
  // frozen at fraction `frac` of shot k (0-based); frac >= 1 is the table after it
  function seekTime(k, frac) {
    k = Math.max(0, Math.min(N - 1, k));
    if (frac >= 1) return seek(k + 1);
    p = k; anim = { i: k, t: Math.max(0, frac) * shots[k].duration }; playing = false; touch();
  }
  function playShot(k) { p = k; anim = { i: k, t: 0 }; playing = true; stopAt = k + 1; touch(); }

  function tick(ts) {
    const dt = lastTs === null ? 0 : Math.min(0.1, (ts - lastTs) / 1000);
    lastTs = ts;
    if (playing) {
      if (anim) {
        anim.t += dt * speed;
        if (anim.t >= shots[anim.i].duration) {
          p = anim.i + 1; anim = null; hold = 0.6;
          if (stopAt !== null && p >= stopAt) { playing = false; stopAt = null; }
        }
      } else if (hold > 0) {
        hold -= dt;
      } else if (p < N) {
        anim = { i: p, t: 0 };
      } else {
        playing = false;
      }
      dirty = true;
    }
    if (dirty) { draw(); dirty = false; }
    window.requestAnimationFrame(tick);
  }

  document.getElementById("play").addEventListener("click", () => (playing ? pause() : play()));
  document.getElementById("next").addEventListener("click", next);
  document.getElementById("prev").addEventListener("click", prev);
  document.getElementById("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
  document.addEventListener("keydown", (e) => {
    if (e.key === "ArrowRight") next();
    else if (e.key === "ArrowLeft") prev();
    else if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
  });

  window.replay = {
    nShots: N,
    shotIndex: () => p,
    animating: () => anim !== null,
    isPlaying: () => playing,
    positions: () => JSON.parse(JSON.stringify(balls())),
    play, pause, next, prev, seek, seekTime, playShot,
    setSpeed: (v) => { speed = Number(v); document.getElementById("speed").value = String(v); },
    data: D,
  };
  draw();
  window.requestAnimationFrame(tick);
})();
