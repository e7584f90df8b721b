"""HTML and text tables of results."""

from repertoire.evaluation.report import HtmlReport, markdown_table, text_table

ROWS = [
    {"policy": "keep-right", "turn_right": 9, "offset": -0.4213, "ok": True},
    {"policy": "keep-left", "turn_right": 1, "offset": 0.39, "ok": False},
]


def test_text_and_markdown_tables_show_every_cell():
    text = text_table(ROWS, title="T-junction")
    assert text.splitlines()[0] == "T-junction"
    assert "keep-right" in text and "-0.421" in text and "yes" in text and "no" in text
    md = markdown_table(ROWS)
    assert md.splitlines()[0] == "| policy | turn_right | offset | ok |"
    assert md.count("\n") == 3


def test_html_report_links_figures_relative_to_the_page(tmp_path):
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "a.png").write_bytes(b"png")
    report = HtmlReport("Scenario <2>")
    report.heading("Results")
    report.table(ROWS, caption="runs")
    report.figure(tmp_path / "figures" / "a.png", "first run")
    page = report.write(tmp_path / "report.html")
    html = page.read_text()
    assert "Scenario &lt;2&gt;" in html and 'src="figures/a.png"' in html
    assert "<td>keep-left</td>" in html and "robot-repertoire" in html
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "report.html"]


def test_tables_get_a_column_for_a_key_that_only_later_rows_have(tmp_path):
    rows = [{"policy": "a", "runs": 10}, {"policy": "b", "runs": 10, "reached_goal": 7}]
    text = text_table(rows).splitlines()
    assert text[0].split() == ["policy", "runs", "reached_goal"]
    assert text[2].split() == ["a", "10", "-"] and text[3].split() == ["b", "10", "7"]
    assert markdown_table(rows).splitlines()[0] == "| policy | runs | reached_goal |"
    report = HtmlReport("t")
    report.table(rows)
    page = report.write(tmp_path / "r.html").read_text()
    assert "<th>reached_goal</th>" in page and "<td>7</td>" in page


def test_links_are_relative_to_the_page(tmp_path):
    from repertoire.evaluation.report import HtmlReport

    report = HtmlReport("pooled")
    report.link(tmp_path / "seed-1" / "report.html", "seed 1 & more")
    page = report.write(tmp_path / "report.html").read_text()
    assert '<a href="seed-1/report.html">seed 1 &amp; more</a>' in page
