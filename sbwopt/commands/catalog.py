"""``sbwopt catalog check CAT... [--kind motor|brake|spring]``: validate catalogues.

The files are loaded together (ids must be unique across them).  On success a
summary is printed: the entry counts per file and per kind, then one line per
entry with its key numbers; exit status 0.  The first problem found is printed
as one ``error:`` line by :mod:`sbwopt.cli` (exit status 2).
"""

from __future__ import annotations

import argparse

from ..catalog import KINDS, Catalog, load_catalogs

__all__ = ["add_parser", "run", "format_summary"]

_PLURAL = {"spring": "springs", "brake": "brakes", "motor": "motors"}


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``catalog`` (with its action ``check``) on the CLI."""
    parser = subparsers.add_parser(
        "catalog",
        help="work with component catalogues (check)",
        description="Work with component catalogues (YAML or CSV; see docs/catalogs.md).",
    )
    actions = parser.add_subparsers(dest="catalog_action", metavar="ACTION")
    actions.required = True
    check = actions.add_parser(
        "check",
        help="validate catalogue files together and summarise them",
        description="Validate catalogue files together (ids unique across them) and print "
        "a summary: counts per kind and one line per entry.",
    )
    check.add_argument(
        "catalogs", nargs="+", metavar="CAT", help="catalogue file (.yaml, .yml or .csv)"
    )
    check.add_argument(
        "--kind",
        choices=KINDS,
        help="kind of the entries of CSV files whose name does not contain motor, brake or spring",
    )
    parser.set_defaults(func=run)
    return parser


def _counts(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {k if n == 1 else _PLURAL[k]}" for k, n in counts.items() if n)


def format_summary(catalog: Catalog) -> str:
    """The text ``catalog check`` prints for a valid catalogue.

    Parameters
    ----------
    catalog : Catalog
        The loaded catalogue.

    Returns
    -------
    str
        Lines: one per file with its counts, a total, then per kind a heading
        and one line per entry (id, key numbers, and the file when several
        files were loaded).
    """
    lines = []
    per_file: dict[str, dict[str, int]] = {f: dict.fromkeys(KINDS, 0) for f in catalog.files}
    for comp in catalog:
        per_file[catalog.source_of(comp.id)][comp.kind] += 1
    for file, counts in per_file.items():
        n = sum(counts.values())
        lines.append(f"{file}: {n} {'entry' if n == 1 else 'entries'} ({_counts(counts)})")
    total = len(catalog)
    n_files = len(catalog.files)
    lines.append(
        f"OK: {total} {'entry' if total == 1 else 'entries'} in {n_files} "
        f"{'file' if n_files == 1 else 'files'} ({_counts(catalog.counts())}), "
        "all valid, ids unique"
    )
    width = max((len(cid) for cid in catalog.ids), default=0)
    for kind in KINDS:
        table = {"spring": catalog.springs, "brake": catalog.brakes, "motor": catalog.motors}[kind]
        if not table:
            continue
        lines.append("")
        lines.append(f"{_PLURAL[kind]} ({len(table)}):")
        for cid, comp in table.items():
            line = f"  {cid:<{width}}  {comp.describe()}"
            if n_files > 1:
                line += f"  [{catalog.source_of(cid)}]"
            lines.append(line)
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``catalog check``; returns 0 (errors propagate as CatalogError)."""
    catalog = load_catalogs(args.catalogs, kind=args.kind)
    print(format_summary(catalog))
    return 0
