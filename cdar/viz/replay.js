// The script of a cdar replay page (written by cdar.viz.replay.replay_page).
// It loads plotly.js (embedded gzip-compressed, or a shared plotly.min.js loaded before it) and draws
// the replay's three plotly figures and the dependency graph. The timeline's frames, its time slider
// and its play / pause buttons are plotly's own; each frame it shows, by any of them, is passed on
// here: the table gets that instant's changed traces and the step-by-action slider its step. Moving
// that slider, or clicking a timeline bar, moves the timeline to the frame of the set-down. When
// everything is drawn, <body data-ready="true"> tells a browser test that the page is ready; an
// error is shown on the page.
(async function () {
  async function loadPlotly() {
    if (window.Plotly) return;
    const packed = document.getElementById("plotly-gz").textContent;
    const bytes = Uint8Array.from(atob(packed), (c) => c.charCodeAt(0));
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    const script = document.createElement("script");
    script.text = await new Response(stream).text();
    document.head.appendChild(script);
  }
  // plotly rejects the promise of an animation that a newer one interrupts (pause, or a slider moved while
  // playing) with no reason, and its buttons and sliders do not catch it: that is no error.
  window.addEventListener("unhandledrejection", (event) => {
    if (event.reason === undefined) event.preventDefault();
  });
  const read = (id) => JSON.parse(document.getElementById(id).textContent);
  const now = { mode: "immediate", frame: { duration: 0, redraw: false }, transition: { duration: 0 } };
  const config = { displaylogo: false, responsive: false };
  try {
    await loadPlotly();
    const fig = read("replay-figure");
    const { table, timeline, steps } = fig;
    const [tab, line, step] = ["replay-table", "replay-timeline", "replay-steps"].map((id) => document.getElementById(id));
    await Plotly.newPlot(tab, table.data, table.layout, config);
    await Plotly.newPlot(line, timeline.data, timeline.layout, { ...config, displayModeBar: false });
    await Plotly.addFrames(line, timeline.frames);
    await Plotly.newPlot(step, steps.data, steps.layout, { ...config, displayModeBar: false });
    await Plotly.addFrames(step, steps.frames);
    const frameIndex = new Map(timeline.frames.map((f, i) => [f.name, i]));
    let shown = table.frame_states[0];
    function show(name) {
      const i = frameIndex.get(name);
      if (i === undefined) return;
      // Only the table's traces that change; every panel's clock too, since plotly drops the traces of an
      // axes pair that a frame names none of.
      const want = table.frame_states[i];
      const traces = [];
      const data = [];
      if (want.some((s, j) => s !== shown[j])) {
        want.forEach((s, j) => {
          const trace = table.dynamic[j];
          if (s !== shown[j] || table.clocks.includes(trace)) {
            traces.push(trace);
            data.push(table.states[j][s]);
          }
        });
        shown = want;
        Plotly.animate(tab, { data, traces }, now);
      }
      const k = steps.frame_steps[i];
      if (step._fullLayout.sliders[0].active !== k) Plotly.animate(step, [String(k)], now);
    }
    line.on("plotly_animatingframe", (event) => show(event.name));
    step.on("plotly_sliderchange", (event) => {
      if (event.interaction) Plotly.animate(line, [event.step.value], now);
    });
    line.on("plotly_click", (event) => {
      const point = event.points && event.points[0];
      if (point && point.customdata) Plotly.animate(line, [point.customdata[0]], now);
    });
    const dep = read("dependency-figure");
    await Plotly.newPlot("dependency", dep.data, dep.layout, { displayModeBar: false });
    document.body.dataset.ready = "true";
  } catch (error) {
    document.body.insertAdjacentHTML("afterbegin", '<p style="color:#b00">replay failed: ' + error + "</p>");
    throw error;
  }
})();
