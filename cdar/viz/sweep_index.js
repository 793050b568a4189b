// The script of a sweep's index page (cdar.viz.sweep_index): sort by a clicked heading (again: reverse),
// show only the rows that match every selector. Cells carry their raw value in data-sort.
(function () {
  const table = document.getElementById("jobs");
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const selects = Array.from(document.querySelectorAll(".filters select"));
  function filter() {
    let shown = 0;
    for (const row of rows) {
      const keep = selects.every((s) => !s.value || row.cells[+s.dataset.col].textContent === s.value);
      row.hidden = !keep;
      shown += keep;
    }
    document.getElementById("shown").textContent = shown;
  }
  function sortBy(th) {
    const col = +th.dataset.col;
    const dir = th.classList.contains("asc") ? -1 : 1;
    table.querySelectorAll("th").forEach((h) => h.classList.remove("asc", "desc"));
    th.classList.add(dir > 0 ? "asc" : "desc");
    const key = (row) => row.cells[col].dataset.sort;
    rows.sort((a, b) => {
      const x = key(a), y = key(b);
      if (x === y) return 0;
      if (x === "") return 1; // blanks last either way
      if (y === "") return -1;
      const nx = Number(x), ny = Number(y);
      const c = !isNaN(nx) && !isNaN(ny) ? nx - ny : x.localeCompare(y);
      return dir * c;
    });
    rows.forEach((row) => body.appendChild(row));
  }
  selects.forEach((s) => s.addEventListener("change", filter));
  table.querySelectorAll("th[data-col]").forEach((th) => th.addEventListener("click", () => sortBy(th)));
  document.body.dataset.ready = "true";
})();
