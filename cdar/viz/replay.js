// The script of a cdar replay page (written by cdar.viz.replay.replay_page).
// It loads plotly.js (embedded gzip-compressed, or a shared plotly.min.js loaded before it), draws the
// replay figure with its animation frames and the dependency graph, and makes a click on a timeline bar
// jump to that action's set-down. Sliders, play and pause are plotly's own. When everything is drawn,
// <body data-ready="true"> tells a browser test that the page is ready; an error is shown on the page.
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
  try {
    await loadPlotly();
    const fig = read("replay-figure");
    const gd = document.getElementById("replay");
    await Plotly.newPlot(gd, fig.data, fig.layout, { displaylogo: false, responsive: false });
    await Plotly.addFrames(gd, fig.frames);
    gd.on("plotly_click", (event) => {
      const point = event.points && event.points[0];
      if (point && point.customdata) Plotly.animate(gd, [point.customdata[0]], now);
    });
    const dep = read("dependency-figure");
    await Plotly.newPlot("dependency", dep.data, dep.layout, { displayModeBar: false });
    document.body.dataset.ready = "true";
  } catch (error) {
    document.body.insertAdjacentHTML("afterbegin", '<p style="color:#b00">replay failed: ' + error + "</p>");
    throw error;
  }
})();
