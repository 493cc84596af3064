/* A display equation too wide for its column scrolls sideways in its own box (math.css). A
   keyboard user can scroll it only once it has focus, and MathJax leaves display equations out of
   the Tab order, so each box that scrolls joins it as a region named in the page's language; the
   arrow keys then scroll it (WCAG 2.1.1). Boxes that fit are left as MathJax made them. Checked
   again whenever MathJax lays the math out anew (its output is replaced) and when the window
   changes size. */
(function () {
  var chinese = (document.documentElement.lang || "").toLowerCase().indexOf("zh") === 0;
  var name = chinese ? "公式（可左右滚动）" : "Equation (scrolls sideways)";
  var pending = false;

  function mark() {
    pending = false;
    document.querySelectorAll('mjx-container[display="true"]').forEach(function (box) {
      if (box.scrollWidth > box.clientWidth + 1) {
        box.tabIndex = 0;
        box.setAttribute("role", "region");
        box.setAttribute("aria-label", name);
      } else if (box.getAttribute("role") === "region") {
        box.tabIndex = -1;
        box.removeAttribute("role");
        box.removeAttribute("aria-label");
      }
    });
  }

  function later() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(mark);
    }
  }

  document.addEventListener("DOMContentLoaded", function () {
    new MutationObserver(later).observe(document.body, { childList: true, subtree: true });
    window.addEventListener("resize", later);
    later();
  });
})();
