from rehabgp.evaluation import format_table


def test_format_table_aligns_columns_and_rounds_floats():
    text = format_table(["", "CTK", "Mean"], [["RMSE (deg)", 1.4449, 2.0], ["Normalised RMSE", 0.137, "n/a"]],
                        title="Table 1")
    lines = text.splitlines()
    assert lines[0] == "Table 1"
    assert lines[1] == lines[3] == lines[-1] and set(lines[1]) == {"-"}
    assert len({len(line) for line in lines[1:]}) == 1  # every row as wide as the rules
    assert lines[4].startswith("RMSE (deg)") and lines[4].split()[-2:] == ["1.44", "2.00"]
    assert lines[5].split()[-2:] == ["0.14", "n/a"]
    # labels left-aligned, numbers right-aligned under their header
    assert lines[2].index("Mean") + len("Mean") == len(lines[2])


def test_format_table_without_title():
    text = format_table(["a", "b"], [["x", 1.0]])
    assert text.splitlines()[0].startswith("-")
