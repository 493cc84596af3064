// The language switch (book/_ext/editions.py) lands on the section of the twin page that the
// reader is looking at: both editions give a section the same id, made from its English title.
"use strict";

function sectionInView() {
  const target = location.hash && document.getElementById(decodeURIComponent(location.hash.slice(1)));
  const top = (element) => element.getBoundingClientRect().top;
  if (target && top(target) >= 0 && top(target) < window.innerHeight) return target.id;
  // The innermost section that has begun above the top third of the window and not yet ended.
  let id = "";
  for (const section of document.querySelectorAll("article section[id]")) {
    const box = section.getBoundingClientRect();
    if (box.top <= window.innerHeight / 3 && box.bottom > 0) id = section.id;
  }
  return id;
}

document.addEventListener("DOMContentLoaded", () => {
  for (const link of document.querySelectorAll("a.language-switch")) {
    const follow = () => {
      const url = new URL(link.href);
      url.hash = sectionInView();
      link.href = url.href;
    };
    link.addEventListener("click", follow);
    link.addEventListener("auxclick", follow);
  }
});
