// MathJax 3 settings for pymdownx.arithmatex in generic mode: typeset only what arithmatex
// marked, with the delimiters it writes. Must load before MathJax itself (mkdocs.yml).
window.MathJax = {
  tex: {
    inlineMath: [["\\(", "\\)"]],
    displayMath: [["\\[", "\\]"]],
    processEscapes: true,
    processEnvironments: true,
  },
  options: {
    ignoreHtmlClass: ".*|",
    processHtmlClass: "arithmatex",
  },
};
