"""Rule `conclusions`: the study's Markdown report (reports/<study>.md) as the HTML fragment
that workflow/report/workflow.rst puts on the landing page of `snakemake --report`; its
figures become links that show them in the HTML report's viewer.

By hand: python workflow/scripts/conclusions.py [--configfile FILE]
"""

from pathlib import Path

from _helpers import job_name, mock_snakemake
from railslosh.io.atomic import atomic_write_text
from railslosh.io.logs import job_log
from railslosh.study.report.html import markdown_html, report_figure_link


def main(snakemake):
    with job_log(snakemake.log[0], job_name(snakemake)) as log:
        md = Path(snakemake.input.report)
        # the report's image links are relative to its folder; the HTML report registers
        # each figure by its path from the working directory
        base = md.parent.as_posix()
        body = markdown_html(md.read_text(encoding="utf-8"), image=report_figure_link(base))
        out = atomic_write_text(
            snakemake.output.html, f'<div class="railslosh-report">\n{body}\n</div>\n'
        )
        log.info("wrote %s (%d characters)", out, len(body))


if __name__ == "__main__":
    if "snakemake" not in globals():
        snakemake = mock_snakemake("conclusions")
    main(snakemake)
