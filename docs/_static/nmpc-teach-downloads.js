// The theme's download menu links the page's .ipynb: a browser would open it as JSON text.
// The "download" attribute makes it save the file (docs/_ext/downloads.py).
document.addEventListener("DOMContentLoaded", () => {
  for (const a of document.querySelectorAll("a.btn-download-source-button")) {
    const href = a.getAttribute("href") || "";
    if (href.endsWith(".ipynb")) {
      a.setAttribute("download", href.split("/").pop());
      a.removeAttribute("target");
    }
  }
});
