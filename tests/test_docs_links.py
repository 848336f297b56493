"""README.md and docs/*.md: every relative link and image resolves, every docs/ picture is shown somewhere."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
PAGES = sorted([REPO_ROOT / "README.md", *(REPO_ROOT / "docs").glob("*.md")])

# [text](target) and ![alt](target); text may wrap over lines. Code is stripped first, so that
# `a[i](x)` in code is not taken for a link.
LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.S | re.M)
CODE_SPAN = re.compile(r"`[^`\n]*`")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def _prose(text: str) -> str:
    return CODE_SPAN.sub("", FENCE.sub("", text))


def anchors(page: Path) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces as hyphens, repeats numbered."""
    seen: dict[str, int] = {}
    out = set()
    for title in HEADING.findall(FENCE.sub("", page.read_text(encoding="utf-8"))):
        slug = re.sub(r"[^\w\- ]", "", title.replace("`", "").lower()).replace(" ", "-")
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def links(page: Path) -> list[tuple[bool, str]]:
    """(is an image, target) of every link on the page, external ones left out."""
    found = LINK.findall(_prose(page.read_text(encoding="utf-8")))
    return [(bang == "!", target) for bang, _text, target in found if not re.match(r"[a-z]+:", target)]


def test_pages_found():
    names = {p.name for p in PAGES}
    assert "README.md" in names and len(PAGES) > 1, names


def resolves(page: Path, is_image: bool, target: str) -> bool:
    """A file in the repo (a picture, for an image), and a heading of that page for a #fragment."""
    path, _, fragment = target.partition("#")
    dest = (page.parent / path).resolve() if path else page
    if not dest.is_file() or REPO_ROOT not in dest.parents:
        return False
    if is_image and dest.suffix.lower() not in {".png", ".jpg", ".gif", ".svg"}:
        return False
    return not fragment or dest.suffix != ".md" or fragment in anchors(dest)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(REPO_ROOT)))
def test_relative_links_resolve(page: Path):
    broken = [target for is_image, target in links(page) if not resolves(page, is_image, target)]
    assert not broken, f"{page.name}: links that do not resolve: {broken}"


def test_every_docs_picture_is_shown():
    shown = {
        (page.parent / target).resolve() for page in PAGES for is_image, target in links(page) if is_image
    }
    unshown = [p.name for p in sorted((REPO_ROOT / "docs").glob("*.png")) if p.resolve() not in shown]
    assert not unshown, f"pictures in docs/ that no page shows: {unshown}"
