"""`sila-orchestrate query artifacts/<sweep> "SQL"`: DuckDB over the sweep's tables.

The tables are views named `trials` and `curves`, e.g.
    sila-orchestrate query artifacts/pd "SELECT study, min(objective) FROM trials GROUP BY study"
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from typing import Any

from orchestrator.results import CURVES_FILE, CURVES_SCHEMA, TRIALS_FILE, TRIALS_SCHEMA, read_table
from sila_core.errors import ConfigError

NAME = "query"
HELP = "Run SQL (DuckDB) on a sweep's tables: views `trials` and `curves`."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("folder", type=Path, help="the sweep's artifacts folder")
    p.add_argument("sql", help='SQL, e.g. "SELECT * FROM trials ORDER BY objective LIMIT 5"')
    p.add_argument("--csv", action="store_true", help="print CSV instead of an aligned table")


def query(folder: Path, sql: str):  # noqa: ANN201 - a pandas DataFrame (pandas is imported by duckdb)
    """Run `sql` read-only, by construction: only a single SELECT (or WITH ... SELECT) statement is
    accepted, by DuckDB's own parse of it; the tables are copied into a scratch database that is
    then opened read-only, with external access (files, COPY ... TO, ATTACH, extensions, URLs)
    switched off and the configuration locked, so the query can read only `trials` and `curves`
    and write nothing, not even to the scratch copy."""
    import duckdb

    folder = Path(folder)
    if not folder.is_dir():
        raise ConfigError(f"{folder}: {'is a file' if folder.exists() else 'no such folder'}, "
                          "expected a sweep folder (artifacts/<sweep>)")
    if not (folder / TRIALS_FILE).exists():
        raise ConfigError(f"{folder}: no {TRIALS_FILE}, expected a sweep folder (artifacts/<sweep>)")
    if not sql.strip():
        raise ConfigError("SQL: empty, expected a query such as \"SELECT * FROM trials LIMIT 5\"")
    _check_select(duckdb, sql)
    tables = {"trials": read_table(folder / TRIALS_FILE, TRIALS_SCHEMA),  # SiLa's tables or a one-line error
              "curves": read_table(folder / CURVES_FILE, CURVES_SCHEMA)}
    no_extensions = {"autoinstall_known_extensions": False, "autoload_known_extensions": False}
    with tempfile.TemporaryDirectory(prefix="sila-query-") as scratch:
        db = str(Path(scratch) / "tables.duckdb")
        con = duckdb.connect(db, config=no_extensions)
        try:
            for name, table in tables.items():
                con.register(f"_{name}_arrow", table)
                con.execute(f"CREATE TABLE {name} AS SELECT * FROM _{name}_arrow")
                con.unregister(f"_{name}_arrow")
        finally:
            con.close()
        con = duckdb.connect(db, read_only=True, config={**no_extensions, "enable_external_access": False,
                                                         "lock_configuration": True})
        try:
            rel = con.sql(sql)
            return rel.df() if rel is not None else _no_result()
        except duckdb.Error as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ConfigError(f"query failed: {first[:200]}") from None
        finally:
            con.close()


def _check_select(duckdb: Any, sql: str) -> None:
    """One statement, of DuckDB's type SELECT (which WITH ... SELECT, VALUES, DESCRIBE are)."""
    try:
        statements = duckdb.extract_statements(sql)
    except duckdb.Error as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(f"query failed: {first[:200]}") from None
    if len(statements) != 1:
        raise ConfigError(f"query failed: {len(statements)} statements, expected a single SELECT")
    kind = statements[0].type
    if kind != duckdb.StatementType.SELECT:
        raise ConfigError(f"query failed: statement type {kind.name}, expected a single SELECT or WITH ... SELECT "
                          "(query is read-only)")


def _no_result():  # noqa: ANN202 - a statement without a result (CREATE, SET): an empty frame
    import pandas as pd

    return pd.DataFrame()


def run(args: argparse.Namespace) -> int:
    df = query(args.folder, args.sql)
    if args.csv:
        print(df.to_csv(index=False), end="")
    else:
        print(df.to_string(index=False) if len(df) else "(no rows)")
    return 0
