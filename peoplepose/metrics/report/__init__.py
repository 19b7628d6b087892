"""The run report: DIR/report.md and DIR/figures/*.png, built from the tables (and output MCAPs)."""

from peoplepose.metrics.report.document import write_report
from peoplepose.metrics.report.text import format_summary, markdown_table, paper_table, text_table

__all__ = ["format_summary", "markdown_table", "paper_table", "text_table", "write_report"]
