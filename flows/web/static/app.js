// p2p web page: plain JavaScript, no libraries, nothing from the network but this server.
// Every text from a run is put in with textContent, never as HTML.
"use strict";

const $ = (id) => document.getElementById(id);
const POLL_MS = 1000;
const SVG = "http://www.w3.org/2000/svg";
let limits = { max_prompt_chars: 500, max_upload_bytes: 1000000, presets: [] };
let pollTimer = null;
let shown = {};  // what is on the page already (so polling does not reload pictures)

async function api(path, options) {
  const response = await fetch(path, options);
  let data = null;
  try { data = await response.json(); } catch (e) { data = null; }
  if (!response.ok) {
    throw new Error((data && data.error) || `HTTP ${response.status}`);
  }
  return data;
}

function postJson(path, body) {
  return api(path, {
    method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body || {}),
  });
}

function showError(message) {
  const box = $("error");
  box.textContent = message || "";
  box.hidden = !message;
}

function el(tag, attrs, text) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value !== null && value !== undefined) node.setAttribute(key, value);
  }
  if (text !== undefined && text !== null) node.textContent = text;
  return node;
}

function replaceChildren(parent, children) {
  parent.replaceChildren(...children);
}

// -- home ----------------------------------------------------------------------------------

async function showHome() {
  $("home").hidden = false;
  $("run").hidden = true;
  try {
    limits = await api("/api/info");
  } catch (e) { showError(e.message); }
  $("prompt").maxLength = limits.max_prompt_chars;
  const select = $("preset");
  const current = select.value;
  replaceChildren(select, [el("option", { value: "" }, "default"),
    ...limits.presets.filter((p) => p !== "default").map((p) => el("option", { value: p }, p))]);
  select.value = current;
  updateCount();
  try {
    const data = await api("/api/runs");
    replaceChildren($("runs"), data.runs.map((run) => {
      const li = el("li");
      const label = run.prompt ? `“${run.prompt}”` : run.kind === "design" ? "uploaded design" : run.run_id;
      const extra = run.candidate !== null && run.candidate !== undefined ? ` (candidate ${run.candidate})` : "";
      li.append(el("a", { href: `#/run/${run.run_id}` }, label + extra), ` — ${run.state}`);
      return li;
    }));
  } catch (e) { showError(e.message); }
}

function updateCount() {
  const n = $("prompt").value.length;
  $("prompt-count").textContent = `${n} / ${limits.max_prompt_chars}`;
}

async function submitPrompt(event) {
  event.preventDefault();
  showError("");
  $("submit").disabled = true;
  try {
    const data = await postJson("/api/runs", { prompt: $("prompt").value, preset: $("preset").value || null });
    location.hash = `#/run/${data.run_id}`;
  } catch (e) { showError(e.message); }
  $("submit").disabled = false;
}

async function submitUpload(event) {
  event.preventDefault();
  showError("");
  const file = $("upload").files[0];
  if (!file) { showError("choose a design file first"); return; }
  if (file.size > limits.max_upload_bytes) {
    showError(`the file is ${file.size} bytes, over the limit of ${limits.max_upload_bytes}`);
    return;
  }
  $("upload-submit").disabled = true;
  try {
    const content = await file.text();
    const data = await postJson("/api/designs", { filename: file.name, content, preset: $("preset").value || null });
    location.hash = `#/run/${data.run_id}`;
  } catch (e) { showError(e.message); }
  $("upload-submit").disabled = false;
}

// -- one run -------------------------------------------------------------------------------

function stopPolling() {
  if (pollTimer !== null) { clearTimeout(pollTimer); pollTimer = null; }
}

async function showRun(runId) {
  $("home").hidden = true;
  $("run").hidden = false;
  shown = { runId };
  await poll(runId);
}

async function poll(runId) {
  stopPolling();
  if (shown.runId !== runId) return;
  let view;
  try {
    view = await api(`/api/runs/${encodeURIComponent(runId)}`);
  } catch (e) { showError(e.message); return; }
  if (shown.runId !== runId) return;
  renderRun(view);
  if (view.state === "queued" || view.state === "running") {
    pollTimer = setTimeout(() => poll(runId), POLL_MS);
  }
}

function renderRun(view) {
  const title = view.prompt ? `“${view.prompt}”` : "Uploaded design";
  $("run-title").textContent = view.kind === "candidate" ? `${title}: candidate ${view.parent.candidate}` : title;
  const parent = $("run-parent");
  parent.hidden = !view.parent;
  if (view.parent) {
    replaceChildren(parent, [document.createTextNode(`Plan of candidate ${view.parent.candidate} from `),
      el("a", { href: `#/run/${view.parent.run_id}` }, `run ${view.parent.run_id}`)]);
  }
  const s = view.summary;
  let state = `${view.state}${view.stage ? ` (${view.stage})` : ""}`;
  if (s) {
    state += ` · stable: ${s.stable === null ? "not checked" : s.stable ? "yes" : "no"}`
      + ` · robot-buildable: ${s.buildable ? "yes" : "no"}`;
  }
  $("run-state").textContent = state;
  $("run-state").dataset.state = view.state;
  // the job's own failure in red; the chain's typed "no" (unstable, infeasible, ...) as notes
  $("run-error").hidden = !view.error;
  $("run-error").textContent = view.error || "";
  const notes = ((s && s.fallbacks) || []).map((f) =>
    `candidate ${f.candidate} passed over at ${f.stage}: ${f.reason}`);
  if (s && s.error) notes.push(`stopped: ${s.error}`);
  $("fallbacks").hidden = notes.length === 0;
  replaceChildren($("fallbacks"), notes.map((text) => el("li", {}, text)));
  replaceChildren($("progress"), view.progress.map((p) =>
    el("li", { class: p.state.replace(" ", "-"), "data-stage": p.stage },
      `${p.stage}: ${p.state}${p.detail ? ` (${p.detail})` : ""}`)));
  renderRepair(view.repair);
  renderGallery(view);
  renderHeatmap(view);
  renderPlan(view);
  renderDownloads(view);
}

// A design is never changed silently: what the repairer edited, or why it could not.
function renderRepair(repair) {
  $("repair").hidden = !repair;
  if (!repair) return;
  let text;
  if (repair.repaired) {
    text = `The design was edited so that the arms can build it: ${repair.edits.length} edit(s), `
      + `${repair.bricks_changed} bricks changed (${(100 * repair.share_changed).toFixed(1)} %), `
      + `${repair.voxels_added} voxels added, ${repair.voxels_removed} removed. `
      + "The original stays in the run folder; the repaired design is what was built.";
  } else if (repair.buildable) {
    text = "The repairer found an order for the design as given: nothing was changed.";
  } else {
    text = `No edit made the design buildable: ${repair.reason || "no reason given"}`;
  }
  $("repair-summary").textContent = text;
  replaceChildren($("repair-edits"), repair.edits.map((e) => el("li", { "data-kind": e.kind },
    `${e.kind}: ${e.note} (${e.bricks_removed} bricks out, ${e.bricks_added} in)`)));
}

function renderGallery(view) {
  const key = JSON.stringify([view.candidates, view.state]);
  $("gallery-section").hidden = view.candidates.length === 0;
  if (shown.gallery === key) return;
  shown.gallery = key;
  const finished = view.state === "completed" || view.state === "failed";
  const ordered = [...view.candidates].sort((a, b) => (a.rank || 1e9) - (b.rank || 1e9));
  replaceChildren($("gallery"), ordered.map((c) => {
    const card = el("div", { class: `candidate${c.chosen ? " chosen" : ""}`, "data-candidate": c.index });
    if (c.chosen) card.append(el("span", { class: "badge" }, "chosen"));
    if (c.image) card.append(el("img", { src: c.image, alt: `candidate ${c.index}`, width: 256, height: 256 }));
    card.append(el("div", {}, `#${c.index}${c.rank ? ` · rank ${c.rank}` : ""}`));
    const score = c.score === null ? "no score" : `score ${c.score.toFixed(3)}`;
    const stable = c.stable === null ? "" : c.stable ? " · stable" : " · unstable";
    const order = c.build_order === null ? "" : c.build_order ? " · build order checked" : " · no build order";
    card.append(el("div", { class: "facts" }, `${score}${stable} · ${c.n_bricks} bricks · seed ${c.seed}${order}`));
    if (!c.chosen) {
      const button = el("button", { type: "button", class: "secondary plan-candidate", "data-candidate": c.index }, "Plan this one instead");
      button.disabled = !finished;
      button.addEventListener("click", () => planCandidate(view.run_id, c.index, button));
      card.append(button);
    }
    return card;
  }));
}

async function planCandidate(runId, index, button) {
  showError("");
  button.disabled = true;
  try {
    const data = await postJson(`/api/runs/${encodeURIComponent(runId)}/candidates/${index}/plan`, {});
    location.hash = `#/run/${data.run_id}`;
  } catch (e) {
    showError(e.message);
    button.disabled = false;
  }
}

function renderHeatmap(view) {
  $("heatmap-section").hidden = !view.heatmap;
  if (view.heatmap && shown.heatmap !== view.heatmap) {
    shown.heatmap = view.heatmap;
    $("heatmap").src = view.heatmap;
  }
}

function renderPlan(view) {
  const plan = view.plan;
  const any = plan.viewer || plan.steps || plan.gantt || plan.video;
  $("plan-section").hidden = !any;
  if (!any) return;
  $("order-note").textContent = plan.order_note ? `Order: ${plan.order_note}.` : "";
  if (plan.viewer && shown.viewer !== plan.viewer) {
    shown.viewer = plan.viewer;
    $("viewer").src = plan.viewer;
  }
  const stepsKey = JSON.stringify(plan.steps);
  if (shown.steps !== stepsKey) {
    shown.steps = stepsKey;
    replaceChildren($("steps"), (plan.steps || []).map((step) => {
      const li = el("li", { "data-step": step.number, class: step.hold ? "hold" : null },
        `${step.add.join(", ")} — layer ${step.layer}`);
      for (const hint of step.hints) li.append(el("div", { class: "hint" }, hint));
      return li;
    }));
  }
  renderGantt(plan);
  // a GIF "video" is a picture; anything else plays in the video element
  const gif = Boolean(plan.video) && plan.video.endsWith(".gif");
  const video = $("video");
  video.hidden = !plan.video || gif;
  $("video-gif").hidden = !gif;
  if (plan.video && shown.video !== plan.video) {
    shown.video = plan.video;
    if (gif) $("video-gif").src = plan.video; else video.src = plan.video;
  }
  $("video-note").textContent = plan.video ? "" : `Twin video: ${plan.video_note}`;
  const sim = plan.simulation;
  $("simulation").textContent = sim
    ? `Twin run (${sim.backend}): ${sim.success ? "built" : "failed"}, makespan ${sim.makespan_s.toFixed(1)} s, ${sim.collisions} collisions`
    : "";
}

// skill kinds of the task plan, and their colour in the chart
const SKILL_GROUPS = [
  ["pick", "#4c78a8", (n) => n === "pick"],
  ["place", "#54a24b", (n) => n.startsWith("place")],
  ["support", "#f58518", (n) => n.startsWith("support")],
  ["handover", "#b279a2", (n) => n === "handover"],
  ["detect", "#9ecae9", (n) => n.startsWith("detect")],
  ["move / home / wait", "#bab0ac", () => true],
];

function skillColour(name) {
  return SKILL_GROUPS.find(([, , match]) => match(name))[1];
}

function ganttLegend(bars) {
  const used = SKILL_GROUPS.filter(([, colour]) => bars.some((b) => skillColour(b.name) === colour));
  const legend = el("div", { class: "legend" });
  for (const [label, colour] of used) {
    const item = el("span", { class: "legend-item" });
    const swatch = el("span", { class: "swatch" });
    swatch.style.background = colour;  // CSSOM, which the page's CSP allows (no inline style)
    item.append(swatch, label);
    legend.append(item);
  }
  return legend;
}

// a round tick spacing (1, 2 or 5 times a power of ten) giving at most ten ticks
function tickStep(span) {
  const raw = span / 10;
  const power = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw);
}

function renderGantt(plan) {
  const box = $("gantt");
  $("gantt-note").textContent = plan.gantt ? "" : `Arm schedule: ${plan.gantt_note}`;
  const key = JSON.stringify(plan.gantt);
  if (shown.gantt === key) return;
  shown.gantt = key;
  if (!plan.gantt) { replaceChildren(box, []); return; }
  const g = plan.gantt;
  const width = 960, left = 90, row = 30, top = 10;
  const height = top + row * g.arms.length + 30;
  const span = Math.max(g.makespan_s, 1e-6);
  const x = (t) => left + (t / span) * (width - left - 10);
  const svg = document.createElementNS(SVG, "svg");
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  svg.setAttribute("width", width);
  svg.setAttribute("height", height);
  svg.setAttribute("role", "img");
  svg.setAttribute("aria-label", "the two arms' schedule");
  g.arms.forEach((name, k) => {
    const label = document.createElementNS(SVG, "text");
    label.setAttribute("x", 4);
    label.setAttribute("y", top + row * k + row / 2 + 4);
    label.textContent = name;
    svg.append(label);
  });
  for (const bar of g.bars) {
    const rect = document.createElementNS(SVG, "rect");
    const k = g.arm_ids.indexOf(bar.arm);
    rect.setAttribute("x", x(bar.start_s));
    rect.setAttribute("y", top + row * k + 4);
    rect.setAttribute("width", Math.max(1, x(bar.end_s) - x(bar.start_s)));
    rect.setAttribute("height", row - 8);
    rect.setAttribute("fill", skillColour(bar.name));
    rect.setAttribute("class", "bar");
    const tip = document.createElementNS(SVG, "title");
    tip.textContent = `${bar.name}${bar.step !== null ? ` (step ${bar.step})` : ""}: ${bar.start_s.toFixed(2)}–${bar.end_s.toFixed(2)} s`;
    rect.append(tip);
    svg.append(rect);
  }
  const step = tickStep(span);
  for (let t = 0; t <= span + 1e-9; t += step) {
    const text = document.createElementNS(SVG, "text");
    text.setAttribute("x", x(t) - 8);
    text.setAttribute("y", height - 8);
    text.textContent = `${Number(t.toFixed(2))} s`;
    svg.append(text);
  }
  replaceChildren(box, [svg, ganttLegend(g.bars)]);
}

function renderDownloads(view) {
  $("downloads-section").hidden = view.downloads.length === 0;
  const key = JSON.stringify(view.downloads);
  if (shown.downloads === key) return;
  shown.downloads = key;
  replaceChildren($("downloads"), view.downloads.map((d) => {
    const li = el("li");
    li.append(el("a", { href: d.url, download: "", "data-name": d.name }, d.label));
    return li;
  }));
}

// -- routing -------------------------------------------------------------------------------

function route() {
  stopPolling();
  showError("");
  const match = location.hash.match(/^#\/run\/([0-9a-z-]+)$/);
  if (match) showRun(match[1]); else showHome();
}

document.addEventListener("DOMContentLoaded", () => {
  $("prompt-form").addEventListener("submit", submitPrompt);
  $("upload-form").addEventListener("submit", submitUpload);
  $("prompt").addEventListener("input", updateCount);
  window.addEventListener("hashchange", route);
  route();
});
