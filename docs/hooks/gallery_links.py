"""MkDocs hook: the gallery index's links to its examples, for file URLs.

mkdocs-gallery writes its thumbnails as raw HTML linking ``plot_x`` (the directory URL
``plot_x/``), which MkDocs neither rewrites nor checks. With ``use_directory_urls: false``
(these pages are read from disk as often as served) the page is ``plot_x.html``.
"""

from __future__ import annotations

import re

#: Where mkdocs.yml has mkdocs-gallery generate its pages (``gallery_dirs``, under docs/).
GALLERY = "generated/gallery/"
THUMBNAIL_LINK = re.compile(r'(<a class="reference internal" href=")(plot_\w+)(")')


def on_page_content(html, page, config, files):
    if config["use_directory_urls"] or not page.file.src_uri.startswith(GALLERY):
        return html
    return THUMBNAIL_LINK.sub(r"\1\2.html\3", html)
