"""MkDocs hooks of the manual (``mkdocs.yml``: ``hooks: [docs/tools/hooks.py]``).

* The site is ``docs/`` plus parts of the repository at their own paths: the Markdown
  of ``results/`` (``results/README.md`` is the Results page) and
  ``scripts/realaigym/README.md``, and every repository file a page links to (the
  figures, configs and entry files), so that links between results pages, and from
  them into the repository, are the same in a checkout and in the site.
* ``<!-- stage table -->`` in a page becomes the stage table (``stages.py``).
* ``<!-- config reference: vimppi -->`` and ``<!-- config reference: training -->``
  become the configuration reference, generated from the config dataclasses
  (``config_reference.py``); a VIMPPI config key without a description is a warning,
  which fails ``mkdocs build --strict``.
"""

from __future__ import annotations

import importlib.util
import logging
import posixpath
import re
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[2]
TOOLS = Path(__file__).resolve().parent
log = logging.getLogger("mkdocs.hooks.vimppi")

#: Repository folders whose Markdown pages are part of the site (under the same path).
INCLUDED_TREES: tuple[str, ...] = ("results",)
#: Single repository pages that are part of the site.
INCLUDED_PAGES: tuple[str, ...] = ("scripts/realaigym/README.md",)
#: Folders of ``INCLUDED_TREES`` left out: per-run data and tuning run stores.
SKIPPED_PARTS: frozenset[str] = frozenset({"data", "runs", "__pycache__"})

STAGE_TABLE = "<!-- stage table -->"
CONFIG_MARKER = re.compile(r"<!-- config reference: (vimppi|training) -->")
#: ``](target)`` of a Markdown link or image, up to an optional title.
LINK = re.compile(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def _tool(name: str) -> ModuleType:
    """``docs/tools/<name>.py``, imported once."""
    key = f"vimppi_docs_{name}"
    if key not in sys.modules:
        spec = importlib.util.spec_from_file_location(key, TOOLS / f"{name}.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[key] = module  # dataclasses look their module up while they are built
        spec.loader.exec_module(module)
    return sys.modules[key]


def _included(path: str) -> bool:
    """Whether a site path is one of the repository's own pages (not ``docs/``)."""
    return path.startswith(tuple(t + "/" for t in INCLUDED_TREES)) or path in INCLUDED_PAGES


def _targets(markdown: str, page: str) -> list[str]:
    """The site paths of the relative links in ``markdown`` of the page at site path ``page``."""
    out = []
    for target in LINK.findall(markdown):
        if re.match(r"^[a-z][a-z0-9+.-]*:|^#|^/", target):
            continue  # a URL, an anchor of this page or an absolute path
        path = target.split("#", 1)[0]
        if path:
            out.append(posixpath.normpath(posixpath.join(posixpath.dirname(page), path)))
    return out


def on_config(config: Any) -> Any:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))  # vimppi_controller for the generated pages
    return config


def on_files(files: Files, config: Any) -> Files:
    """Add the repository's pages and every repository file a page links to."""

    def add(path: str) -> bool:
        if files.get_file_from_path(path) is not None:
            return False
        source = ROOT / path
        if not source.is_file() or path.startswith(("docs/", "../")):
            return False
        files.append(
            File(
                path,
                src_dir=str(ROOT),
                dest_dir=config["site_dir"],
                use_directory_urls=config["use_directory_urls"],
            )
        )
        return True

    pages = [
        p.relative_to(ROOT).as_posix() for t in INCLUDED_TREES for p in (ROOT / t).rglob("*.md")
    ]
    pages = [p for p in pages if not SKIPPED_PARTS & set(p.split("/"))] + list(INCLUDED_PAGES)
    for page in pages:
        add(page)
    # pages to scan: every Markdown page of the site, and the stage table the front page gets
    queue = [(f.src_uri, Path(f.abs_src_path).read_text(encoding="utf-8"))
             for f in files if f.src_uri.endswith(".md")]  # fmt: skip
    queue.append(("index.md", _tool("stages").table(ROOT)))
    while queue:
        page, text = queue.pop()
        for target in _targets(text, page):
            if add(target) and target.endswith(".md"):
                queue.append((target, (ROOT / target).read_text(encoding="utf-8")))
    return files


def _docs_link(match: re.Match[str], page: str) -> str:
    """A link of a repository page into ``docs/``, pointed at the page's place in the site."""
    target = match.group(1)
    resolved = posixpath.normpath(posixpath.join(posixpath.dirname(page), target))
    if not resolved.startswith("docs/"):
        return match.group(0)
    site = resolved[len("docs/") :]
    return "](" + posixpath.relpath(site, posixpath.dirname(page) or ".") + ")"


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    src = page.file.src_uri
    if STAGE_TABLE in markdown:
        markdown = markdown.replace(STAGE_TABLE, _tool("stages").table(ROOT))
    if CONFIG_MARKER.search(markdown):
        reference = _tool("config_reference")

        def fill(match: re.Match[str]) -> str:
            if match.group(1) == "vimppi":
                sections = reference.vimppi_sections()
                for s in sections:
                    for key in s.undocumented:
                        name = f"{s.name}.{key}" if s.name else key
                        log.warning(
                            f"config key {name} has no description in the docstring of "
                            f"{s.cls.__module__}.{s.cls.__qualname__}: add an Attributes entry"
                        )
            else:
                sections = reference.training_sections()
            return reference.render(sections)

        markdown = CONFIG_MARKER.sub(fill, markdown)
    if _included(src):
        markdown = LINK.sub(lambda m: _docs_link(m, src), markdown)
    return markdown
