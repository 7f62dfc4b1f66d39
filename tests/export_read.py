"""Reads a `navrec export` folder back the way its users do and prints every table as JSON:
{table: {"types": {column: type}, "nullable": [columns], "rows": [{column: value}]}}.

Parquet through pyarrow (`pyarrow.parquet.read_table`), CSV through pandas
(`pandas.read_csv` with round-trip float parsing, an empty field read as missing).
Usage: export_read.py DIR parquet|csv
"""

import json
import math
import sys

import pandas as pd
import pyarrow.parquet as pq

TABLES = ["runs", "decisions", "constraints", "events"]


def native(v):
    """A JSON-ready Python value: numpy scalars unboxed, NaN and pandas' NA as None."""
    if hasattr(v, "item"):
        v = v.item()
    if v is pd.NA or (isinstance(v, float) and math.isnan(v)):
        return None
    return v


def parquet(path):
    t = pq.read_table(path)
    return {
        "types": {f.name: str(f.type) for f in t.schema},
        "nullable": [f.name for f in t.schema if f.nullable],
        "rows": t.to_pylist(),
    }


def csv(path):
    df = pd.read_csv(path, float_precision="round_trip", keep_default_na=False, na_values=[""])
    return {
        "types": {c: str(df[c].dtype) for c in df.columns},
        "nullable": [],
        "rows": [{k: native(v) for k, v in r.items()} for r in df.to_dict("records")],
    }


def main():
    folder, fmt = sys.argv[1], sys.argv[2]
    read = parquet if fmt == "parquet" else csv
    out = {t: read(f"{folder}/{t}.{fmt}") for t in TABLES}
    json.dump(out, sys.stdout, allow_nan=False)


if __name__ == "__main__":
    main()
