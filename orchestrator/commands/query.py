"""`sila-orchestrate query artifacts/<sweep> "SQL"`: DuckDB over the sweep's tables.

The tables are views named `trials` and `curves`, e.g.
    sila-orchestrate query artifacts/pd "SELECT study, min(objective) FROM trials GROUP BY study"
"""

from __future__ import annotations

import argparse
from pathlib import Path

from orchestrator.results import CURVES_FILE, TRIALS_FILE
from sila_core.errors import ConfigError

NAME = "query"
HELP = "Run SQL (DuckDB) on a sweep's tables: views `trials` and `curves`."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("folder", type=Path, help="the sweep's artifacts folder")
    p.add_argument("sql", help='SQL, e.g. "SELECT * FROM trials ORDER BY objective LIMIT 5"')
    p.add_argument("--csv", action="store_true", help="print CSV instead of an aligned table")


def query(folder: Path, sql: str):  # noqa: ANN201 - a pandas DataFrame (pandas is imported by duckdb)
    import duckdb

    trials = folder / TRIALS_FILE
    if not trials.exists():
        raise ConfigError(f"{folder}: no {TRIALS_FILE}, expected a sweep folder (artifacts/<sweep>)")
    con = duckdb.connect()
    try:
        # Parameters are paths only, never SQL text from the user's data.
        con.execute(f"CREATE VIEW trials AS SELECT * FROM read_parquet('{_quote(trials)}')")
        curves = folder / CURVES_FILE
        if curves.exists():
            con.execute(f"CREATE VIEW curves AS SELECT * FROM read_parquet('{_quote(curves)}')")
        return con.sql(sql).df()
    except duckdb.Error as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"query failed: {first}") from None
    finally:
        con.close()


def _quote(path: Path) -> str:
    return str(path.resolve()).replace("'", "''")


def run(args: argparse.Namespace) -> int:
    df = query(args.folder, args.sql)
    if args.csv:
        print(df.to_csv(index=False), end="")
    else:
        print(df.to_string(index=False) if len(df) else "(no rows)")
    return 0
