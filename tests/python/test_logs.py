"""progress.csv as SB3 users read it: Python's csv module, and pandas.read_csv where pandas exists."""
import csv
import math
import os

import pytest

from conftest import REPO


@pytest.fixture(scope="module")
def run_dir(il, tmp_path_factory):
    out = tmp_path_factory.mktemp("logs") / "run"
    return il.run(os.path.join(REPO, "configs", "point_mass.yaml"), ["train.iterations=4", "eval_expert.seeds=1000:1004",
                                                                     "eval_trained.seeds=1000:1004"], run_dir=out)


def jsonl_records(il, run_dir, stage):
    return [r for r in il.read_metrics(run_dir, as_frame=False) if r["stage"] == stage]


def same(cell, value):
    if value is None:  # JSON has no NaN; the CSV spells it as Python does
        return math.isnan(float(cell))
    return float(cell) == value


@pytest.mark.parametrize("stage", ["eval_expert", "train", "eval_trained"])
def test_csv_module_reads_the_rows_of_the_jsonl(il, run_dir, stage):
    with open(os.path.join(run_dir, stage, "progress.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    records = jsonl_records(il, run_dir, stage)
    assert len(rows) == len(records)
    keys = {k for r in records for k in r if k not in ("stage", "step", "time")}
    assert set(rows[0].keys()) == keys | {"step", "time"}
    for row, rec in zip(rows, records):
        assert int(row["step"]) == rec["step"]
        assert float(row["time"]) == rec["time"]
        for k in keys:
            assert (row[k] == "") if k not in rec else same(row[k], rec[k]), (k, row[k], rec.get(k))


def test_pandas_read_csv(il, run_dir):
    pd = pytest.importorskip("pandas", reason="pandas is not importable (Debian: python3-pandas)")
    df = pd.read_csv(os.path.join(run_dir, "train", "progress.csv"))
    records = jsonl_records(il, run_dir, "train")
    assert list(df["step"]) == [r["step"] for r in records]
    assert df["train/mean_return"].tolist() == pytest.approx([r["train/mean_return"] for r in records])
