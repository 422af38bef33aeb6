"""The HTML report (`snakemake --report`): its landing page is the study's conclusions (the
Markdown report as HTML), the figures are filed per track, the map caption names the plan's
coordinates.  The captions are rendered as Snakemake renders them (Jinja, then docutils)."""

import json
import re
from html.parser import HTMLParser
from pathlib import Path
from types import SimpleNamespace

import pytest
from railslosh.study.report.html import markdown_html, report_figure_link

ROOT = Path(__file__).resolve().parents[2]
REPORT_RST = ROOT / "workflow" / "report"


class Tags(HTMLParser):
    """Start tags and the text inside each kind of tag."""

    def __init__(self, text):
        super().__init__()
        self.tags, self.open, self.text = [], [], {}
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        self.open.append(tag)

    def handle_endtag(self, tag):
        while self.open and self.open.pop() != tag:
            pass

    def handle_data(self, data):
        for tag in set(self.open):
            self.text.setdefault(tag, []).append(data)

    def count(self, tag):
        return sum(t == tag for t, _ in self.tags)


MD = """# Study `x`

Intro with **bold**, *words* and a [link](docs/a.md); 5 < 6 & "q".

## Headline

| quantity | median | 5-95 % |
|---|---|---|
| extra damage over `frozen` | +4.0 % | +1.0 to +13.5 % |
| peak / static | 2.1 | 1.5-3.0 |

- first item
  - nested item
- second item, continued
  on the next line

1. one
2. two

![Map: damage](x/track-map-damage.png)

```yaml
study: x
a: <b>
```
"""


def test_markdown_blocks_become_html():
    out = markdown_html(MD)
    t = Tags(out)
    assert t.count("h1") == 1 and t.count("h2") == 1
    assert t.count("table") == 1 and t.count("th") == 3 and t.count("td") == 6
    assert t.count("ul") == 2 and t.count("ol") == 1 and t.count("li") == 5
    assert "continued on the next line" in "".join(t.text["li"])
    assert t.count("strong") == 1 and t.count("em") == 1
    assert ("a", {"href": "docs/a.md"}) in t.tags
    assert ("img", {"alt": "Map: damage", "src": "x/track-map-damage.png"}) in t.tags
    assert '5 &lt; 6 &amp; "q"' in out  # text is escaped
    assert "a: &lt;b&gt;" in out and t.count("pre") == 1  # and code blocks
    assert "<code>frozen</code>" in out and "`" not in out.replace("```", "")


def test_report_figures_open_in_the_report_viewer():
    out = markdown_html(MD, image=report_figure_link("reports"))
    t = Tags(out)
    (link,) = [a for tag, a in t.tags if tag == "a" and "onclick" in a]
    assert link["href"] == "x/track-map-damage.png"  # the PNG beside the Markdown report
    assert "results['reports/x/track-map-damage.png'].data_uri" in link["onclick"]
    assert "Figure: Map: damage" in "".join(t.text["a"])
    assert t.count("img") == 0


def render(rst: Path, **context) -> str:
    """A caption as Snakemake renders it (snakemake/report/__init__.py: Jinja, then docutils
    to an HTML body)."""
    from docutils.core import publish_parts
    from jinja2 import Environment

    env = Environment(trim_blocks=True, lstrip_blocks=True)
    text = env.from_string(rst.read_text()).render(**context)
    return publish_parts(text, writer_name="html", settings_overrides={"halt_level": 2})[
        "html_body"
    ]


def test_landing_page_is_the_conclusions(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a raw :file: is read relative to the working directory
    page = Path("reports/s/conclusions.html")
    page.parent.mkdir(parents=True)
    page.write_text('<div class="railslosh-report"><h1>Sensitivity study s</h1></div>')
    config = SimpleNamespace(config={"study": "s"})
    files = [SimpleNamespace(path=Path("reports/s/a-map-damage.png")), SimpleNamespace(path=page)]
    out = render(REPORT_RST / "workflow.rst", snakemake=config, categories={}, files=files)
    assert '<div class="railslosh-report"><h1>Sensitivity study s</h1></div>' in out
    assert "flex-direction: column" in out  # the job graph goes below the conclusions
    # before the study has run: what to do, and no error
    out = render(REPORT_RST / "workflow.rst", snakemake=config, categories={}, files=files[:1])
    assert "railslosh-report" not in out and "not made yet" in out and "report.html" in out


@pytest.mark.parametrize(
    "plan, says, never",
    [
        ("geographic", "north up", "integrated from the"),
        ("local", "integrated from the", "north up"),
    ],
)
def test_map_caption_names_the_plan_coordinates(plan, says, never):
    job = SimpleNamespace(
        wildcards=SimpleNamespace(track="line"), params=SimpleNamespace(plan=plan)
    )
    out = " ".join(render(REPORT_RST / "maps.rst", snakemake=job).split())
    assert says in out and never not in out and "line" in out


@pytest.mark.slow  # runs Snakemake end to end
def test_html_report_of_the_tiny_study(tiny_study, tmp_path):
    """The landing page holds the conclusions, the figures are filed per track."""
    from conftest import snakemake

    proc = snakemake(tiny_study, "--report", str(tmp_path / "report.html"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (tmp_path / "report.html").read_text()
    desc = json.loads(re.search(r"var workflow_desc = (\".*?\");\n", html).group(1))
    assert 'class="railslosh-report"' in desc and "Sensitivity study" in desc
    assert desc.index("Sensitivity study") < 2000  # first on the page
    cats = json.loads(re.search(r"var categories = (\{.*?\});\n", html).group(1))
    assert {"Conclusions", "Track paper-path", "Track main-line"} <= set(cats)
    assert "Maps" in cats["Track paper-path"]


def test_a_link_whose_text_is_code_becomes_one_link():
    """The network summary's table of the lines links each track as [`name`](page.md)."""
    from railslosh.study.report.html import inline

    got = inline("[`westbahn-1`](network/lines/westbahn-1.md) beside `[not](a link)`")
    assert got == (
        '<a href="network/lines/westbahn-1.md"><code>westbahn-1</code></a> beside '
        "<code>[not](a link)</code>"
    )
