"""The results pages the benchmarks and cases write (``lsmpqs.pages``): tables in markdown, and runs that make only
some sections keep the others."""
from lsmpqs.pages import Column, markdown_table, printed_header, printed_row, read_sections, write_page

COLUMNS = [Column("name", 6, lambda r: r["name"], "<"), Column("mean|dSw|", 9, lambda r: f"{r['x']:.3f}")]
ROWS = [{"name": "a", "x": 0.5}, {"name": "bb", "x": 0.25}]


def test_printed_and_markdown_tables_show_the_same_cells():
    assert printed_header(COLUMNS) == "name   mean|dSw|"
    assert printed_row(COLUMNS, ROWS[1]) == "bb         0.250"
    assert markdown_table(COLUMNS, ROWS).splitlines() == [
        "| name | mean\\|dSw\\| |", "|---|---|", "| a | 0.500 |", "| bb | 0.250 |"]


def test_a_run_replaces_its_sections_and_keeps_the_others(tmp_path):
    folder = str(tmp_path)
    write_page(folder, "bench", "Bench", "first", {"2D": "old 2D", "3D": "old 3D"}, order=["3D", "2D", "kernel"])
    path = write_page(folder, "bench", "Bench", "second", {"kernel": "new kernel", "2D": "new 2D"},
                      order=["3D", "2D", "kernel"])
    sections = read_sections(path)
    assert list(sections) == ["3D", "2D", "kernel"]
    assert sections["3D"].endswith("\n\nold 3D") and sections["2D"].endswith("\n\nnew 2D")
    assert all(text.startswith("`") and "numpy" in text.split("\n")[0] for text in sections.values())
    with open(path) as handle:
        assert handle.read().startswith("# Bench\n\nsecond\n\n## 3D\n")
